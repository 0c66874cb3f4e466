//! The testing scenario of §IV-B, shared by Table III and the tolerance study: every method's δ is
//! chosen once on the nominal geometry, then held while the trajectory runs on an actual
//! (mistuned or sampled) geometry. [`evaluate_plans`] computes exactly the numbers of
//! [`crate::profile::profile`]'s summary — the bound of eq 14/21, reachability and
//! singularities — without what a summary does not need (κ, η, γ, J′, the list of points), and
//! solves chains 2 and 3 once per pose for all methods (only chain 1 depends on δ, eq 6).

use std::fmt;
use std::str::FromStr;

use crate::criterion::Criterion;
use crate::method::{continuous_delta, plan_method, Method};
use crate::optimiser::{OptimiserSettings, PatternError};
use crate::trajectory::Trajectory;
use prrr_kinematics::{jacobian, linear_bound, Geometry, JointErrors, Pose, PoseEvaluator};
use prrr_kinematics::{PoseError, WorkingMode};

/// A way to choose δ: one of the paper's three, or the continuous-redundancy baseline (δ best for
/// γ at every sample, optimised on the nominal geometry like the patterns).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum StudyMethod {
    Fixed(Method),
    Continuous,
}

impl StudyMethod {
    /// In canonical order: 3RRR, dexterity, gain, continuous.
    pub const ALL: [StudyMethod; 4] = [
        StudyMethod::Fixed(Method::NonRedundant),
        StudyMethod::Fixed(Method::Dexterity),
        StudyMethod::Fixed(Method::Gain),
        StudyMethod::Continuous,
    ];

    /// `3rrr`, `dexterity`, `gain` or `continuous`.
    pub fn name(self) -> &'static str {
        match self {
            StudyMethod::Fixed(m) => m.name(),
            StudyMethod::Continuous => "continuous",
        }
    }
}

impl fmt::Display for StudyMethod {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for StudyMethod {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "continuous" => Ok(StudyMethod::Continuous),
            _ => s
                .parse::<Method>()
                .map(StudyMethod::Fixed)
                .map_err(|_| format!("unknown method '{s}' (3rrr, dexterity, gain or continuous)")),
        }
    }
}

/// One method planned on the nominal geometry: the δ at every sample and the joint errors.
#[derive(Debug, Clone, PartialEq)]
pub struct NominalPlan {
    pub method: StudyMethod,
    /// The pattern is usable on the nominal geometry (always true without a pattern).
    pub feasible: bool,
    /// δ per segment and sample, in the order of [`Trajectory::samples`].
    deltas: Vec<Vec<f64>>,
    errors: JointErrors,
}

impl NominalPlan {
    /// Plans `method` on `trajectory` over `nominal` (`samples` = `trajectory.samples(..)`).
    pub fn new(
        nominal: &Geometry,
        trajectory: &Trajectory,
        samples: &[Vec<Pose>],
        method: StudyMethod,
        settings: &OptimiserSettings,
        errors: &JointErrors,
    ) -> Result<Self, PatternError> {
        match method {
            StudyMethod::Fixed(m) => {
                let plan = plan_method(nominal, trajectory, m, settings, errors)?;
                Ok(Self {
                    method,
                    feasible: plan.feasible(),
                    deltas: samples
                        .iter()
                        .zip(&plan.deltas)
                        .map(|(poses, &d)| vec![d; poses.len()])
                        .collect(),
                    errors: plan.errors,
                })
            }
            StudyMethod::Continuous => {
                let settings = OptimiserSettings {
                    criterion: Criterion::Gain,
                    ..*settings
                };
                Ok(Self {
                    method,
                    feasible: true,
                    deltas: samples
                        .iter()
                        .map(|poses| {
                            poses
                                .iter()
                                .map(|p| continuous_delta(nominal, p, &settings))
                                .collect()
                        })
                        .collect(),
                    errors: *errors,
                })
            }
        }
    }
}

/// The largest errors of one planned method on one geometry (as in [`ProfileSummary`]).
///
/// [`ProfileSummary`]: crate::profile::ProfileSummary
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Outcome {
    /// max Δxy̅ [m] (eq 21), +∞ when a sample is unreachable or at a type-II singularity.
    pub dxy_max: f64,
    /// max Δφ̅ [rad] (eq 14).
    pub dphi_max: f64,
    /// Every sample reachable.
    pub reachable: bool,
    /// A sample is unreachable or singular, or det A changes sign within a segment.
    pub singular: bool,
    /// The plan is usable (copied from [`NominalPlan::feasible`]).
    pub feasible: bool,
}

