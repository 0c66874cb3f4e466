//! The summary of one system run: the largest pose errors over the trajectory — linear bound,
//! nonlinear worst case, the physical error (forward kinematics of the true joints) and the
//! encoders' view (of the measured joints) — the joint errors against the error model's Δθ, Δδ,
//! and the time the trajectory waited for the joints to be in position.

use std::fmt::Write;

use crate::harness::simulation::SimulationResult;
use crate::planning::method::Method;

use super::robot::{Scenario, DDELTA, DTHETA, JOINTS, MANIPULATOR};
use super::SystemError;

/// Maxima over one run (SI units: m, rad, s).
#[derive(Debug, Clone, PartialEq)]
pub struct Summary {
    pub method: Method,
    pub scenario: Scenario,
    /// Simulated time span [s].
    pub duration: f64,
    /// max err_xy and err_phi (eq 14, 21).
    pub bound: [f64; 2],
    /// max nl_err_xy and nl_err_phi.
    pub nonlinear: [f64; 2],
    /// max dev_phys_xy and |dev_phys_phi|: the physical pose error.
    pub physical: [f64; 2],
    /// max dev_xy and |dev_phi|: the pose error the encoders see.
    pub encoder: [f64; 2],
    /// max |following_error| per joint (θ1, θ2, θ3 in rad, δ in m).
    pub following_error: [f64; 4],
    /// max |true joint − setpoint| per joint divided by its joint error (Δθ, Δδ).
    pub joint_ratio: [f64; 4],
    /// While the platform moves (`switching` false, the pose changing): max |δ following
    /// error| and max |δ_true − δ| [m].
    pub delta_moving: [f64; 2],
    /// Total time waited for the joints to be in position [s], and per corner (1-based side
    /// entered after the wait, time waited there).
    pub wait_total: f64,
    pub waits: Vec<(usize, f64)>,
}

/// The column `component.variable` of `result`.
pub fn column(
    result: &SimulationResult,
    component: &str,
    variable: &str,
) -> Result<Vec<f64>, SystemError> {
    let name = format!("{component}.{variable}");
    result.column(&name).ok_or(SystemError::MissingColumn(name))
}

fn max_abs(values: &[f64]) -> f64 {
    values.iter().fold(0.0, |m: f64, v| m.max(v.abs()))
}

/// `a − b` for angles, wrapped into [−π, π] (the setpoints are reported in (−π, π], a modulo
/// drive's position in its own turn).
fn angle_difference(a: f64, b: f64) -> f64 {
    let d = a - b;
    d - std::f64::consts::TAU * (d / std::f64::consts::TAU).round()
}

impl Summary {
    /// Summarises a run of the system of [`super::robot`] recording at least
    /// [`super::robot::recorded`].
    pub fn of(
        method: Method,
        scenario: Scenario,
        result: &SimulationResult,
    ) -> Result<Self, SystemError> {
        let col = |v: &str| column(result, MANIPULATOR, v);
        let m = |v: &str| col(v).map(|c| max_abs(&c));
        let mut following_error = [0.0; 4];
        let mut joint_ratio = [0.0; 4];
        for (k, joint) in JOINTS.iter().enumerate() {
            following_error[k] = max_abs(&column(result, joint.drive, "following_error")?);
            let truth = column(result, joint.drive, "position")?;
            let setpoint = col(joint.setpoint)?;
            let (worst, unit) = if joint.linear {
                let d: Vec<f64> = truth.iter().zip(&setpoint).map(|(a, b)| a - b).collect();
                (max_abs(&d), DDELTA)
            } else {
                let d: Vec<f64> = truth
                    .iter()
                    .zip(&setpoint)
                    .map(|(a, b)| angle_difference(*a, *b))
                    .collect();
                (max_abs(&d), DTHETA)
            };
            joint_ratio[k] = worst / unit;
        }
        let (x, y, switching) = (col("x")?, col("y")?, col("switching")?);
        let delta_drive = JOINTS[3].drive;
        let (fe, truth, setpoint) = (
            column(result, delta_drive, "following_error")?,
            column(result, delta_drive, "position")?,
            col(JOINTS[3].setpoint)?,
        );
        let mut delta_moving = [0.0f64; 2];
        for k in 1..x.len() {
            let moving = switching[k] == 0.0 && (x[k] != x[k - 1] || y[k] != y[k - 1]);
            if moving {
                delta_moving[0] = delta_moving[0].max(fe[k].abs());
                delta_moving[1] = delta_moving[1].max((truth[k] - setpoint[k]).abs());
            }
        }
        let (wait, segment) = (col("wait_time")?, col("segment")?);
        let mut waits: Vec<(usize, f64)> = Vec::new();
        for k in 1..wait.len() {
            let dw = wait[k] - wait[k - 1];
            if dw > 0.0 {
                let side = segment[k] as usize;
                match waits.last_mut() {
                    Some((s, w)) if *s == side => *w += dw,
                    _ => waits.push((side, dw)),
                }
            }
        }
        Ok(Self {
            method,
            scenario,
            duration: result.times.last().copied().unwrap_or(0.0)
                - result.times.first().copied().unwrap_or(0.0),
            bound: [m("err_xy")?, m("err_phi")?],
            nonlinear: [m("nl_err_xy")?, m("nl_err_phi")?],
            physical: [m("dev_phys_xy")?, m("dev_phys_phi")?],
            encoder: [m("dev_xy")?, m("dev_phi")?],
            following_error,
            joint_ratio,
            delta_moving,
            wait_total: wait.last().copied().unwrap_or(0.0) - wait.first().copied().unwrap_or(0.0),
            waits,
        })
    }
}

