//! What the switching-pattern optimiser minimises over a segment (§III-B, eq 19–20), and when a
//! δ is feasible for a segment at all.

use std::fmt;
use std::str::FromStr;

use prrr_kinematics::{condition_number, gain, KinematicsError, PoseEvaluator};

/// The index a pattern is optimised for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Criterion {
    /// Minimise the gain γ(J′) (eq 20), the paper's proposal.
    Gain,
    /// Maximise the dexterity η(J′) = 1/κ (eq 19), the classical index.
    Dexterity,
}

impl fmt::Display for Criterion {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Criterion::Gain => "gain",
            Criterion::Dexterity => "dexterity",
        })
    }
}

impl FromStr for Criterion {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "gain" => Ok(Criterion::Gain),
            "dexterity" => Ok(Criterion::Dexterity),
            _ => Err(format!("unknown criterion '{s}' (gain or dexterity)")),
        }
    }
}

/// How the samples of a segment are combined into one cost.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Aggregation {
    /// Minimax: the worst sample decides (the paper's Table II).
    #[default]
    Worst,
    /// The mean over the samples.
    Mean,
}

impl FromStr for Aggregation {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "worst" | "max" => Ok(Aggregation::Worst),
            "mean" => Ok(Aggregation::Mean),
            _ => Err(format!("unknown aggregation '{s}' (worst or mean)")),
        }
    }
}

/// Why a δ cannot serve a segment.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Infeasibility {
    /// A sample is unreachable (or δ out of range).
    Unreachable(KinematicsError),
    /// A sample sits on a type-I or type-II singularity.
    Singular,
    /// det A changes sign along the segment: a type-II singularity is crossed.
    CrossesSingularity,
}

impl fmt::Display for Infeasibility {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Infeasibility::Unreachable(e) => write!(f, "{e}"),
            Infeasibility::Singular => f.write_str("a sample is singular"),
            Infeasibility::CrossesSingularity => {
                f.write_str("det A changes sign along the segment")
            }
        }
    }
}

/// The cost of one sample under a criterion: γ, or κ = 1/η for the dexterity.
#[inline]
fn sample_value(criterion: Criterion, k: &nalgebra::Matrix3<f64>) -> f64 {
    match criterion {
        Criterion::Gain => gain(k),
        Criterion::Dexterity => condition_number(k),
    }
}

/// The cost of holding `delta` over the samples `samples` (lower is better): the largest γ or κ
/// (minimax), or the mean γ or 1/mean η. Err says why the δ is infeasible.
pub fn segment_cost(
    samples: &[PoseEvaluator<'_>],
    delta: f64,
    criterion: Criterion,
    aggregation: Aggregation,
) -> Result<f64, Infeasibility> {
    let mut sign = 0.0;
    let mut worst = 0.0f64;
    let mut sum = 0.0;
    for sample in samples {
        let (_, jac, homogenised) = sample
            .jacobians(delta)
            .map_err(Infeasibility::Unreachable)?;
        if jac.singular() {
            return Err(Infeasibility::Singular);
        }
        let s = jac.det_a.signum();
        if sign == 0.0 {
            sign = s;
        } else if s != sign {
            return Err(Infeasibility::CrossesSingularity);
        }
        let k = homogenised.fixed_view::<3, 3>(0, 0).into_owned();
        let value = sample_value(criterion, &k);
        match aggregation {
            Aggregation::Worst => worst = worst.max(value),
            Aggregation::Mean => {
                sum += match criterion {
                    Criterion::Gain => value,
                    Criterion::Dexterity => 1.0 / value,
                }
            }
        }
    }
    Ok(match (aggregation, criterion) {
        (Aggregation::Worst, _) => worst,
        (Aggregation::Mean, Criterion::Gain) => sum / samples.len() as f64,
        (Aggregation::Mean, Criterion::Dexterity) => samples.len() as f64 / sum,
    })
}
