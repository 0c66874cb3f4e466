//! The kinematics core against independent derivations: finite differences of FK and IK,
//! FK∘IK, Monte-Carlo joint errors through the nonlinear FK, invariants and mirror symmetry.

use nalgebra::{Matrix3, Matrix3x4};
use prrr::kinematics::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A random configuration that is reachable and comfortably away from singularities, so that
/// finite differences are accurate.
fn random_regular(rng: &mut ChaCha8Rng, g: &Geometry) -> (Pose, f64, WorkingMode, Evaluation) {
    let modes = WorkingMode::all();
    loop {
        let pose = Pose::new(
            rng.random_range(-0.2..1.4),
            rng.random_range(-0.3..1.4),
            rng.random_range(-1.6..1.6),
        );
        let delta = rng.random_range(-0.5..=0.5);
        let mode = modes[rng.random_range(0..8)];
        if let Ok(ev) = evaluate(g, &pose, delta, mode, &JointErrors::paper()) {
            if ev.indices.kappa < 200.0
                && ev.jacobian.det_a.abs() > 1e-2
                && ev.jacobian.type_one > 0.05
            {
                return (pose, delta, mode, ev);
            }
        }
    }
}

fn pose_vec(p: &Pose) -> [f64; 3] {
    [p.x, p.y, p.phi]
}

/// Central difference of `f` with step `h`, and a truncation-error estimate from the same stencil
/// at `2h` (Richardson: the error of the h-stencil is about a third of their difference).
fn central_difference<const N: usize>(f: impl Fn(f64) -> [f64; N], h: f64) -> ([f64; N], [f64; N]) {
    let (p1, m1, p2, m2) = (f(h), f(-h), f(2.0 * h), f(-2.0 * h));
    let d1: [f64; N] = std::array::from_fn(|i| (p1[i] - m1[i]) / (2.0 * h));
    let d2: [f64; N] = std::array::from_fn(|i| (p2[i] - m2[i]) / (4.0 * h));
    (d1, std::array::from_fn(|i| (d1[i] - d2[i]).abs()))
}

#[test]
fn jacobian_matches_finite_differences_of_forward_kinematics() {
    let g = Geometry::table_i();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let mut seen_modes = std::collections::HashSet::new();
    for _ in 0..3000 {
        let (pose, _, mode, ev) = random_regular(&mut rng, &g);
        seen_modes.insert(mode);
        let q = ev.ik.actuators();
        for col in 0..4 {
            let fk = |step: f64| {
                let mut qq = q;
                qq[col] += step;
                pose_vec(
                    &forward_kinematics(&g, [qq[0], qq[1], qq[2]], qq[3], &pose)
                        .unwrap()
                        .pose,
                )
            };
            let (fd, truncation) = central_difference(fk, 1e-5);
            let scale = 1.0 + ev.jacobian.j.column(col).amax();
            for row in 0..3 {
                let err = (fd[row] - ev.jacobian.j[(row, col)]).abs();
                assert!(
                    err < 1e-8 * scale + truncation[row],
                    "J[{row},{col}] = {} vs FD {}",
                    ev.jacobian.j[(row, col)],
                    fd[row]
                );
            }
        }
    }
    assert_eq!(seen_modes.len(), 8, "every working mode is exercised");
}

