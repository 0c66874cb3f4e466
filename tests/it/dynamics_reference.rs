//! The rigid-body inverse dynamics (`prrr::kinematics::dynamics`) against d'Alembert's principle
//! evaluated from positions alone, with nothing from the library but its inputs and outputs.
//!
//! The reference places every body itself: B_i = E + R(φ) B'_i, A_1 = A_1(0) + δ (cos α, sin α),
//! each elbow M_i as the intersection of the circles |M − A_i| = l_i1 and |M − B_i| = l_i2 on the
//! side the working mode names (ψ_i > 0: M_i right of A_i→B_i), the centres of mass on the links
//! and the platform. Along a closed-form smooth motion q(t) = (x, y, φ, δ)(t) it takes
//! velocities and accelerations of every body by finite differences in t, the virtual
//! displacements ∂p/∂q_k by finite differences in q, and checks, for random geometries (B'_1 ≠ 0,
//! α ≠ 0, unequal links), random mass properties and all eight working modes:
//! - the efforts: Σ_i τ_i ∂θ_i/∂q_k + f ∂δ/∂q_k = Σ_bodies (m a_c · ∂p_c/∂q_k + I α ∂φ_b/∂q_k)
//!   for each of the four q_k, which fixes all four efforts;
//! - the joint rates and accelerations θ̇_i, θ̈_i and the kinetic energy;
//! - the power balance Σ τ_i θ̇_i + f δ̇ = dE_kin/dt, E_kin from the differenced velocities.
//!
//! It needs only the kinematics crate, so it is part of the mutation-testing target `reference`
//! (`crates/kinematics/tests/reference.rs`); `tests/it/dynamics.rs` checks the same balance
//! along trajectory I of the planning.

use nalgebra::{Matrix4, Vector4};
use prrr::kinematics::dynamics::{inverse_dynamics, DynamicsError, Link, MassProperties, Motion};
use prrr::kinematics::{evaluate, Geometry, GeometryParams, JointErrors, Point, Pose, WorkingMode};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// q(t) = c + Σ_j a_j sin(ω_j t + p_j) per coordinate (x, y, φ, δ): smooth, with exact
/// derivatives.
struct Path {
    centre: [f64; 4],
    terms: [[(f64, f64, f64); 2]; 4],
}

impl Path {
    fn random(rng: &mut ChaCha8Rng, centre: [f64; 4]) -> Self {
        let amplitude = [0.04, 0.04, 0.12, 0.04];
        Self {
            centre,
            terms: std::array::from_fn(|c| {
                std::array::from_fn(|_| {
                    (
                        amplitude[c] * rng.random_range(0.2..1.0),
                        rng.random_range(1.0..6.0),
                        rng.random_range(0.0..std::f64::consts::TAU),
                    )
                })
            }),
        }
    }

    /// (q, q̇, q̈) at `t`.
    fn at(&self, t: f64) -> ([f64; 4], [f64; 4], [f64; 4]) {
        let mut q = self.centre;
        let (mut v, mut a) = ([0.0; 4], [0.0; 4]);
        for c in 0..4 {
            for &(amp, w, p) in &self.terms[c] {
                let (s, co) = (w * t + p).sin_cos();
                q[c] += amp * s;
                v[c] += amp * w * co;
                a[c] -= amp * w * w * s;
            }
        }
        (q, v, a)
    }

    fn motion(&self, t: f64) -> Motion {
        let (q, v, a) = self.at(t);
        Motion {
            pose: Pose::new(q[0], q[1], q[2]),
            velocity: [v[0], v[1], v[2]],
            acceleration: [a[0], a[1], a[2]],
            delta: q[3],
            delta_rate: v[3],
            delta_acceleration: a[3],
        }
    }
}

/// The bodies in a fixed order: platform, carriage, then per chain the proximal and the distal
/// link. Per body its centre of mass, mass, angle and inertia (the carriage does not turn).
struct Bodies {
    com: [Point; 8],
    angle: [f64; 8],
    theta: [f64; 3],
}

fn rot(phi: f64, p: Point) -> Point {
    let (s, c) = phi.sin_cos();
    Point::new(c * p.x - s * p.y, s * p.x + c * p.y)
}

