//! The nonlinear worst case (16 corners of the joint-error box through the forward kinematics)
//! against an independent implementation in this file.
//!
//! The reference uses only the raw design parameters and the joint angles of the inverse
//! kinematics: its own elbows (trigonometry per corner, not rotated link directions), its own
//! plain Newton on the loop closure with a backtracking line search (no prediction, no
//! first-step pruning, no Cramer's rule), every corner solved, and continuation from the
//! nominal pose in 8 and then 64 steps where Newton from the nominal pose does not stay in its
//! assembly mode. Poses near type-II singularities are included, where the box leaves the
//! assembly mode and both must say so (the library an error, the reference None).

use nalgebra::{Matrix3, Vector3};
use prrr::kinematics::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Elbows M_i = A_i(δ) + l_i1 (cos θ_i, sin θ_i), from the raw parameters.
fn elbows(p: &GeometryParams, q: &[f64; 4]) -> [[f64; 2]; 3] {
    std::array::from_fn(|i| {
        let mut a = [p.base[i].x, p.base[i].y];
        if i == 0 {
            a[0] += q[3] * p.alpha.cos();
            a[1] += q[3] * p.alpha.sin();
        }
        [
            a[0] + p.proximal[i] * q[i].cos(),
            a[1] + p.proximal[i] * q[i].sin(),
        ]
    })
}

/// Residuals |B_i(x) − M_i|² − l_i2² and their Jacobian.
fn closure(
    p: &GeometryParams,
    m: &[[f64; 2]; 3],
    x: &Vector3<f64>,
) -> (Vector3<f64>, Matrix3<f64>) {
    let (s, c) = x[2].sin_cos();
    let mut f = Vector3::zeros();
    let mut jac = Matrix3::zeros();
    for i in 0..3 {
        let b = p.platform[i];
        let arm = [c * b.x - s * b.y, s * b.x + c * b.y];
        let d = [x[0] + arm[0] - m[i][0], x[1] + arm[1] - m[i][1]];
        f[i] = d[0] * d[0] + d[1] * d[1] - p.distal[i] * p.distal[i];
        // d(arm)/dφ = (−arm_y, arm_x).
        jac[(i, 0)] = 2.0 * d[0];
        jac[(i, 1)] = 2.0 * d[1];
        jac[(i, 2)] = 2.0 * (-arm[1] * d[0] + arm[0] * d[1]);
    }
    (f, jac)
}

/// Newton from `x0` to a pose whose closure Jacobian has the determinant sign `mode`.
fn newton(
    p: &GeometryParams,
    m: &[[f64; 2]; 3],
    x0: Vector3<f64>,
    mode: f64,
) -> Option<Vector3<f64>> {
    let mut x = x0;
    for _ in 0..100 {
        let (f, jac) = closure(p, m, &x);
        if f.amax() < 1e-15 {
            return (jac.determinant().signum() == mode).then_some(x);
        }
        let step = jac.lu().solve(&f)?;
        let mut t = 1.0;
        loop {
            let trial = x - step * t;
            if closure(p, m, &trial).0.norm() < f.norm() || t < 1e-4 {
                x = trial;
                break;
            }
            t *= 0.5;
        }
        if step.amax() < 1e-15 {
            let (f, jac) = closure(p, m, &x);
            return (f.amax() < 1e-12 && jac.determinant().signum() == mode).then_some(x);
        }
    }
    None
}

/// Largest |x(q ± Δq) − x(q)| per component, and Δxy per corner, with the number of corners that
/// needed continuation; None where a corner has no pose in the nominal assembly mode.
fn reference_worst_case(
    p: &GeometryParams,
    pose: &Pose,
    q: [f64; 4],
    errors: [f64; 4],
) -> Option<([f64; 4], usize)> {
    let x0 = Vector3::new(pose.x, pose.y, pose.phi);
    let mode = closure(p, &elbows(p, &q), &x0).1.determinant().signum();
    let mut worst = [0.0f64; 4];
    let mut continued = 0;
    for k in 0..16 {
        let dq: [f64; 4] = std::array::from_fn(|i| {
            if k >> i & 1 == 0 {
                errors[i]
            } else {
                -errors[i]
            }
        });
        let at = |t: f64| -> [f64; 4] { std::array::from_fn(|i| q[i] + t * dq[i]) };
        let mut x = newton(p, &elbows(p, &at(1.0)), x0, mode);
        continued += usize::from(x.is_none());
        for steps in [8, 64] {
            if x.is_some() {
                break;
            }
            let mut walk = Some(x0);
            for s in 1..=steps {
                walk =
                    walk.and_then(|w| newton(p, &elbows(p, &at(s as f64 / steps as f64)), w, mode));
            }
            x = walk;
        }
        let d = (x? - x0).abs();
        worst = [
            worst[0].max(d[0]),
            worst[1].max(d[1]),
            worst[2].max(d[2]),
            worst[3].max(d[0].hypot(d[1])),
        ];
    }
    Some((worst, continued))
}

