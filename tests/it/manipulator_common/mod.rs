//! The library's own answers for the manipulator FMU, for tests that drive the FMU through an
//! importer: the reference is built from the parameter values the FMU instance reports, so a
//! test compares the FMU with the library, never with numbers written into the test.
#![allow(dead_code)] // each test binary uses a different part

use prrr::fmi::variables::refs;
use prrr::kinematics::{
    evaluate, Branch, Evaluation, Geometry, GeometryParams, JointErrors, Point, Pose, WorkingMode,
};
use prrr::models::manipulator::timeline::{MotionLimits, Timeline};
use prrr::models::manipulator::variables::vr;
use prrr::planning::criterion::Criterion;
use prrr::planning::optimiser::{
    optimise_pattern, optimise_segment, OptimiserSettings, PreparedSegment,
};
use prrr::planning::trajectory::{Sampling, Trajectory};
use rand::Rng;

/// Tolerance of "equals the library's result".
pub const TOLERANCE: f64 = 1e-12;

/// Reads parameters and outputs of one FMU instance (whichever importer holds it).
pub trait Read {
    fn real(&mut self, vr: u32) -> f64;
    fn int(&mut self, vr: u32) -> i32;
}

/// The Float64 outputs that the library's [`Evaluation`] determines, by value reference.
pub const KINEMATIC_OUTPUTS: [u32; 18] = [
    vr::THETA[0].vr(),
    vr::THETA[1].vr(),
    vr::THETA[2].vr(),
    vr::DELTA.vr(),
    vr::PSI[0].vr(),
    vr::PSI[1].vr(),
    vr::PSI[2].vr(),
    vr::X.vr(),
    vr::Y.vr(),
    vr::PHI.vr(),
    vr::ERR_X.vr(),
    vr::ERR_Y.vr(),
    vr::ERR_PHI.vr(),
    vr::ERR_XY.vr(),
    vr::KAPPA.vr(),
    vr::ETA.vr(),
    vr::GAMMA.vr(),
    vr::DET_A.vr(),
];

/// The library's values of [`KINEMATIC_OUTPUTS`] for `ev` (pose and δ are the evaluated ones).
pub fn kinematic_outputs(ev: &Evaluation) -> [f64; 18] {
    let [t1, t2, t3] = ev.ik.theta();
    let [p1, p2, p3] = ev.ik.psi();
    let pose = ev.ik.pose;
    [
        t1,
        t2,
        t3,
        ev.ik.delta,
        p1,
        p2,
        p3,
        pose.x,
        pose.y,
        pose.phi,
        ev.bound.x,
        ev.bound.y,
        ev.bound.phi,
        ev.bound.xy,
        ev.indices.kappa,
        ev.indices.eta,
        ev.indices.gain,
        ev.jacobian.det_a,
    ]
}

/// Asserts `got` equals `want` to [`TOLERANCE`] (relative above 1; infinities must match).
pub fn assert_close(what: &str, got: f64, want: f64) {
    let ok = if want.is_finite() {
        (got - want).abs() <= TOLERANCE * want.abs().max(1.0)
    } else {
        got == want
    };
    assert!(ok, "{what}: FMU {got:e}, library {want:e}");
}

/// Asserts every output of `got` (in [`KINEMATIC_OUTPUTS`] order) equals the library's.
pub fn assert_outputs(what: &str, got: &[f64], ev: &Evaluation) {
    for (k, want) in kinematic_outputs(ev).into_iter().enumerate() {
        assert_close(
            &format!("{what}: output vr {}", KINEMATIC_OUTPUTS[k]),
            got[k],
            want,
        );
    }
}

/// The model as the library sees it, from the FMU's parameter values.
#[derive(Debug, Clone)]
pub struct Reference {
    pub geometry: Geometry,
    pub mode: WorkingMode,
    pub errors: JointErrors,
    pub criterion: Option<Criterion>,
    pub samples_per_side: usize,
    pub corners: Vec<Point>,
    pub trajectory_phi: f64,
    pub limits: MotionLimits,
    /// The desired pose of the follow-mode inputs when read (their start values, right after
    /// initialization).
    pub start: Pose,
}

