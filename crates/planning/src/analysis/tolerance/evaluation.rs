//! The study itself: each trajectory, φ and method planned once on the nominal geometry, then every
//! case's geometry evaluated under those plans (Table III's testing scenario, §IV-B).

use rayon::prelude::*;

use crate::optimiser::OptimiserSettings;
use crate::trajectory::Trajectory;
use prrr_kinematics::{Geometry, JointErrors, Point, Pose};

use super::super::nominal_plan::{evaluate_plans, NominalPlan, Outcome, StudyMethod};
use super::sampling::Cases;

/// A closed trajectory by its label (`I`, `II`, `III` or `corners`) and corners [m].
#[derive(Debug, Clone, PartialEq)]
pub struct TrajectorySpec {
    pub label: String,
    pub corners: Vec<Point>,
}

/// What to run.
#[derive(Debug, Clone)]
pub struct Study {
    /// The geometry the plans are optimised on.
    pub nominal: Geometry,
    pub trajectories: Vec<TrajectorySpec>,
    pub phi_deg: Vec<f64>,
    /// The methods, in the order of the rows.
    pub methods: Vec<StudyMethod>,
    pub cases: Cases,
    pub settings: OptimiserSettings,
    pub errors: JointErrors,
}

/// One trajectory at one φ with its samples and the methods' plans.
#[derive(Debug, Clone)]
pub struct Combination {
    /// Index into [`Study::trajectories`].
    pub trajectory: usize,
    pub phi_deg: f64,
    pub samples: Vec<Vec<Pose>>,
    /// In the order of [`Study::methods`].
    pub plans: Vec<NominalPlan>,
}

/// The study with its plans made.
#[derive(Debug, Clone)]
pub struct PlannedStudy {
    pub study: Study,
    /// Trajectory-major, then φ, as in the rows of a case.
    pub combinations: Vec<Combination>,
}

impl PlannedStudy {
    /// Plans every method on every trajectory and φ (in parallel); an invalid trajectory is an
    /// error naming it.
    pub fn new(study: Study) -> Result<Self, String> {
        let keys: Vec<(usize, f64)> = (0..study.trajectories.len())
            .flat_map(|t| study.phi_deg.iter().map(move |&phi| (t, phi)))
            .collect();
        let combinations = keys
            .par_iter()
            .map(|&(t, phi_deg)| {
                let spec = &study.trajectories[t];
                let named = |e: &dyn std::fmt::Display| format!("trajectory {}: {e}", spec.label);
                let trajectory = Trajectory::polygon(
                    spec.label.clone(),
                    spec.corners.clone(),
                    phi_deg.to_radians(),
                )
                .map_err(|e| named(&e))?;
                let samples = trajectory
                    .samples(study.settings.sampling)
                    .map_err(|e| named(&e))?;
                let plans = study
                    .methods
                    .par_iter()
                    .map(|&m| {
                        NominalPlan::new(
                            &study.nominal,
                            &trajectory,
                            &samples,
                            m,
                            &study.settings,
                            &study.errors,
                        )
                        .map_err(|e| named(&e))
                    })
                    .collect::<Result<Vec<_>, String>>()?;
                Ok(Combination {
                    trajectory: t,
                    phi_deg,
                    samples,
                    plans,
                })
            })
            .collect::<Result<Vec<_>, String>>()?;
        Ok(Self {
            study,
            combinations,
        })
    }

    /// Evaluates case `case`: its geometry under every combination's plans.
    pub fn evaluate(&self, case: usize) -> CaseResult {
        let params = self.study.cases.params(case);
        let per = self.study.methods.len();
        let mut outcomes = Vec::with_capacity(self.combinations.len() * per);
        let geometry_error = match Geometry::new(params) {
            Ok(geometry) => {
                let mut one = Vec::with_capacity(per);
                for c in &self.combinations {
                    evaluate_plans(
                        &geometry,
                        &c.samples,
                        self.study.settings.mode,
                        &c.plans,
                        &mut one,
                    );
                    outcomes.extend_from_slice(&one);
                }
                None
            }
            Err(e) => {
                for c in &self.combinations {
                    outcomes.extend(c.plans.iter().map(|p| Outcome::unassembled(p.feasible)));
                }
                Some(format!("invalid geometry: {e}"))
            }
        };
        CaseResult {
            case,
            params,
            geometry_error,
            outcomes,
        }
    }

    /// Evaluates the cases `range` in parallel, in chunks handed to `sink` in case order (the
    /// result does not depend on the thread count).
    pub fn run(
        &self,
        range: std::ops::Range<usize>,
        sink: &mut dyn FnMut(&[CaseResult]) -> Result<(), String>,
    ) -> Result<(), String> {
        const CHUNK: usize = 2048;
        let mut start = range.start;
        while start < range.end {
            let end = (start + CHUNK).min(range.end);
            let results: Vec<CaseResult> = (start..end)
                .into_par_iter()
                .map(|c| self.evaluate(c))
                .collect();
            sink(&results)?;
            start = end;
        }
        Ok(())
    }
}

/// One case under every combination and method.
#[derive(Debug, Clone, PartialEq)]
pub struct CaseResult {
    pub case: usize,
    pub params: prrr_kinematics::GeometryParams,
    /// Why the geometry could not be built (its outcomes are then all unreachable).
    pub geometry_error: Option<String>,
    /// Combination-major, then method.
    pub outcomes: Vec<Outcome>,
}