/// Every body placed at q = (x, y, φ, δ) by the reference's own circle intersection.
fn place(g: &Geometry, m: &MassProperties, mode: WorkingMode, q: [f64; 4]) -> Bodies {
    let p = g.params();
    let e = Point::new(q[0], q[1]);
    let axis = Point::new(p.alpha.cos(), p.alpha.sin());
    let mut com = [Point::zeros(); 8];
    let mut angle = [0.0; 8];
    let mut theta = [0.0; 3];
    com[0] = e + rot(q[2], m.platform_com);
    angle[0] = q[2];
    com[1] = axis * q[3];
    for i in 0..3 {
        let a = if i == 0 {
            p.base[0] + axis * q[3]
        } else {
            p.base[i]
        };
        let b = e + rot(q[2], p.platform[i]);
        let (l1, l2) = (p.proximal[i], p.distal[i]);
        let ab = b - a;
        let d = ab.norm();
        let along = (l1 * l1 - l2 * l2 + d * d) / (2.0 * d);
        let across = (l1 * l1 - along * along).sqrt();
        let unit = ab / d;
        let right = Point::new(unit.y, -unit.x);
        // ψ_i > 0 (eq 7's +arccos) turns the distal link left of the proximal one: the elbow
        // lies right of A_i→B_i.
        let side = mode.0[i].sign();
        let elbow = a + unit * along + right * (side * across);
        let (prox, dist) = (elbow - a, b - elbow);
        theta[i] = prox.y.atan2(prox.x);
        com[2 + 2 * i] = a + prox * m.proximal[i].com;
        com[3 + 2 * i] = elbow + dist * m.distal[i].com;
        angle[2 + 2 * i] = theta[i];
        angle[3 + 2 * i] = dist.y.atan2(dist.x);
    }
    Bodies { com, angle, theta }
}

fn masses(m: &MassProperties) -> [f64; 8] {
    let mut out = [
        m.platform_mass,
        m.carriage_mass,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
    ];
    for i in 0..3 {
        out[2 + 2 * i] = m.proximal[i].mass;
        out[3 + 2 * i] = m.distal[i].mass;
    }
    out
}