impl Outcome {
    /// The outcome on a geometry that could not be built: nothing reachable.
    pub fn unassembled(feasible: bool) -> Self {
        Self {
            dxy_max: f64::INFINITY,
            dphi_max: f64::INFINITY,
            reachable: false,
            singular: true,
            feasible,
        }
    }
}

/// Runs every plan of `plans` on `actual` along `samples` and writes one outcome per plan into
/// `out` (cleared first).
pub fn evaluate_plans(
    actual: &Geometry,
    samples: &[Vec<Pose>],
    mode: WorkingMode,
    plans: &[NominalPlan],
    out: &mut Vec<Outcome>,
) {
    out.clear();
    out.extend(plans.iter().map(|p| Outcome {
        dxy_max: 0.0,
        dphi_max: 0.0,
        reachable: true,
        singular: false,
        feasible: p.feasible,
    }));
    // Per plan: the sign of det A met so far in the current segment (0 before the first).
    let mut signs = vec![0.0f64; plans.len()];
    for (segment, poses) in samples.iter().enumerate() {
        signs.iter_mut().for_each(|s| *s = 0.0);
        for (k, pose) in poses.iter().enumerate() {
            let evaluator = PoseEvaluator::new(actual, pose, mode);
            for ((plan, outcome), sign) in plans.iter().zip(out.iter_mut()).zip(&mut signs) {
                let delta = plan.deltas[segment][k];
                let evaluated = evaluator.as_ref().map_err(|_| ()).and_then(|e| {
                    let ik = e.inverse(delta).map_err(|_| ())?;
                    Ok(jacobian(actual, &ik))
                });
                let bound = match evaluated {
                    Ok(jac) => {
                        let s = jac.det_a.signum();
                        outcome.singular |= (*sign != 0.0 && s != *sign) || jac.singular();
                        *sign = s;
                        linear_bound(&jac.j, &plan.errors)
                    }
                    Err(()) => {
                        outcome.reachable = false;
                        outcome.singular = true;
                        PoseError::INFINITE
                    }
                };
                outcome.dxy_max = outcome.dxy_max.max(bound.xy);
                outcome.dphi_max = outcome.dphi_max.max(bound.phi);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::profile::profile_with;
    use crate::trajectory::PaperTrajectory;

    /// The fast evaluation equals the profile's summary bit for bit, on mistuned geometries where
    /// the 3RRR meets singularities (I at −45°) and where nothing does.
    #[test]
    fn evaluation_equals_the_profile_summary() {
        let nominal = Geometry::table_i();
        let settings = OptimiserSettings::default();
        let errors = JointErrors::paper();
        for (which, phi_deg) in [(PaperTrajectory::I, -45.0), (PaperTrajectory::II, 0.0)] {
            let trajectory = Trajectory::paper(which, f64::to_radians(phi_deg));
            let samples = trajectory.samples(settings.sampling).unwrap();
            let plans: Vec<NominalPlan> = StudyMethod::ALL
                .iter()
                .map(|&m| NominalPlan::new(&nominal, &trajectory, &samples, m, &settings, &errors))
                .collect::<Result<_, _>>()
                .unwrap();
            let mut singular_seen = false;
            for seed in 0..6 {
                let actual = nominal.mistuned(3e-3, seed).unwrap();
                let mut out = Vec::new();
                evaluate_plans(&actual, &samples, settings.mode, &plans, &mut out);
                for (plan, outcome) in plans.iter().zip(&out) {
                    let reference = profile_with(
                        &actual,
                        &trajectory,
                        settings.sampling,
                        settings.mode,
                        &plan.errors,
                        false,
                        |segment, pose| {
                            let k = samples[segment].iter().position(|p| p == pose).unwrap();
                            plan.deltas[segment][k]
                        },
                    )
                    .unwrap()
                    .summary;
                    assert_eq!(outcome.dxy_max.to_bits(), reference.dxy_max.to_bits());
                    assert_eq!(outcome.dphi_max.to_bits(), reference.dphi_max.to_bits());
                    assert_eq!(outcome.singular, reference.singular);
                    assert_eq!(outcome.reachable, reference.reachable);
                    singular_seen |= outcome.singular;
                }
            }
            assert_eq!(singular_seen, phi_deg == -45.0, "{which}({phi_deg}°)");
        }
    }

    #[test]
    fn method_names_round_trip() {
        for m in StudyMethod::ALL {
            assert_eq!(m.name().parse::<StudyMethod>(), Ok(m));
        }
        assert!("fast"
            .parse::<StudyMethod>()
            .unwrap_err()
            .contains("continuous"));
    }
}