/// Compares library and reference over `n` random configurations whose bound is at least
/// `min_bound`, with error boxes `scales` times the paper's; returns (finite, infinite, near
/// singular, corners solved by continuation in the reference).
fn compare(seed: u64, n: usize, scales: &[f64], min_bound: f64) -> (usize, usize, usize, usize) {
    let g = Geometry::table_i();
    let p = *g.params();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (mut finite, mut infinite, mut near, mut continued) = (0, 0, 0, 0);
    let mut largest_difference = 0.0f64;
    while finite + infinite < n {
        let pose = Pose::new(
            rng.random_range(-0.1..1.3),
            rng.random_range(-0.2..1.2),
            rng.random_range(-1.2..1.2),
        );
        let delta = rng.random_range(-0.5..=0.5);
        let mode = WorkingMode::all()[rng.random_range(0..8)];
        let scale = scales[rng.random_range(0..scales.len())];
        let errors = JointErrors::new(JointErrors::paper().values().map(|v| v * scale)).unwrap();
        let Ok(ev) = evaluate(&g, &pose, delta, mode, &errors) else {
            continue;
        };
        if ev.singular() || ev.bound.xy < min_bound {
            continue;
        }
        near += usize::from(ev.bound.xy > 0.01);
        let library = nonlinear_worst_case(&g, &ev.ik, &errors);
        let reference = reference_worst_case(&p, &pose, ev.ik.actuators(), errors.values());
        match (library, reference) {
            (Ok(l), Some((r, c))) => {
                finite += 1;
                continued += c;
                for (a, b) in [l.x, l.y, l.phi, l.xy].into_iter().zip(r) {
                    let diff = (a - b).abs();
                    largest_difference = largest_difference.max(diff / b.max(1e-12));
                    assert!(
                        diff <= 1e-9 * b + 1e-13,
                        "at {pose:?}, δ {delta}, {mode:?}: library {l:?}, reference {r:?}"
                    );
                }
            }
            (Err(_), None) => infinite += 1,
            (l, r) => panic!(
                "at {pose:?}, δ {delta}, {mode:?}, scale {scale}: library {l:?}, reference {r:?}"
            ),
        }
    }
    eprintln!(
        "{finite} finite, {infinite} without a worst case, {near} with a bound over 10 mm, \
         {continued} corners by continuation; largest relative difference {largest_difference:.1e}"
    );
    (finite, infinite, near, continued)
}

#[test]
fn nonlinear_worst_case_matches_an_independent_sixteen_corner_solve() {
    // Error boxes from a third to three times the paper's, anywhere in the workspace.
    let (_, infinite, near, _) = compare(17, 400, &[1.0, 0.3, 3.0], 0.0);
    assert!(
        infinite >= 10 && near >= 40,
        "{infinite} infinite, {near} near singular"
    );
}

#[test]
fn continuation_agrees_where_newton_from_the_nominal_pose_fails() {
    // Large boxes (3 and 10 times the paper's) near singularities: corners that Newton cannot
    // reach in one leap from the nominal pose and that continuation does reach.
    let (finite, _, _, continued) = compare(23, 150, &[3.0, 10.0], 5e-3);
    assert!(
        finite >= 20 && continued >= 1,
        "{finite} finite, {continued} continued"
    );
}