#[test]
fn jacobian_inverts_finite_differences_of_inverse_kinematics() {
    let g = Geometry::table_i();
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let h = 1e-6;
    for _ in 0..3000 {
        let (pose, delta, mode, ev) = random_regular(&mut rng, &g);
        // dθ/d(x, δ) by central differences of IK.
        let theta_at = |p: Pose, d: f64| inverse_kinematics(&g, &p, d, mode).unwrap().theta();
        let mut dtheta = Matrix3x4::zeros();
        for k in 0..4 {
            let (mut pp, mut pm) = (pose, pose);
            let (mut dp, mut dm) = (delta, delta);
            match k {
                0 => (pp.x, pm.x) = (pose.x + h, pose.x - h),
                1 => (pp.y, pm.y) = (pose.y + h, pose.y - h),
                2 => (pp.phi, pm.phi) = (pose.phi + h, pose.phi - h),
                _ => {
                    // Stay inside the δ range with a one-sided shift of the stencil.
                    let c = delta.clamp(-0.5 + h, 0.5 - h);
                    (dp, dm) = (c + h, c - h);
                    (pp, pm) = (pose, pose);
                }
            }
            let (tp, tm) = (theta_at(pp, dp), theta_at(pm, dm));
            for i in 0..3 {
                dtheta[(i, k)] = (tp[i] - tm[i]) / (2.0 * h);
            }
        }
        let j = ev.jacobian.j;
        let j_rot: Matrix3<f64> = j.fixed_view::<3, 3>(0, 0).into_owned();
        let d_x: Matrix3<f64> = dtheta.fixed_view::<3, 3>(0, 0).into_owned();
        // θ(x) is the inverse of x(θ) at fixed δ: J_rot · dθ/dx = I.
        let eye = j_rot * d_x;
        let scale = 1.0 + j_rot.amax() * d_x.amax();
        assert!((eye - Matrix3::identity()).amax() < 1e-6 * scale, "{eye}");
        // At fixed x, moving δ needs dθ/dδ with J_rot dθ/dδ + J_δ = 0.
        let residual = j_rot * dtheta.column(3) + j.column(3);
        assert!(residual.amax() < 1e-6 * scale, "{residual}");
    }
}

#[test]
fn forward_inverts_inverse_kinematics() {
    let g = Geometry::table_i();
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for _ in 0..5000 {
        let (pose, delta, _, ev) = random_regular(&mut rng, &g);
        let guess = Pose::new(pose.x + 2e-3, pose.y - 2e-3, pose.phi + 5e-3);
        let fk = forward_kinematics(&g, ev.ik.theta(), delta, &guess).unwrap();
        // Tight: Newton's early stop on quadratic convergence must leave no visible error.
        assert!((fk.pose.x - pose.x).abs() < 1e-12);
        assert!((fk.pose.y - pose.y).abs() < 1e-12);
        assert!((fk.pose.phi - pose.phi).abs() < 1e-12);
        assert!(fk.iterations < 10);
        assert_eq!(fk.det_a.signum(), ev.jacobian.det_a.signum());
        // FK's det A (unscaled) is the Jacobian's (made dimensionless) at the same pose (FK's
        // is taken before its last Newton step, up to 10⁻⁸ away).
        let det_a = fk.det_a / g.det_a_scale();
        assert!((det_a - ev.jacobian.det_a).abs() <= 1e-6 * ev.jacobian.det_a.abs());
    }
}

/// FK near a solved configuration (Newton from x + J·Δq) finds the root plain FK finds, for
/// joint changes inside and beyond its prediction range and across the ±π wrap of θ.
#[test]
fn forward_kinematics_near_a_solution_finds_the_same_pose() {
    let g = Geometry::table_i();
    let mut rng = ChaCha8Rng::seed_from_u64(12);
    let mut compared = 0;
    for _ in 0..3000 {
        let (pose, delta, _, ev) = random_regular(&mut rng, &g);
        let from = ev.ik.actuators();
        let size = [1e-5, 1e-3, 5e-3, 3e-2][rng.random_range(0..4)];
        let dq: [f64; 4] = std::array::from_fn(|_| rng.random_range(-size..size));
        let delta_to = (delta + dq[3]).clamp(-0.5, 0.5);
        let theta: [f64; 3] = std::array::from_fn(|i| from[i] + dq[i]);
        // The same joints written a whole turn away.
        let turned = [
            theta[0] + std::f64::consts::TAU,
            theta[1],
            theta[2] - std::f64::consts::TAU,
        ];
        for joints in [theta, turned] {
            // Near the edge of the workspace Newton from `pose` may find no root: not the case
            // this test is about.
            let Ok(plain) = forward_kinematics(&g, joints, delta_to, &pose) else {
                continue;
            };
            compared += 1;
            let near =
                forward_kinematics_near(&g, joints, delta_to, &pose, from, &ev.jacobian.j).unwrap();
            let error = (near.pose.x - plain.pose.x)
                .abs()
                .max((near.pose.y - plain.pose.y).abs())
                .max((near.pose.phi - plain.pose.phi).abs());
            assert!(error < 1e-12, "{error:e} for a change of {size:e}");
            assert_eq!(near.det_a.signum(), plain.det_a.signum());
        }
    }
    assert!(compared > 5000, "{compared} compared");
}