fn inertias(m: &MassProperties) -> [f64; 8] {
    let mut out = [m.platform_inertia, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
    for i in 0..3 {
        out[2 + 2 * i] = m.proximal[i].inertia;
        out[3 + 2 * i] = m.distal[i].inertia;
    }
    out
}

/// The angle difference b − a in (−π, π].
fn angle_step(a: f64, b: f64) -> f64 {
    let d = (b - a).rem_euclid(std::f64::consts::TAU);
    if d > std::f64::consts::PI {
        d - std::f64::consts::TAU
    } else {
        d
    }
}

/// The coordinates of all bodies as one vector: (x, y) of each centre of mass, each body's angle
/// unwrapped next to `reference` (16 + 8), then θ_1..3 unwrapped likewise.
fn flatten(b: &Bodies, reference: &Bodies) -> [f64; 27] {
    let mut out = [0.0; 27];
    for k in 0..8 {
        out[2 * k] = b.com[k].x;
        out[2 * k + 1] = b.com[k].y;
        out[16 + k] = reference.angle[k] + angle_step(reference.angle[k], b.angle[k]);
    }
    for i in 0..3 {
        out[24 + i] = reference.theta[i] + angle_step(reference.theta[i], b.theta[i]);
    }
    out
}

/// Fourth-order central first and second derivatives of `f` at 0 with step `h`.
fn derivatives<const N: usize>(f: impl Fn(f64) -> [f64; N], h: f64) -> ([f64; N], [f64; N]) {
    let (m2, m1, z, p1, p2) = (f(-2.0 * h), f(-h), f(0.0), f(h), f(2.0 * h));
    let first = std::array::from_fn(|k| (m2[k] - 8.0 * m1[k] + 8.0 * p1[k] - p2[k]) / (12.0 * h));
    let second = std::array::from_fn(|k| {
        (-m2[k] + 16.0 * m1[k] - 30.0 * z[k] + 16.0 * p1[k] - p2[k]) / (12.0 * h * h)
    });
    (first, second)
}

/// Kinetic energy of velocities `v` (the layout of [`flatten`]).
fn energy(m: &MassProperties, v: &[f64; 27]) -> f64 {
    let (mass, inertia) = (masses(m), inertias(m));
    (0..8)
        .map(|k| {
            0.5 * mass[k] * (v[2 * k] * v[2 * k] + v[2 * k + 1] * v[2 * k + 1])
                + 0.5 * inertia[k] * v[16 + k] * v[16 + k]
        })
        .sum()
}

/// Table I with every base and platform joint moved (B'_1 off the platform origin), unequal
/// links and a tilted prismatic axis.
fn random_geometry(rng: &mut ChaCha8Rng) -> Geometry {
    let mut p = GeometryParams::table_i();
    for i in 0..3 {
        p.base[i] += Point::new(rng.random_range(-0.05..0.05), rng.random_range(-0.05..0.05));
        p.platform[i] += Point::new(rng.random_range(-0.03..0.03), rng.random_range(-0.03..0.03));
        p.proximal[i] = rng.random_range(0.5..0.7);
        p.distal[i] = rng.random_range(0.5..0.7);
    }
    p.alpha = rng.random_range(-0.4..0.4);
    Geometry::new(p).unwrap()
}

fn random_link(rng: &mut ChaCha8Rng) -> Link {
    Link {
        mass: rng.random_range(0.3..3.0),
        inertia: rng.random_range(0.005..0.1),
        com: rng.random_range(0.1..0.9),
    }
}

fn random_mass(rng: &mut ChaCha8Rng) -> MassProperties {
    MassProperties {
        proximal: std::array::from_fn(|_| random_link(rng)),
        distal: std::array::from_fn(|_| random_link(rng)),
        platform_mass: rng.random_range(0.5..4.0),
        platform_inertia: rng.random_range(0.005..0.05),
        platform_com: Point::new(rng.random_range(-0.1..0.1), rng.random_range(-0.1..0.1)),
        carriage_mass: rng.random_range(1.0..8.0),
    }
}

/// A random instant of a random motion whose pose is comfortably regular (finite differences
/// stay accurate), with its geometry, masses and working mode.
struct Case {
    g: Geometry,
    m: MassProperties,
    mode: WorkingMode,
    path: Path,
    t: f64,
}

fn random_case(rng: &mut ChaCha8Rng) -> Case {
    let modes = WorkingMode::all();
    loop {
        let g = random_geometry(rng);
        let mode = modes[rng.random_range(0..8)];
        let centre = [
            rng.random_range(0.0..1.2),
            rng.random_range(0.0..1.2),
            rng.random_range(-1.2..1.2),
            rng.random_range(-0.4..0.4),
        ];
        let path = Path::random(rng, centre);
        let t = rng.random_range(0.0..3.0);
        let (q, _, _) = path.at(t);
        let regular = |q: [f64; 4]| {
            evaluate(
                &g,
                &Pose::new(q[0], q[1], q[2]),
                q[3],
                mode,
                &JointErrors::paper(),
            )
            .is_ok_and(|ev| {
                ev.indices.kappa < 100.0
                    && ev.jacobian.det_a.abs() > 2e-2
                    && ev.jacobian.type_one > 0.1
            })
        };
        if regular(q) {
            return Case {
                g,
                m: random_mass(rng),
                mode,
                path,
                t,
            };
        }
    }
}

/// What the reference derives at the case's instant.
struct Reference {
    /// ∂θ_i/∂q_k (row k, column i) and ∂δ/∂q_k (column 3).
    transmission: Matrix4<f64>,
    /// Σ m a · ∂p/∂q_k + I α ∂φ/∂q_k.
    inertial: Vector4<f64>,
    theta_rate: [f64; 3],
    theta_acceleration: [f64; 3],
    kinetic_energy: f64,
}

/// The reference at time `t` of the case's motion.
fn reference(c: &Case, t: f64) -> Reference {
    let (q0, _, _) = c.path.at(t);
    let centre = place(&c.g, &c.m, c.mode, q0);
    let along_time = |t: f64| {
        let (q, _, _) = c.path.at(t);
        flatten(&place(&c.g, &c.m, c.mode, q), &centre)
    };
    let (_, a) = derivatives(|s| along_time(t + s), 1e-3);
    let (v, _) = derivatives(|s| along_time(t + s), 1e-4);
    let (mass, inertia) = (masses(&c.m), inertias(&c.m));
    let mut transmission = Matrix4::zeros();
    let mut inertial = Vector4::zeros();
    for k in 0..4 {
        let (dp, _) = derivatives(
            |s| {
                let mut q = q0;
                q[k] += s;
                flatten(&place(&c.g, &c.m, c.mode, q), &centre)
            },
            1e-4,
        );
        for i in 0..3 {
            transmission[(k, i)] = dp[24 + i];
        }
        transmission[(k, 3)] = if k == 3 { 1.0 } else { 0.0 };
        inertial[k] = (0..8)
            .map(|b| {
                mass[b] * (a[2 * b] * dp[2 * b] + a[2 * b + 1] * dp[2 * b + 1])
                    + inertia[b] * a[16 + b] * dp[16 + b]
            })
            .sum();
    }
    Reference {
        transmission,
        inertial,
        theta_rate: [v[24], v[25], v[26]],
        theta_acceleration: [a[24], a[25], a[26]],
        kinetic_energy: energy(&c.m, &v),
    }
}

#[test]
fn efforts_satisfy_dalembert_from_positions_alone() {
    let mut rng = ChaCha8Rng::seed_from_u64(160);
    let mut largest: f64 = 0.0;
    for n in 0..200 {
        let c = random_case(&mut rng);
        let motion = c.path.motion(c.t);
        let d = inverse_dynamics(&c.g, &c.m, c.mode, &motion).unwrap();
        let r = reference(&c, c.t);
        // The generalised forces of the library's efforts along each q_k against the inertial
        // forces' virtual power along it.
        let efforts = Vector4::new(d.torque[0], d.torque[1], d.torque[2], d.force);
        let generalised = r.transmission * efforts;
        let scale = r.inertial.amax().max(1e-3);
        for k in 0..4 {
            assert!(
                (generalised[k] - r.inertial[k]).abs() <= 1e-6 * scale,
                "case {n}, q_{k}: efforts {efforts:?} give {} against {} (mode {:?})",
                generalised[k],
                r.inertial[k],
                c.mode
            );
        }
        for i in 0..3 {
            let (rate, acc) = (r.theta_rate[i], r.theta_acceleration[i]);
            assert!(
                (d.theta_rate[i] - rate).abs() <= 1e-8 * (1.0 + rate.abs()),
                "case {n}: θ̇{} = {} against {rate}",
                i + 1,
                d.theta_rate[i]
            );
            assert!(
                (d.theta_acceleration[i] - acc).abs() <= 1e-6 * (1.0 + acc.abs()),
                "case {n}: θ̈{} = {} against {acc}",
                i + 1,
                d.theta_acceleration[i]
            );
        }
        assert!(
            (d.kinetic_energy - r.kinetic_energy).abs() <= 1e-9 * (1.0 + r.kinetic_energy),
            "case {n}: E_kin = {} against {}",
            d.kinetic_energy,
            r.kinetic_energy
        );
        largest = largest.max(efforts.amax());
    }
    assert!(
        largest > 1.0,
        "the motions must need real efforts ({largest})"
    );
}

#[test]
fn actuator_power_is_the_rate_of_the_kinetic_energy() {
    let mut rng = ChaCha8Rng::seed_from_u64(161);
    for n in 0..60 {
        let c = random_case(&mut rng);
        let motion = c.path.motion(c.t);
        let d = inverse_dynamics(&c.g, &c.m, c.mode, &motion).unwrap();
        // h⁴ truncation: at 10⁻³ up to 3·10⁻⁶ relative where E_kin changes fastest.
        let ([rate], _) = derivatives(|s| [reference(&c, c.t + s).kinetic_energy], 2.5e-4);
        let power = d.actuator_power(motion.delta_rate);
        assert!(
            (power - rate).abs() <= 1e-6 * (1.0 + rate.abs()),
            "case {n}: Σ τ θ̇ + f δ̇ = {power} W, dE/dt = {rate} W"
        );
    }
}

/// The reference's elbows are the library's: θ from the circle intersection equals
/// `inverse_kinematics`' θ in every working mode (so both describe the same robot).
#[test]
fn the_reference_places_the_elbows_of_the_working_mode() {
    let mut rng = ChaCha8Rng::seed_from_u64(162);
    for _ in 0..100 {
        let c = random_case(&mut rng);
        let (q, _, _) = c.path.at(c.t);
        let ik =
            prrr::kinematics::inverse_kinematics(&c.g, &Pose::new(q[0], q[1], q[2]), q[3], c.mode)
                .unwrap();
        let b = place(&c.g, &c.m, c.mode, q);
        for i in 0..3 {
            assert!(angle_step(ik.theta()[i], b.theta[i]).abs() < 1e-12);
        }
    }
}

/// Table I's mass estimates are what their documentation says: rods of the link lengths
/// (I = m l²/12 about the middle, here the integral of ρ s² over the rod) and a uniform triangle
/// B'_1 B'_2 B'_3 (centroid, I = m (a² + b² + c²)/36 for a triangle of sides a, b, c).
#[test]
fn table_i_masses_are_rods_and_a_uniform_triangle() {
    for g in [
        Geometry::table_i(),
        random_geometry(&mut ChaCha8Rng::seed_from_u64(163)),
    ] {
        let m = MassProperties::table_i(&g);
        let rod = |link: Link, length: f64| {
            // Midpoint rule for ∫ (m/l) s² ds over s ∈ [−l/2, l/2].
            let n = 2000;
            let ds = length / n as f64;
            let integral: f64 = (0..n)
                .map(|k| {
                    let s = -0.5 * length + (k as f64 + 0.5) * ds;
                    link.mass / length * s * s * ds
                })
                .sum();
            assert!((link.inertia - integral).abs() < 1e-6 * integral);
            assert_eq!(link.com, 0.5);
        };
        for i in 0..3 {
            rod(m.proximal[i], g.proximal(i));
            rod(m.distal[i], g.distal(i));
        }
        let [p1, p2, p3] = g.params().platform;
        let centroid = (p1 + p2 + p3) / 3.0;
        assert!((m.platform_com - centroid).norm() < 1e-15);
        let sides = (p2 - p1).norm_squared() + (p3 - p2).norm_squared() + (p1 - p3).norm_squared();
        if g == Geometry::table_i() {
            let triangle = m.platform_mass * sides / 36.0;
            assert!((m.platform_inertia - triangle).abs() < 1e-15);
        }
    }
}

/// A stretched elbow is refused with its chain named; the efforts just beside it stay finite.
#[test]
fn a_stretched_elbow_is_a_type_one_error() {
    // Chain 2 of l_21 = l_22 = 0.5 m stretched along the x axis, in numbers that are exact in
    // binary: B_2 = E + B'_2 = (1.125, 0.25) + (−0.125, −0.25) = (1, 0) = A_2 + (l_21 + l_22, 0),
    // so eq 7 gives cos ψ_2 = 1 exactly.
    let mut p = GeometryParams::table_i();
    p.platform[1] = Point::new(-0.125, -0.25);
    p.proximal[1] = 0.5;
    p.distal[1] = 0.5;
    let g = Geometry::new(p).unwrap();
    let m = MassProperties::table_i(&g);
    let stretched = Pose::new(1.125, 0.25, 0.0);
    let motion = |pose: Pose| {
        let mut m = Motion::at_rest(pose, 0.5);
        m.velocity = [0.01, 0.02, 0.0];
        m
    };
    assert_eq!(
        inverse_dynamics(&g, &m, WorkingMode::default(), &motion(stretched)),
        Err(DynamicsError::Elbow { chain: 2 })
    );
    let beside = Pose::new(stretched.x - 1e-3, stretched.y, 0.0);
    let d = inverse_dynamics(&g, &m, WorkingMode::default(), &motion(beside)).unwrap();
    assert!(d.torque.iter().chain([&d.force]).all(|x| x.is_finite()));
}

/// A stretched elbow is refused at every size of the manipulator: Table I scaled by 10⁻³, 1 and
/// 10³, chain 2 stretched towards many directions (inexact numbers: the links' vectors carry
/// rounding errors of their size, which the type-I tolerance must cover, scaled with l_i1 l_i2).
#[test]
fn a_stretched_elbow_is_refused_at_any_size() {
    for s in [1e-3, 1.0, 1e3] {
        let mut p = GeometryParams::table_i();
        for i in 0..3 {
            p.base[i] *= s;
            p.platform[i] *= s;
            p.proximal[i] *= s;
            p.distal[i] *= s;
        }
        let g = Geometry::new(p).unwrap();
        let m = MassProperties::table_i(&g);
        let reach = p.proximal[1] + p.distal[1];
        let mut stretched = 0;
        for k in 0..400 {
            let beta = 0.3 + 0.9 * k as f64 / 400.0;
            let b2 = p.base[1] + Point::new(beta.cos(), beta.sin()) * reach;
            let pose = Pose::new(b2.x - p.platform[1].x, b2.y - p.platform[1].y, 0.0);
            for delta in [0.0, 0.2 * s, 0.4 * s] {
                let mode = WorkingMode::default();
                let Ok(ik) = prrr::kinematics::inverse_kinematics(&g, &pose, delta, mode) else {
                    continue;
                };
                if ik.chains[1].cos_psi.abs() != 1.0 {
                    continue;
                }
                stretched += 1;
                let mut motion = Motion::at_rest(pose, delta);
                motion.velocity = [0.01 * s, 0.02 * s, 0.0];
                assert_eq!(
                    inverse_dynamics(&g, &m, mode, &motion),
                    Err(DynamicsError::Elbow { chain: 2 }),
                    "scale {s}, β = {beta}, δ = {delta}"
                );
            }
        }
        assert!(stretched >= 20, "scale {s}: {stretched} stretched elbows");
    }
}