/// A human-readable label of a method.
pub fn label(method: Method) -> &'static str {
    match method {
        Method::NonRedundant => "3RRR (non-redundant)",
        Method::Dexterity => "3(P)RRR, eta pattern",
        Method::Gain => "3(P)RRR, gamma pattern",
    }
}

/// The summary table: per method the largest translational [mm] and orientation [deg] error of
/// each kind, then the joint errors against Δθ, Δδ, δ while the platform moves, and the waits.
pub fn table(summaries: &[Summary]) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{:<24} {:>21} {:>21} {:>21} {:>21}",
        "max over the trajectory",
        "linear bound (eq 14)",
        "nonlinear worst case",
        "physical (true joints)",
        "encoder view (meas.)"
    );
    let _ = writeln!(
        out,
        "{:<24} {:>10} {:>10} {:>10} {:>10} {:>10} {:>10} {:>10} {:>10}",
        "",
        "xy [mm]",
        "phi [deg]",
        "xy [mm]",
        "phi [deg]",
        "xy [mm]",
        "phi [deg]",
        "xy [mm]",
        "phi [deg]"
    );
    for s in summaries {
        let _ = write!(out, "{:<24}", label(s.method));
        for pair in [s.bound, s.nonlinear, s.physical, s.encoder] {
            let _ = write!(
                out,
                " {:>10.4} {:>10.5}",
                pair[0] * 1e3,
                pair[1].to_degrees()
            );
        }
        out.push('\n');
    }
    let _ = writeln!(out);
    let _ = writeln!(
        out,
        "{:<24} {:>8} {:>8} {:>8} {:>8}   {:>19}",
        "max |true - setpoint|", "θ1/Δθ", "θ2/Δθ", "θ3/Δθ", "δ/Δδ", "δ moving: |fe|, |err|"
    );
    for s in summaries {
        let r = s.joint_ratio;
        let _ = writeln!(
            out,
            "{:<24} {:>8.3} {:>8.3} {:>8.3} {:>8.3}   {:>7.2} µm {:>7.2} µm{}",
            label(s.method),
            r[0],
            r[1],
            r[2],
            r[3],
            s.delta_moving[0] * 1e6,
            s.delta_moving[1] * 1e6,
            if s.delta_moving[1] <= DDELTA && s.delta_moving[0] <= DDELTA {
                "  (<= Δδ)"
            } else {
                "  (> Δδ)"
            }
        );
    }
    let _ = writeln!(out);
    let _ = writeln!(
        out,
        "{:<24} {:>10} {:>10} {:>10} {:>10}",
        "max |following error|", "θ1 [deg]", "θ2 [deg]", "θ3 [deg]", "δ [µm]"
    );
    for s in summaries {
        let f = s.following_error;
        let _ = writeln!(
            out,
            "{:<24} {:>10.4} {:>10.4} {:>10.4} {:>10.2}",
            label(s.method),
            f[0].to_degrees(),
            f[1].to_degrees(),
            f[2].to_degrees(),
            f[3] * 1e6
        );
    }
    let _ = writeln!(out);
    for s in summaries {
        let per_corner: Vec<String> = s
            .waits
            .iter()
            .map(|(side, w)| format!("before side {side}: {:.1} ms", w * 1e3))
            .collect();
        let _ = writeln!(
            out,
            "{:<24} waited {:.1} ms in position handshakes ({})",
            label(s.method),
            s.wait_total * 1e3,
            if per_corner.is_empty() {
                "none".to_string()
            } else {
                per_corner.join(", ")
            }
        );
    }
    out
}