/// What FK near a solution promises beyond the root: from the first-order prediction x + J·Δq,
/// whose error is O(|Δq|²), Newton needs fewer iterations than from x itself, whose error is
/// O(|Δq|) — for joint changes of 10⁻⁴ to 10⁻³ and across the ±π wrap of θ (then the change
/// is taken the short way round); beyond its prediction range (a joint changed by 3·10⁻² > 10⁻²)
/// it is plain FK from x, bit for bit.
#[test]
fn forward_kinematics_near_a_solution_saves_iterations() {
    let g = Geometry::table_i();
    let mut rng = ChaCha8Rng::seed_from_u64(13);
    let (mut inside, mut fewer, mut beyond) = (0, 0, 0);
    for _ in 0..1000 {
        let (pose, delta, _, ev) = random_regular(&mut rng, &g);
        let from = ev.ik.actuators();
        let far = rng.random_bool(0.5);
        let size = if far {
            1e-3
        } else {
            [1e-4, 1e-3][rng.random_range(0..2)]
        };
        let mut dq: [f64; 4] = std::array::from_fn(|_| rng.random_range(-size..size));
        if far {
            dq[rng.random_range(0..3)] = [-3e-2, 3e-2][rng.random_range(0..2)];
        }
        let delta_to = delta + dq[3];
        if !(-0.5..=0.5).contains(&delta_to) {
            continue;
        }
        let theta: [f64; 3] = std::array::from_fn(|i| from[i] + dq[i]);
        let turned = [
            theta[0] - std::f64::consts::TAU,
            theta[1] + std::f64::consts::TAU,
            theta[2],
        ];
        for joints in [theta, turned] {
            let Ok(plain) = forward_kinematics(&g, joints, delta_to, &pose) else {
                continue;
            };
            let near =
                forward_kinematics_near(&g, joints, delta_to, &pose, from, &ev.jacobian.j).unwrap();
            if far {
                beyond += 1;
                assert_eq!(near, plain, "a change of {dq:?} from {pose:?}");
            } else {
                inside += 1;
                fewer += usize::from(near.iterations < plain.iterations);
                assert!(near.iterations <= plain.iterations, "{near:?} vs {plain:?}");
            }
        }
    }
    assert!(
        inside > 500 && beyond > 500,
        "{inside} inside, {beyond} beyond"
    );
    assert!(
        fewer * 10 >= inside * 9,
        "fewer iterations in {fewer} of {inside}"
    );
}

#[test]
fn forward_kinematics_reports_failure_instead_of_nan() {
    let g = Geometry::table_i();
    let ik =
        inverse_kinematics(&g, &Pose::new(0.55, 0.6, 0.0), 0.0, WorkingMode::default()).unwrap();
    // Joint angles no pose satisfies (the elbows are too far apart for the platform).
    let far = forward_kinematics(&g, [3.0, -0.5, 2.5], 0.4, &Pose::new(0.55, 0.6, 0.0));
    assert!(far.is_err(), "{far:?}");
    assert!(matches!(
        forward_kinematics(&g, [f64::NAN, 0.0, 0.0], 0.0, &Pose::default()),
        Err(ForwardError::NonFinite { name: "theta1", .. })
    ));
    // A nearby guess converges.
    let ok = forward_kinematics(&g, ik.theta(), 0.0, &Pose::new(0.56, 0.61, 0.01));
    assert!(ok.is_ok());
}

