//! Table II of the paper: trajectories I, II, III at φ = −45°, 0°, 45°, the non-redundant 3RRR
//! against the η- and γ-optimised 3(P)RRR (§IV-A).

use std::io::Write;

use rayon::prelude::*;

use crate::criterion::Criterion;
use crate::method::{run_continuous, run_method, Method, MethodRun};
use crate::optimiser::{OptimiserSettings, PatternError};
use crate::trajectory::{PaperTrajectory, Trajectory};
use prrr_kinematics::{Geometry, JointErrors};

use super::format::{improvement_pct, join_deltas, TextTable};

/// The orientations of Table II [deg].
pub const PHI_DEG: [f64; 3] = [-45.0, 0.0, 45.0];

/// One cell group of Table II: a trajectory, an orientation and a method.
#[derive(Debug, Clone, PartialEq)]
pub struct Table2Row {
    pub trajectory: PaperTrajectory,
    pub phi_deg: f64,
    pub method: Method,
    pub dxy_max_mm: f64,
    pub dphi_max_deg: f64,
    /// Improvement against the 3RRR row of the same case [%] (0 for the 3RRR itself).
    pub improvement_xy_pct: f64,
    pub improvement_phi_pct: f64,
    pub singular: bool,
    pub feasible: bool,
    pub corner_adjusted: bool,
    /// δ per side [m].
    pub deltas: Vec<f64>,
    /// The nonlinear worst case through FK next to the linear bound.
    pub nonlinear_dxy_max_mm: f64,
    pub nonlinear_dphi_max_deg: f64,
    /// The paper's printed values (Δxy̅_max [mm], Δφ̅_max [°]) for comparison.
    pub paper: (f64, f64),
    /// The continuous-redundancy baseline (pointwise optimal δ for γ) of the same case, for
    /// comparison: (Δxy̅_max [mm], Δφ̅_max [°]).
    pub continuous: (f64, f64),
}

/// The paper's Table II: per trajectory and φ, (Δxy̅, Δφ̅) for 3RRR, η and γ.
fn paper_values(t: PaperTrajectory, phi_deg: f64, m: Method) -> (f64, f64) {
    let rows: [[(f64, f64); 3]; 9] = [
        [(764.77, 2954.45), (10.30, 1.07), (6.57, 1.26)],
        [(6.60, 1.76), (3.61, 0.61), (3.76, 0.64)],
        [(6.34, 7.02), (3.60, 5.46), (3.85, 5.34)],
        [(54.01, 11.10), (2.42, 0.50), (2.26, 0.47)],
        [(4.98, 2.23), (2.14, 0.81), (2.02, 0.75)],
        [(6.01, 2.62), (4.52, 1.77), (3.87, 1.71)],
        [(2.34, 0.61), (3.49, 0.65), (1.92, 0.60)],
        [(2.35, 1.06), (2.38, 1.09), (2.03, 1.02)],
        [(16.27, 5.06), (28.22, 8.41), (15.68, 5.17)],
    ];
    let ti = PaperTrajectory::ALL.iter().position(|x| *x == t).unwrap();
    let pi = PHI_DEG.iter().position(|p| *p == phi_deg).unwrap_or(1);
    let mi = Method::ALL.iter().position(|x| *x == m).unwrap();
    rows[ti * 3 + pi][mi]
}

/// Computes every row of Table II (the nine cases in parallel; output independent of threads).
pub fn table2(
    geometry: &Geometry,
    settings: &OptimiserSettings,
    errors: &JointErrors,
) -> Result<Vec<Table2Row>, PatternError> {
    let cases: Vec<(PaperTrajectory, f64)> = PaperTrajectory::ALL
        .iter()
        .flat_map(|&t| PHI_DEG.iter().map(move |&p| (t, p)))
        .collect();
    let groups: Vec<Vec<Table2Row>> = cases
        .par_iter()
        .map(|&(t, phi_deg)| {
            let trajectory = Trajectory::paper(t, phi_deg.to_radians());
            let runs: Vec<MethodRun> = Method::ALL
                .iter()
                .map(|&m| run_method(geometry, geometry, &trajectory, m, settings, errors, true))
                .collect::<Result<_, _>>()?;
            let base = runs[0].profile.summary;
            let cont =
                run_continuous(geometry, &trajectory, Criterion::Gain, settings, errors)?.summary;
            Ok(runs
                .iter()
                .map(|run| {
                    let s = run.profile.summary;
                    Table2Row {
                        trajectory: t,
                        phi_deg,
                        method: run.method,
                        dxy_max_mm: s.dxy_max * 1e3,
                        dphi_max_deg: s.dphi_max.to_degrees(),
                        improvement_xy_pct: improvement_pct(base.dxy_max, s.dxy_max),
                        improvement_phi_pct: improvement_pct(base.dphi_max, s.dphi_max),
                        singular: s.singular,
                        feasible: run.feasible(),
                        corner_adjusted: run.pattern.as_ref().is_some_and(|p| p.corner_adjusted),
                        deltas: run.deltas.clone(),
                        nonlinear_dxy_max_mm: s.nonlinear_dxy_max.unwrap_or(f64::NAN) * 1e3,
                        nonlinear_dphi_max_deg: s
                            .nonlinear_dphi_max
                            .unwrap_or(f64::NAN)
                            .to_degrees(),
                        paper: paper_values(t, phi_deg, run.method),
                        continuous: (cont.dxy_max * 1e3, cont.dphi_max.to_degrees()),
                    }
                })
                .collect())
        })
        .collect::<Result<_, PatternError>>()?;
    Ok(groups.into_iter().flatten().collect())
}

