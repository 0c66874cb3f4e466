//! The three ways of running a trajectory that the paper compares: the non-redundant 3RRR
//! (δ = 0, Δδ = 0), and the 3(P)RRR with a pattern optimised for the dexterity η or the gain γ.

use std::fmt;
use std::str::FromStr;

use prrr_kinematics::{Geometry, JointErrors, Pose};

use super::criterion::Criterion;
use super::optimiser::{optimise_pattern, OptimiserSettings, PatternError, SwitchingPattern};
use super::optimiser::{optimise_segment, PreparedSegment};
use super::profile::{profile, profile_with, Profile};
use super::trajectory::Trajectory;

/// A way to choose δ along a trajectory.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Method {
    /// The non-redundant 3RRR: δ = 0 and no prismatic joint error.
    NonRedundant,
    /// A switching pattern maximising the smallest dexterity η(J′).
    Dexterity,
    /// A switching pattern minimising the largest gain γ(J′).
    Gain,
}

impl Method {
    pub const ALL: [Method; 3] = [Method::NonRedundant, Method::Dexterity, Method::Gain];

    /// The optimisation criterion, None for the non-redundant robot.
    pub fn criterion(self) -> Option<Criterion> {
        match self {
            Method::NonRedundant => None,
            Method::Dexterity => Some(Criterion::Dexterity),
            Method::Gain => Some(Criterion::Gain),
        }
    }

    /// The name used in CSV files and FMU parameters: `3rrr`, `dexterity`, `gain`.
    pub fn name(self) -> &'static str {
        match self {
            Method::NonRedundant => "3rrr",
            Method::Dexterity => "dexterity",
            Method::Gain => "gain",
        }
    }
}

impl fmt::Display for Method {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Method {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "3rrr" | "none" => Ok(Method::NonRedundant),
            "dexterity" => Ok(Method::Dexterity),
            "gain" => Ok(Method::Gain),
            _ => Err(format!("unknown method '{s}' (3rrr, dexterity or gain)")),
        }
    }
}

/// One method run on one trajectory.
#[derive(Debug, Clone, PartialEq)]
pub struct MethodRun {
    pub method: Method,
    /// The optimised pattern (None for the non-redundant robot).
    pub pattern: Option<SwitchingPattern>,
    /// The δ used per segment (0 where a segment had no feasible δ).
    pub deltas: Vec<f64>,
    pub profile: Profile,
}

impl MethodRun {
    /// The pattern is usable: every segment has a δ and every corner switch is feasible.
    pub fn feasible(&self) -> bool {
        self.pattern.as_ref().is_none_or(|p| p.feasible)
    }
}

/// What a method runs with on a trajectory, chosen on the nominal geometry: the optimised pattern
/// (None for the non-redundant robot), the δ per segment (0 where a segment has no feasible δ)
/// and the joint errors (no prismatic error for the 3RRR, whose δ is locked).
#[derive(Debug, Clone, PartialEq)]
pub struct MethodPlan {
    pub pattern: Option<SwitchingPattern>,
    pub deltas: Vec<f64>,
    pub errors: JointErrors,
}

impl MethodPlan {
    /// The pattern is usable: every segment has a δ and every corner switch is feasible.
    pub fn feasible(&self) -> bool {
        self.pattern.as_ref().is_none_or(|p| p.feasible)
    }
}

/// Plans `method` on `trajectory` over the `nominal` geometry (§III-B).
pub fn plan_method(
    nominal: &Geometry,
    trajectory: &Trajectory,
    method: Method,
    settings: &OptimiserSettings,
    errors: &JointErrors,
) -> Result<MethodPlan, PatternError> {
    Ok(match method.criterion() {
        None => MethodPlan {
            pattern: None,
            deltas: vec![0.0; trajectory.segments().len()],
            errors: errors.with_prismatic(0.0)?,
        },
        Some(criterion) => {
            let settings = OptimiserSettings {
                criterion,
                ..*settings
            };
            let pattern = optimise_pattern(nominal, trajectory, &settings)?;
            MethodPlan {
                deltas: pattern.deltas_or(0.0),
                pattern: Some(pattern),
                errors: *errors,
            }
        }
    })
}

/// Runs `method` on `trajectory`: the pattern is optimised on `nominal`, the errors are evaluated
/// on `actual` (the same geometry, or a mistuned one for Table III).
pub fn run_method(
    nominal: &Geometry,
    actual: &Geometry,
    trajectory: &Trajectory,
    method: Method,
    settings: &OptimiserSettings,
    errors: &JointErrors,
    nonlinear: bool,
) -> Result<MethodRun, PatternError> {
    let plan = plan_method(nominal, trajectory, method, settings, errors)?;
    let profile = profile(
        actual,
        trajectory,
        settings.sampling,
        &plan.deltas,
        settings.mode,
        &plan.errors,
        nonlinear,
    )?;
    Ok(MethodRun {
        method,
        pattern: plan.pattern,
        deltas: plan.deltas,
        profile,
    })
}

/// The continuous-redundancy baseline: δ optimised for `criterion` independently at every sample
/// (what a robot that moves δ all the time could reach; no switching, no locking). Samples where
/// no δ is feasible keep δ = 0 and show as unreachable or singular.
pub fn run_continuous(
    geometry: &Geometry,
    trajectory: &Trajectory,
    criterion: Criterion,
    settings: &OptimiserSettings,
    errors: &JointErrors,
) -> Result<Profile, PatternError> {
    let settings = OptimiserSettings {
        criterion,
        ..*settings
    };
    Ok(profile_with(
        geometry,
        trajectory,
        settings.sampling,
        settings.mode,
        errors,
        false,
        |_, pose| continuous_delta(geometry, pose, &settings),
    )?)
}

/// The δ of the continuous baseline at one pose: the best for `settings.criterion` there, 0 where
/// none is feasible.
pub fn continuous_delta(geometry: &Geometry, pose: &Pose, settings: &OptimiserSettings) -> f64 {
    PreparedSegment::new(geometry, std::slice::from_ref(pose), settings.mode)
        .ok()
        .and_then(|one| optimise_segment(geometry, &one, settings).best)
        .map_or(0.0, |(delta, _)| delta)
}