/// Eq 14 by hand, and its "infinite J gives an infinite bound" rule for a J that is infinite
/// (or overflows with the joint errors) in one row only.
#[test]
fn linear_bound_is_eq14_and_infinite_when_any_row_is() {
    let j = nalgebra::Matrix3x4::new(
        1.0, -2.0, 0.5, 3.0, //
        -0.25, 4.0, 1.0, -1.0, //
        2.0, 0.0, -3.0, 0.5,
    );
    let e = JointErrors::new([1e-3, 2e-3, 3e-3, 1e-5]).unwrap();
    let b = linear_bound(&j, &e);
    let x = 1e-3 + 4e-3 + 1.5e-3 + 3e-5;
    let y = 0.25e-3 + 8e-3 + 3e-3 + 1e-5;
    let phi = 2e-3 + 0.0 + 9e-3 + 0.5e-5;
    assert!((b.x - x).abs() < 1e-17 && (b.y - y).abs() < 1e-17 && (b.phi - phi).abs() < 1e-17);
    assert!((b.xy - x.hypot(y)).abs() < 1e-17, "{b:?}");
    for row in 0..3 {
        let mut partly = j;
        partly[(row, 1)] = f64::INFINITY;
        assert_eq!(
            linear_bound(&partly, &e),
            PoseError::INFINITE,
            "row {row} infinite"
        );
        // A finite J whose product with a huge (finite) joint error overflows in one row.
        let mut big = nalgebra::Matrix3x4::zeros();
        big[(row, 0)] = 1e10;
        let huge = JointErrors::new([1e300, 0.0, 0.0, 0.0]).unwrap();
        assert_eq!(
            linear_bound(&big, &huge),
            PoseError::INFINITE,
            "row {row} overflows"
        );
    }
}

/// Table I with every length times `l` (the prismatic range too).
fn scaled_table_i(l: f64) -> Geometry {
    let mut p = GeometryParams::table_i();
    for i in 0..3 {
        p.base[i] *= l;
        p.platform[i] *= l;
        p.proximal[i] *= l;
        p.distal[i] *= l;
    }
    (p.delta_min, p.delta_max) = (p.delta_min * l, p.delta_max * l);
    Geometry::new(p).unwrap()
}

/// Dimensional homogeneity: a manipulator `l` times as large, with the prismatic error `l` times
/// as large and the same rotary errors, deviates `l` times as far (x, y, Δxy) and turns as much
/// (φ). The library's worst case at l = 10³ and 10⁶, divided by l, is the reference's at Table I
/// itself. Metres and square metres mixed up anywhere (the corner pruning compares deviations
/// with their error bounds) would show at these scales, not at one.
#[test]
fn worst_case_scales_with_the_size_of_the_manipulator() {
    let g = Geometry::table_i();
    let p = *g.params();
    let mut rng = ChaCha8Rng::seed_from_u64(29);
    for l in [1e3, 1e6] {
        let big = scaled_table_i(l);
        let mut compared = 0;
        while compared < 150 {
            let pose = Pose::new(
                rng.random_range(-0.1..1.3),
                rng.random_range(-0.2..1.2),
                rng.random_range(-1.2..1.2),
            );
            let delta = rng.random_range(-0.5..=0.5);
            let mode = WorkingMode::all()[rng.random_range(0..8)];
            let scale = [1.0, 3.0, 10.0, 30.0][rng.random_range(0..4)];
            let e = JointErrors::paper().values().map(|v| v * scale);
            let errors = JointErrors::new(e).unwrap();
            let Ok(ev) = evaluate(&g, &pose, delta, mode, &errors) else {
                continue;
            };
            if ev.singular() {
                continue;
            }
            let Some((r, _)) = reference_worst_case(&p, &pose, ev.ik.actuators(), e) else {
                continue;
            };
            let big_pose = Pose::new(pose.x * l, pose.y * l, pose.phi);
            let big_errors = JointErrors::new([e[0], e[1], e[2], e[3] * l]).unwrap();
            let big_ev = evaluate(&big, &big_pose, delta * l, mode, &big_errors).unwrap();
            let w = nonlinear_worst_case(&big, &big_ev.ik, &big_errors)
                .unwrap_or_else(|err| panic!("l {l}, at {pose:?}, δ {delta}, {mode:?}: {err}"));
            for (a, b) in [w.x / l, w.y / l, w.phi, w.xy / l].into_iter().zip(r) {
                assert!(
                    (a - b).abs() <= 1e-9 * b + 1e-13,
                    "l {l}, at {pose:?}, δ {delta}, {mode:?}, scale {scale}: \
                     library / l {:?}, reference {r:?}",
                    [w.x / l, w.y / l, w.phi, w.xy / l]
                );
            }
            compared += 1;
        }
    }
}