impl Reference {
    pub fn read(r: &mut impl Read) -> Self {
        let mut point =
            |refs: &[u32], i: usize| Point::new(r.real(refs[2 * i]), r.real(refs[2 * i + 1]));
        let base = std::array::from_fn(|i| point(&refs(vr::BASE), i));
        let platform = std::array::from_fn(|i| point(&refs(vr::PLATFORM), i));
        let params = GeometryParams {
            base,
            platform,
            proximal: std::array::from_fn(|i| r.real(vr::LINKS[2 * i].vr())),
            distal: std::array::from_fn(|i| r.real(vr::LINKS[2 * i + 1].vr())),
            alpha: r.real(vr::ALPHA.vr()),
            delta_min: r.real(vr::DELTA_MIN.vr()),
            delta_max: r.real(vr::DELTA_MAX.vr()),
        };
        let criterion = match r.int(vr::CRITERION.vr()) {
            0 => None,
            1 => Some(Criterion::Dexterity),
            _ => Some(Criterion::Gain),
        };
        let mode = WorkingMode(std::array::from_fn(|k| {
            Branch::from_sign(i64::from(r.int(vr::MODE[k].vr()))).unwrap()
        }));
        // The non-redundant robot has no prismatic actuator error (docs/conventions.md, "Joint errors").
        let prismatic = if criterion.is_some() {
            r.real(vr::DDELTA.vr())
        } else {
            0.0
        };
        let errors = JointErrors::new([
            r.real(vr::DTHETA[0].vr()),
            r.real(vr::DTHETA[1].vr()),
            r.real(vr::DTHETA[2].vr()),
            prismatic,
        ])
        .unwrap();
        let start = Pose::new(
            r.real(vr::X_REF.vr()),
            r.real(vr::Y_REF.vr()),
            r.real(vr::PHI_REF.vr()),
        );
        let n = r.int(vr::N_CORNERS.vr()) as usize;
        let corners = (0..n)
            .map(|k| {
                Point::new(
                    r.real(vr::CORNERS[2 * k].vr()),
                    r.real(vr::CORNERS[2 * k + 1].vr()),
                )
            })
            .collect();
        Reference {
            geometry: Geometry::new(params).unwrap(),
            mode,
            errors,
            criterion,
            samples_per_side: r.int(vr::SAMPLES_PER_SIDE.vr()) as usize,
            corners,
            trajectory_phi: r.real(vr::TRAJECTORY_PHI.vr()),
            limits: MotionLimits {
                speed: r.real(vr::SPEED.vr()),
                acceleration: r.real(vr::ACCELERATION.vr()),
                delta_speed: r.real(vr::DELTA_SPEED.vr()),
                delta_acceleration: r.real(vr::DELTA_ACCELERATION.vr()),
            },
            start,
        }
    }

    pub fn evaluate(&self, pose: &Pose, delta: f64) -> Evaluation {
        evaluate(&self.geometry, pose, delta, self.mode, &self.errors)
            .unwrap_or_else(|e| panic!("{pose:?} at delta {delta}: {e}"))
    }

    fn settings(&self, criterion: Criterion) -> OptimiserSettings {
        OptimiserSettings {
            criterion,
            mode: self.mode,
            sampling: Sampling::Count(self.samples_per_side),
            ..OptimiserSettings::default()
        }
    }

    /// The built-in trajectory (clockwise, as the planner orders it).
    pub fn trajectory(&self) -> Trajectory {
        Trajectory::polygon("built-in", self.corners.clone(), self.trajectory_phi).unwrap()
    }

    /// The switching pattern of the built-in trajectory (0 for the non-redundant robot).
    pub fn pattern(&self) -> Vec<f64> {
        match self.criterion {
            None => vec![0.0; self.corners.len()],
            Some(c) => optimise_pattern(&self.geometry, &self.trajectory(), &self.settings(c))
                .unwrap()
                .deltas_or(0.0),
        }
    }

    /// Whether the pattern is usable (every side has a δ, every corner switch is feasible); the
    /// non-redundant robot has no pattern to fail, as in `MethodRun::feasible`.
    pub fn pattern_feasible(&self) -> bool {
        self.criterion.is_none_or(|c| {
            optimise_pattern(&self.geometry, &self.trajectory(), &self.settings(c))
                .unwrap()
                .feasible
        })
    }

    pub fn timeline(&self, pattern: &[f64]) -> Timeline {
        Timeline::new(
            self.trajectory().corners(),
            self.trajectory_phi,
            pattern,
            &self.limits,
        )
    }

    /// The optimal δ of the straight segment `from` → `to` at orientation `phi`.
    pub fn segment_delta(&self, from: Point, to: Point, phi: f64) -> f64 {
        let Some(criterion) = self.criterion else {
            return 0.0;
        };
        let samples = Trajectory::polyline("segment", vec![from, to], phi)
            .unwrap()
            .samples(Sampling::Count(self.samples_per_side))
            .unwrap()
            .swap_remove(0);
        let segment = PreparedSegment::new(&self.geometry, &samples, self.mode).unwrap();
        optimise_segment(&self.geometry, &segment, &self.settings(criterion))
            .best
            .expect("a feasible delta")
            .0
    }

    /// A random reachable, non-singular pose and δ in the workspace around trajectory I, in the
    /// assembly mode of the start configuration (`start` at δ = 0; a robot does not leave it
    /// without crossing a singularity).
    pub fn random_configuration(&self, rng: &mut impl Rng) -> (Pose, f64) {
        let (lo, hi) = self.geometry.delta_range();
        let assembly = self.evaluate(&self.start, 0.0).jacobian.det_a;
        loop {
            let pose = Pose::new(
                rng.random_range(0.2..0.9),
                rng.random_range(0.3..0.9),
                rng.random_range(-0.4..0.4),
            );
            let delta = rng.random_range(lo..hi);
            if let Ok(ev) = evaluate(&self.geometry, &pose, delta, self.mode, &self.errors) {
                if !ev.singular() && ev.jacobian.det_a * assembly.signum() > 1e-2 {
                    return (pose, delta);
                }
            }
        }
    }
}