/// The CSV columns of `prrr analyze table2 --csv`.
pub const CSV_COLUMNS: [&str; 18] = [
    "trajectory",
    "phi_deg",
    "method",
    "dxy_max_mm",
    "dphi_max_deg",
    "improvement_xy_pct",
    "improvement_phi_pct",
    "singular",
    "feasible",
    "deltas",
    "corner_adjusted",
    "nl_dxy_max_mm",
    "nl_dphi_max_deg",
    "paper_dxy_max_mm",
    "paper_dphi_max_deg",
    "dxy_vs_paper_pct",
    "continuous_dxy_max_mm",
    "continuous_dphi_max_deg",
];

pub fn write_csv(rows: &[Table2Row], out: impl Write) -> Result<(), csv::Error> {
    let mut w = csv::Writer::from_writer(out);
    w.write_record(CSV_COLUMNS)?;
    for r in rows {
        w.write_record([
            r.trajectory.to_string(),
            r.phi_deg.to_string(),
            r.method.to_string(),
            r.dxy_max_mm.to_string(),
            r.dphi_max_deg.to_string(),
            r.improvement_xy_pct.to_string(),
            r.improvement_phi_pct.to_string(),
            u8::from(r.singular).to_string(),
            u8::from(r.feasible).to_string(),
            join_deltas(&r.deltas),
            u8::from(r.corner_adjusted).to_string(),
            r.nonlinear_dxy_max_mm.to_string(),
            r.nonlinear_dphi_max_deg.to_string(),
            r.paper.0.to_string(),
            r.paper.1.to_string(),
            (100.0 * (r.dxy_max_mm - r.paper.0) / r.paper.0).to_string(),
            r.continuous.0.to_string(),
            r.continuous.1.to_string(),
        ])?;
    }
    w.flush()?;
    Ok(())
}

/// The printed table: ours next to the paper's, flags spelled out.
pub fn format_table(rows: &[Table2Row]) -> String {
    let mut t = TextTable::new(&[
        "case",
        "method",
        "Δxy max [mm]",
        "(paper)",
        "Δφ max [°]",
        "(paper)",
        "xy %",
        "φ %",
        "nonlin Δxy",
        "nonlin Δφ",
        "δ per side [mm]",
        "flags",
    ]);
    let mut last_case = None;
    for r in rows {
        let case = (r.trajectory, r.phi_deg.to_bits());
        if last_case.is_some_and(|c| c != case) {
            t.row(vec![]);
        }
        last_case = Some(case);
        let mut flags = Vec::new();
        if r.singular {
            flags.push("singular");
        }
        if !r.feasible {
            flags.push("infeasible");
        }
        if r.corner_adjusted {
            flags.push("corner-adjusted");
        }
        t.row(vec![
            format!("{}({:.0}°)", r.trajectory, r.phi_deg),
            r.method.to_string(),
            format!("{:.2}", r.dxy_max_mm),
            format!("{:.2}", r.paper.0),
            format!("{:.2}", r.dphi_max_deg),
            format!("{:.2}", r.paper.1),
            format!("{:.1}", r.improvement_xy_pct),
            format!("{:.1}", r.improvement_phi_pct),
            format!("{:.2}", r.nonlinear_dxy_max_mm),
            format!("{:.2}", r.nonlinear_dphi_max_deg),
            r.deltas
                .iter()
                .map(|d| format!("{:.0}", d * 1e3))
                .collect::<Vec<_>>()
                .join(" "),
            flags.join(","),
        ]);
    }
    t.render()
        + "\nnonlin: worst of the 16 joint-error corners through the forward kinematics; inf where a\n\
           corner has no pose in the same assembly mode (the error box reaches a singularity).\n"
}

/// The continuous-redundancy baseline per case (pointwise optimal δ for γ).
pub fn format_continuous(rows: &[Table2Row]) -> String {
    let mut t = TextTable::new(&["case", "continuous γ: Δxy max [mm]", "Δφ max [°]"]);
    for r in rows.iter().filter(|r| r.method == Method::Gain) {
        t.row(vec![
            format!("{}({:.0}°)", r.trajectory, r.phi_deg),
            format!("{:.2}", r.continuous.0),
            format!("{:.2}", r.continuous.1),
        ]);
    }
    t.render()
}