/// Walks from a regular pose towards one where det A changes sign and bisects onto it.
fn type_two_singular_pose(g: &Geometry) -> (Pose, f64) {
    let mode = WorkingMode::default();
    let det = |phi: f64| {
        evaluate(
            g,
            &Pose::new(0.35, 0.6, phi),
            0.0,
            mode,
            &JointErrors::paper(),
        )
        .map(|e| e.jacobian.det_a)
        .unwrap()
    };
    // Scan φ for a sign change of det A.
    let mut lo = -1.5;
    let mut hi = lo;
    let mut found = false;
    for k in 1..=300 {
        hi = -1.5 + 3.0 * k as f64 / 300.0;
        if evaluate(
            g,
            &Pose::new(0.35, 0.6, hi),
            0.0,
            mode,
            &JointErrors::paper(),
        )
        .is_ok()
            && evaluate(
                g,
                &Pose::new(0.35, 0.6, lo),
                0.0,
                mode,
                &JointErrors::paper(),
            )
            .is_ok()
            && det(lo).signum() != det(hi).signum()
        {
            found = true;
            break;
        }
        lo = hi;
    }
    assert!(found, "a type-II singularity exists along the scan");
    for _ in 0..80 {
        let mid = 0.5 * (lo + hi);
        if det(mid).signum() == det(lo).signum() {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    (Pose::new(0.35, 0.6, 0.5 * (lo + hi)), 0.0)
}

#[test]
fn singularities_give_infinities_not_nan() {
    let g = Geometry::table_i();
    let (pose, delta) = type_two_singular_pose(&g);
    let ev = evaluate(
        &g,
        &pose,
        delta,
        WorkingMode::default(),
        &JointErrors::paper(),
    )
    .unwrap();
    assert!(ev.jacobian.det_a.abs() < 1e-9);
    assert!(ev.singular());
    assert_eq!(ev.indices.kappa, f64::INFINITY);
    assert_eq!(ev.indices.eta, 0.0);
    assert_eq!(ev.indices.gain, f64::INFINITY);
    assert_eq!(ev.bound.xy, f64::INFINITY);
    // Just beside it everything is finite, large, and NaN-free.
    let near = Pose::new(pose.x, pose.y, pose.phi + 1e-6);
    let ev = evaluate(
        &g,
        &near,
        delta,
        WorkingMode::default(),
        &JointErrors::paper(),
    )
    .unwrap();
    assert!(!ev.indices.kappa.is_nan() && ev.indices.kappa > 1e4);
    assert!(ev.bound.xy > 0.1 && ev.bound.xy.is_finite());
    // Forward kinematics at the singular configuration: an error or a pose, never NaN.
    let ik = inverse_kinematics(&g, &pose, delta, WorkingMode::default()).unwrap();
    match forward_kinematics(&g, ik.theta(), delta, &pose) {
        Ok(fk) => assert!(fk.pose.x.is_finite() && fk.pose.phi.is_finite()),
        Err(e) => assert!(matches!(
            e,
            ForwardError::Singular { .. }
                | ForwardError::NotConverged { .. }
                | ForwardError::AssemblyModeChanged
        )),
    }

    // Type I: chain 2 fully stretched towards B2 (ψ2 = 0).
    let b2 = g.platform_joint(1);
    let dir = Point::new(0.6, 0.8);
    let b2_world = g.base_joint(1, 0.0) + dir * 1.2;
    let pose = Pose::new(b2_world.x - b2.x, b2_world.y - b2.y, 0.0);
    let ev = evaluate(
        &g,
        &pose,
        0.0,
        WorkingMode::default(),
        &JointErrors::paper(),
    );
    match ev {
        Ok(ev) => {
            assert!(ev.jacobian.type_one < 1e-6);
            assert!(ev.indices.kappa > 1e6 && !ev.indices.eta.is_nan());
        }
        Err(KinematicsError::Unreachable { chain: 2, .. }) => {}
        Err(e) => panic!("unexpected {e}"),
    }
}

/// The largest deviation over `samples` random joint errors uniformly inside the box `scale`·Δθ.
fn monte_carlo_worst(
    g: &Geometry,
    ev: &Evaluation,
    errors: &JointErrors,
    scale: f64,
    samples: usize,
    rng: &mut ChaCha8Rng,
) -> PoseError {
    let (q, e, pose) = (ev.ik.actuators(), errors.values(), ev.ik.pose);
    let mut worst = PoseError::ZERO;
    for _ in 0..samples {
        let s: [f64; 4] = std::array::from_fn(|_| rng.random_range(-scale..=scale));
        let theta = [q[0] + s[0] * e[0], q[1] + s[1] * e[1], q[2] + s[2] * e[2]];
        let p = forward_kinematics(g, theta, q[3] + s[3] * e[3], &pose)
            .unwrap()
            .pose;
        let (dx, dy) = ((p.x - pose.x).abs(), (p.y - pose.y).abs());
        worst = worst.max(PoseError {
            x: dx,
            y: dy,
            phi: (p.phi - pose.phi).abs(),
            xy: dx.hypot(dy),
        });
    }
    worst
}

#[test]
fn linear_bound_against_monte_carlo_through_nonlinear_fk() {
    // Eq 14 is first order. The documented band, from a sweep of 3000 random regular poses with
    // bounds below 20 mm: at the paper's Δθ the real deviation exceeds the bound by up to ~90 %
    // (where J_φ is large, the platform's rotation adds a second-order translation), never by 2×;
    // at Δθ/100 the excess is below 1 % everywhere — the bound is exact to first order.
    let g = Geometry::table_i();
    let errors = JointErrors::paper();
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let mut ratios = Vec::new();
    let mut poses = 0;
    while poses < 150 {
        let (_, _, _, ev) = random_regular(&mut rng, &g);
        // Poses whose error box reaches past the assembly mode's boundary have no FK answer at
        // some corner; those are reported as errors and are not what this test is about.
        let Ok(nl) = nonlinear_worst_case(&g, &ev.ik, &errors) else {
            continue;
        };
        if ev.bound.xy > 0.02 {
            continue;
        }
        poses += 1;
        let full = monte_carlo_worst(&g, &ev, &errors, 1.0, 300, &mut rng);
        let small = monte_carlo_worst(&g, &ev, &errors, 0.01, 300, &mut rng);
        for (mc, mc_small, lin) in [
            (full.xy, small.xy, ev.bound.xy),
            (full.phi, small.phi, ev.bound.phi),
        ] {
            assert!(mc / lin < 2.0, "Monte Carlo {mc} vs bound {lin}");
            assert!(
                mc_small / (0.01 * lin) < 1.01,
                "first order: {mc_small} vs {}",
                0.01 * lin
            );
            ratios.push(mc / lin);
        }
        // The 16-corner worst case dominates the random samples (up to rounding) and lies in the
        // same band; per corner Δxy can be below √(Δx̄² + Δȳ²), whose components peak at different
        // corners.
        assert!(nl.phi >= full.phi * (1.0 - 1e-9));
        assert!(nl.xy / ev.bound.xy > 0.5 && nl.xy / ev.bound.xy < 2.0);
    }
    let mean = ratios.iter().sum::<f64>() / ratios.len() as f64;
    assert!(
        mean > 0.6,
        "random samples reach {mean:.2} of the bound on average"
    );
}

#[test]
fn index_invariants_hold_everywhere() {
    let g = Geometry::table_i();
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let mut evaluated = 0;
    for _ in 0..20000 {
        let pose = Pose::new(
            rng.random_range(-0.2..1.4),
            rng.random_range(-0.3..1.4),
            rng.random_range(-3.2..3.2),
        );
        let delta = rng.random_range(-0.5..=0.5);
        let mode = WorkingMode::all()[rng.random_range(0..8)];
        let Ok(ev) = evaluate(&g, &pose, delta, mode, &JointErrors::paper()) else {
            continue;
        };
        evaluated += 1;
        let ix = ev.indices;
        assert!(ix.kappa >= 1.0);
        assert!(ix.eta > 0.0 && ix.eta <= 1.0 || ix.kappa.is_infinite() && ix.eta == 0.0);
        assert!(ix.gain > 0.0);
        assert!(!ix.gain.is_nan() && !ev.bound.xy.is_nan());
        let r = homogenising_matrix(&g, &ev.ik.joints);
        let (r0, r1) = (r.row(0), r.row(1));
        let (u, n) = (r0.columns(0, 2), r1.columns(0, 2));
        assert!((u.norm() - 1.0).abs() < 1e-14 && (n.norm() - 1.0).abs() < 1e-14);
        assert!(u.dot(&n).abs() < 1e-14);
        // γ bounds σ_max from above (a row-sum norm argument): ‖K‖₂ ≤ ‖K‖_F ≤ γ.
        let k = ev.homogenised.fixed_view::<3, 3>(0, 0).into_owned();
        if ix.gain.is_finite() {
            assert!(k.norm() <= ix.gain * (1.0 + 1e-12));
            let sv = k.singular_values();
            if sv.min() > 1e-6 * sv.max() {
                let kappa = sv.max() / sv.min();
                assert!((ix.kappa - kappa).abs() < 1e-8 * kappa);
            }
        }
    }
    assert!(evaluated > 2000);
}

#[test]
fn homogenised_rows_are_point_velocities() {
    // J′ = R·J: rows 1 and 2 are B1's velocity along/across B1→B3, row 3 B3's velocity across it —
    // checked against the finite-difference velocities of B1 and B3 themselves, at Table I and
    // with the platform frame's origin off B1 (B'1 ≠ 0, where R's third column is not zero).
    for g in [Geometry::table_i(), platform_origin_off_b1()] {
        homogenised_rows_are_point_velocities_for(&g);
    }
}

/// Table I with the platform joints given in a frame whose origin is not B'1.
fn platform_origin_off_b1() -> Geometry {
    let mut p = GeometryParams::table_i();
    for b in &mut p.platform {
        *b += Point::new(0.04, -0.03);
    }
    Geometry::new(p).unwrap()
}

fn homogenised_rows_are_point_velocities_for(g: &Geometry) {
    let g = *g;
    let mut rng = ChaCha8Rng::seed_from_u64(6);
    for _ in 0..500 {
        let (pose, _, _, ev) = random_regular(&mut rng, &g);
        let q = ev.ik.actuators();
        let beta = pose.phi + g.b13_angle();
        let (u, n) = (
            Point::new(beta.cos(), beta.sin()),
            Point::new(-beta.sin(), beta.cos()),
        );
        for col in 0..4 {
            let joints = |step: f64| {
                let mut qq = q;
                qq[col] += step;
                let p = forward_kinematics(&g, [qq[0], qq[1], qq[2]], qq[3], &pose)
                    .unwrap()
                    .pose;
                let b = PlatformJoints::new(&g, &p).position;
                [b[0].x, b[0].y, b[2].x, b[2].y]
            };
            let (v, trunc) = central_difference(joints, 1e-5);
            let measured = [
                u.dot(&Point::new(v[0], v[1])),
                n.dot(&Point::new(v[0], v[1])),
                n.dot(&Point::new(v[2], v[3])),
            ];
            let slack = trunc.iter().fold(0.0f64, |a, b| a.max(*b)) * 2.0;
            for (row, value) in measured.iter().enumerate() {
                let expect = ev.homogenised[(row, col)];
                assert!((value - expect).abs() < 1e-8 * (1.0 + expect.abs()) + slack);
            }
        }
    }
}

#[test]
fn mirror_image_has_the_same_error_bounds() {
    // Table I is symmetric about x = 0.6: mirroring swaps chains 2 and 3, flips every elbow and
    // maps (x, y, φ, δ) to (1.2 − x, y, −φ, −δ). The error bounds (eq 14) and det A magnitude must
    // agree; κ and γ need not, because R singles out B3 (docs/conventions.md, "Working mode").
    let g = Geometry::table_i();
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut checked = 0;
    for _ in 0..2000 {
        let (pose, delta, mode, ev) = random_regular(&mut rng, &g);
        let [b1, b2, b3] = mode.0;
        let mirrored_mode = WorkingMode([b1, b3, b2]).flipped();
        let mirrored = Pose::new(1.2 - pose.x, pose.y, -pose.phi);
        let m = evaluate(&g, &mirrored, -delta, mirrored_mode, &JointErrors::paper()).unwrap();
        assert!((m.bound.x - ev.bound.x).abs() < 1e-12 * (1.0 + ev.bound.x));
        assert!((m.bound.y - ev.bound.y).abs() < 1e-12 * (1.0 + ev.bound.y));
        assert!((m.bound.phi - ev.bound.phi).abs() < 1e-12 * (1.0 + ev.bound.phi));
        assert!((m.jacobian.det_a.abs() - ev.jacobian.det_a.abs()).abs() < 1e-12);
        let (t, tm) = (ev.ik.theta(), m.ik.theta());
        let wrap = |a: f64| {
            (a + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI
        };
        assert!(wrap(tm[0] - (std::f64::consts::PI - t[0])).abs() < 1e-12);
        assert!(wrap(tm[1] - (std::f64::consts::PI - t[2])).abs() < 1e-12);
        checked += 1;
    }
    assert_eq!(checked, 2000);
}

#[test]
fn bad_geometry_and_inputs_give_typed_errors() {
    let mut p = GeometryParams::table_i();
    p.proximal[0] = 0.0;
    assert!(matches!(
        Geometry::new(p),
        Err(GeometryError::NonPositiveLength { ref name, .. }) if name == "l11"
    ));
    let g = Geometry::table_i();
    let m = WorkingMode::default();
    let e = JointErrors::paper();
    assert!(matches!(
        evaluate(&g, &Pose::new(0.5, f64::NEG_INFINITY, 0.0), 0.0, m, &e),
        Err(KinematicsError::NonFinite { name: "y", .. })
    ));
    assert!(matches!(
        evaluate(&g, &Pose::new(5.0, 5.0, 0.0), 0.0, m, &e),
        Err(KinematicsError::Unreachable { .. })
    ));
    assert!(matches!(
        evaluate(&g, &Pose::new(0.5, 0.5, 0.0), -0.51, m, &e),
        Err(KinematicsError::DeltaOutOfRange { .. })
    ));
}

/// ψ_i (eq 7) is the elbow angle: the direction of the distal link M_i B_i relative to the
/// proximal link A_i M_i, computed here from the joint positions alone.
#[test]
fn psi_is_the_angle_between_the_links() {
    let g = Geometry::table_i();
    let mut rng = ChaCha8Rng::seed_from_u64(17);
    for _ in 0..200 {
        let (pose, delta, _, ev) = random_regular(&mut rng, &g);
        let b = PlatformJoints::new(&g, &pose).position;
        for (i, (theta, psi)) in ev.ik.theta().into_iter().zip(ev.ik.psi()).enumerate() {
            let u = Point::new(theta.cos(), theta.sin());
            let m = g.base_joint(i, delta) + u * g.proximal(i);
            let d = b[i] - m;
            let expected = u.perp(&d).atan2(u.dot(&d));
            assert!(
                (psi - expected).abs() < 1e-12,
                "ψ{} = {psi}, from the links {expected}",
                i + 1
            );
        }
    }
}

/// The prismatic range is closed: δ_min and δ_max themselves are allowed, the next numbers out
/// are not.
#[test]
fn the_delta_range_includes_its_ends() {
    let g = Geometry::table_i();
    let (min, max) = g.delta_range();
    assert!(prrr::kinematics::inverse::check_delta(&g, min).is_ok());
    assert!(prrr::kinematics::inverse::check_delta(&g, max).is_ok());
    assert!(prrr::kinematics::inverse::check_delta(&g, min.next_down()).is_err());
    assert!(prrr::kinematics::inverse::check_delta(&g, max.next_up()).is_err());
}

/// Table I with every length multiplied by `s` (base and platform joints, links, δ range).
fn scaled(g: &Geometry, s: f64) -> Geometry {
    let mut p = *g.params();
    for i in 0..3 {
        p.base[i] *= s;
        p.platform[i] *= s;
        p.proximal[i] *= s;
        p.distal[i] *= s;
    }
    p.delta_min *= s;
    p.delta_max *= s;
    Geometry::new(p).unwrap()
}

/// Dimensional analysis: a manipulator `s` times larger, at the pose `s` times further out, has
/// the same angles, the same det A (documented as dimensionless: det A / (l_12 l_22 l_32
/// |B'1B'3|)), type-I measure, κ and η; γ, J's rotary columns and the position bounds grow with
/// `s`, the φ bound does not (with the prismatic error scaled too).
#[test]
fn dimensionless_quantities_do_not_change_with_the_size_of_the_manipulator() {
    let g = platform_origin_off_b1();
    let mut rng = ChaCha8Rng::seed_from_u64(19);
    let d = 0.1f64.to_radians();
    for _ in 0..300 {
        let (pose, delta, mode, ev) = random_regular(&mut rng, &g);
        for s in [1e-2, 7.0, 1e3] {
            let big = scaled(&g, s);
            let errors = JointErrors::new([d, d, d, 10e-6 * s]).unwrap();
            let p = Pose::new(pose.x * s, pose.y * s, pose.phi);
            let e = evaluate(&big, &p, delta * s, mode, &errors).unwrap();
            let same = |what: &str, a: f64, b: f64| {
                assert!(
                    (a - b).abs() <= 1e-9 * b.abs().max(1e-12),
                    "{what} at scale {s}: {a} against {b}"
                );
            };
            for i in 0..3 {
                same("θ", e.ik.theta()[i], ev.ik.theta()[i]);
                same("ψ", e.ik.psi()[i], ev.ik.psi()[i]);
            }
            same("det A", e.jacobian.det_a, ev.jacobian.det_a);
            same("type I", e.jacobian.type_one, ev.jacobian.type_one);
            same("κ", e.indices.kappa, ev.indices.kappa);
            same("η", e.indices.eta, ev.indices.eta);
            same("γ", e.indices.gain, ev.indices.gain * s);
            same("Δx", e.bound.x, ev.bound.x * s);
            same("Δy", e.bound.y, ev.bound.y * s);
            same("Δφ", e.bound.phi, ev.bound.phi);
            same("Δxy", e.bound.xy, ev.bound.xy * s);
            let (pa, pb) = (big.params(), g.params());
            same(
                "det A scale",
                big.det_a_scale(),
                g.det_a_scale() * s.powi(4),
            );
            same(
                "the scale's definition",
                g.det_a_scale(),
                pb.distal.iter().product::<f64>() * (pb.platform[2] - pb.platform[0]).norm(),
            );
            assert_eq!(pa.alpha, pb.alpha);
        }
    }
}
