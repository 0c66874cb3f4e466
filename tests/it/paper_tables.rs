//! Table II and Table III against the paper, cell by cell.
//!
//! The paper's values are typed here from its text (independently of the copy the analysis
//! prints beside its own). Every cell has a tolerance against the paper and the reason for it;
//! ours is also held to the value published in `docs/reproduction.md` (to its printed digits),
//! so that any change of a cell fails here and the document has to follow. The table in the
//! document is rendered from the cells below and checked line by line.
//!
//! Every improvement sign the paper claims is checked; the cells where ours differs are named
//! (`SIGN_DEVIATIONS`) with the reason, and a test checks that reason.

use prrr::kinematics::*;
use prrr::planning::analysis::{table2, table3};
use prrr::planning::method::{run_method, Method};
use prrr::planning::optimiser::OptimiserSettings;
use prrr::planning::trajectory::{PaperTrajectory, Trajectory};

use PaperTrajectory::{I, II, III};
use Reason::*;

/// Why a cell may differ from the paper by its tolerance.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Reason {
    /// 3RRR Δxy: the paper gives no vertices; ours were fitted so that this column matches. The
    /// tolerance is the fit's residual (six corners per triangle cannot match nine cells exactly).
    Fitted,
    /// 3RRR Δφ: the same fitted triangles, not fitted on Δφ.
    FittedTriangle,
    /// η and γ columns: predictions on the fitted triangles, not fitted. The optimiser's δ per
    /// side follows the vertices, so a small change of a vertex moves these cells more.
    Predicted,
    /// The 3RRR passes a type-II singularity: the value is how close one of the 51 samples
    /// falls to it, not a property of the robot; only "singular and huge" is compared.
    Singular,
}

impl Reason {
    fn text(self) -> &'static str {
        match self {
            Fitted => "vertices fitted to this column",
            FittedTriangle => "fitted triangle (fit on Δxy)",
            Predicted => "prediction on the fitted triangle",
            Singular => "singular: sample-dependent",
        }
    }
}

/// One cell of Table II: paper, ours (as published), tolerance against the paper [%], reason.
struct Cell {
    trajectory: PaperTrajectory,
    phi_deg: f64,
    method: Method,
    rotation: bool,
    paper: f64,
    ours: f64,
    tolerance_pct: f64,
    reason: Reason,
}

use Method::{Dexterity as Eta, Gain, NonRedundant as Rrr};

/// (paper, ours, tolerance %, reason) of one value.
type Value = (f64, f64, f64, Reason);

/// (trajectory, φ, method, Δxy [mm], Δφ [°])
#[rustfmt::skip]
const TABLE2: [(PaperTrajectory, f64, Method, Value, Value); 27] = [
    (I, -45.0, Rrr,   (764.77, 2641.14, f64::NAN, Singular),  (2954.45, 745.55, f64::NAN, Singular)),
    (I, -45.0, Eta,   (10.30, 6.48, 40.0, Predicted),         (1.07, 1.01, 10.0, Predicted)),
    (I, -45.0, Gain,  (6.57, 4.95, 30.0, Predicted),          (1.26, 1.24, 5.0, Predicted)),
    (I, 0.0, Rrr,     (6.60, 6.29, 10.0, Fitted),             (1.76, 1.52, 20.0, FittedTriangle)),
    (I, 0.0, Eta,     (3.61, 3.80, 10.0, Predicted),          (0.61, 0.80, 35.0, Predicted)),
    (I, 0.0, Gain,    (3.76, 3.51, 10.0, Predicted),          (0.64, 0.66, 10.0, Predicted)),
    (I, 45.0, Rrr,    (6.34, 7.42, 20.0, Fitted),             (7.02, 9.39, 40.0, FittedTriangle)),
    (I, 45.0, Eta,    (3.60, 5.10, 45.0, Predicted),          (5.46, 6.36, 20.0, Predicted)),
    (I, 45.0, Gain,   (3.85, 4.50, 20.0, Predicted),          (5.34, 6.11, 20.0, Predicted)),
    (II, -45.0, Rrr,  (54.01, 64.57, 25.0, Fitted),           (11.10, 13.16, 25.0, FittedTriangle)),
    (II, -45.0, Eta,  (2.42, 2.57, 10.0, Predicted),          (0.50, 0.51, 5.0, Predicted)),
    (II, -45.0, Gain, (2.26, 2.20, 10.0, Predicted),          (0.47, 0.45, 10.0, Predicted)),
    (II, 0.0, Rrr,    (4.98, 4.71, 10.0, Fitted),             (2.23, 2.17, 10.0, FittedTriangle)),
    (II, 0.0, Eta,    (2.14, 2.86, 40.0, Predicted),          (0.81, 0.80, 5.0, Predicted)),
    (II, 0.0, Gain,   (2.02, 2.55, 30.0, Predicted),          (0.75, 0.80, 15.0, Predicted)),
    (II, 45.0, Rrr,   (6.01, 5.58, 15.0, Fitted),             (2.62, 2.81, 15.0, FittedTriangle)),
    (II, 45.0, Eta,   (4.52, 3.89, 20.0, Predicted),          (1.77, 1.94, 15.0, Predicted)),
    (II, 45.0, Gain,  (3.87, 4.20, 15.0, Predicted),          (1.71, 1.77, 10.0, Predicted)),
    (III, -45.0, Rrr, (2.34, 2.45, 10.0, Fitted),             (0.61, 0.57, 10.0, FittedTriangle)),
    (III, -45.0, Eta, (3.49, 2.02, 50.0, Predicted),          (0.65, 0.56, 20.0, Predicted)),
    (III, -45.0, Gain,(1.92, 2.02, 10.0, Predicted),          (0.60, 0.56, 10.0, Predicted)),
    (III, 0.0, Rrr,   (2.35, 2.36, 5.0, Fitted),              (1.06, 1.11, 10.0, FittedTriangle)),
    (III, 0.0, Eta,   (2.38, 2.43, 5.0, Predicted),           (1.09, 1.17, 15.0, Predicted)),
    (III, 0.0, Gain,  (2.03, 2.45, 25.0, Predicted),          (1.02, 1.19, 20.0, Predicted)),
    (III, 45.0, Rrr,  (16.27, 17.58, 15.0, Fitted),           (5.06, 5.38, 10.0, FittedTriangle)),
    (III, 45.0, Eta,  (28.22, 23.20, 25.0, Predicted),        (8.41, 10.13, 25.0, Predicted)),
    (III, 45.0, Gain, (15.68, 15.98, 5.0, Predicted),         (5.17, 5.66, 15.0, Predicted)),
];

/// The paper's printed improvements over the 3RRR [%]: (η Δxy, η Δφ, γ Δxy, γ Δφ) per case.
#[rustfmt::skip]
const PAPER_IMPROVEMENTS: [(PaperTrajectory, f64, [f64; 4]); 9] = [
    (I, -45.0, [99.7, 99.9, 99.8, 99.8]),
    (I, 0.0, [45.4, 65.4, 43.0, 63.7]),
    (I, 45.0, [43.3, 22.3, 39.4, 24.0]),
    (II, -45.0, [95.5, 95.5, 95.8, 95.8]),
    (II, 0.0, [57.0, 63.8, 59.4, 66.3]),
    (II, 45.0, [24.7, 32.5, 35.6, 34.9]),
    (III, -45.0, [-49.0, -7.1, 17.8, 0.7]),
    (III, 0.0, [-1.3, -2.1, 13.4, 4.2]),
    (III, 45.0, [-73.4, -66.1, 3.7, -2.2]),
];

/// Improvements whose sign differs from the paper's: (trajectory, φ, method, rotation?).
/// III(−45°) η: on our triangle η and γ choose the same pattern (every side at δ = −500 mm, the
/// end of the range), so η improves like γ where the paper's η pattern made things worse.
/// III(0°) γ: the γ pattern lowers the largest γ along the trajectory (what it optimises) but
/// not the largest error bound: γ is a proxy of eq 14, and on this triangle the proxy and the
/// bound disagree by a few per cent, within the spread the fitted vertices leave.
const SIGN_DEVIATIONS: [(PaperTrajectory, f64, Method, bool); 4] = [
    (III, -45.0, Eta, false),
    (III, -45.0, Eta, true),
    (III, 0.0, Gain, false),
    (III, 0.0, Gain, true),
];

fn cells() -> Vec<Cell> {
    TABLE2
        .iter()
        .flat_map(|&(trajectory, phi_deg, method, xy, phi)| {
            [(false, xy), (true, phi)].map(|(rotation, (paper, ours, tolerance_pct, reason))| {
                Cell {
                    trajectory,
                    phi_deg,
                    method,
                    rotation,
                    paper,
                    ours,
                    tolerance_pct,
                    reason,
                }
            })
        })
        .collect()
}

fn rows() -> Vec<table2::Table2Row> {
    table2::table2(
        &Geometry::table_i(),
        &OptimiserSettings::default(),
        &JointErrors::paper(),
    )
    .unwrap()
}

fn find(rows: &[table2::Table2Row], t: PaperTrajectory, phi: f64, m: Method) -> &table2::Table2Row {
    rows.iter()
        .find(|r| r.trajectory == t && r.phi_deg == phi && r.method == m)
        .unwrap()
}

fn method_label(m: Method) -> &'static str {
    match m {
        Rrr => "3RRR",
        Eta => "η",
        Gain => "γ",
    }
}

/// The line of `docs/reproduction.md` for a cell.
fn doc_line(c: &Cell) -> String {
    let (what, unit) = if c.rotation {
        ("Δφ", "°")
    } else {
        ("Δxy", "mm")
    };
    let diff = if c.reason == Singular {
        "—".to_string()
    } else {
        format!("{:+.1} %", 100.0 * (c.ours - c.paper) / c.paper)
    };
    let tol = if c.tolerance_pct.is_nan() {
        "> 100 mm or ° (singular)".to_string()
    } else {
        format!("± {:.0} %", c.tolerance_pct)
    };
    format!(
        "| {}({:.0}°) | {} | {} [{}] | {:.2} | {:.2} | {} | {} | {} |",
        c.trajectory,
        c.phi_deg,
        method_label(c.method),
        what,
        unit,
        c.paper,
        c.ours,
        diff,
        tol,
        c.reason.text()
    )
}

#[test]
fn table2_every_cell_within_its_documented_tolerance_of_the_paper() {
    let rows = rows();
    assert_eq!(rows.len(), 27);
    for c in cells() {
        let r = find(&rows, c.trajectory, c.phi_deg, c.method);
        let ours = if c.rotation {
            r.dphi_max_deg
        } else {
            r.dxy_max_mm
        };
        let name = format!(
            "{}({}°) {} {}",
            c.trajectory,
            c.phi_deg,
            c.method,
            if c.rotation { "Δφ" } else { "Δxy" }
        );
        // Ours is what docs/reproduction.md publishes (to its two printed decimals).
        assert!(
            (ours - c.ours).abs() <= 0.005 + 1e-9 * c.ours,
            "{name}: {ours} but the documented value is {}",
            c.ours
        );
        // The paper's value this test holds is that of the analysis' own copy.
        let printed = if c.rotation { r.paper.1 } else { r.paper.0 };
        assert_eq!(
            printed, c.paper,
            "{name}: the analysis prints another paper value"
        );
        if c.reason == Singular {
            assert!(r.singular && ours > 100.0, "{name}: {r:?}");
            continue;
        }
        assert!(!r.singular && r.feasible, "{name}: {r:?}");
        let deviation = 100.0 * (ours - c.paper) / c.paper;
        assert!(
            deviation.abs() <= c.tolerance_pct,
            "{name}: {deviation:+.1} % from the paper, tolerance {} % ({})",
            c.tolerance_pct,
            c.reason.text()
        );
    }
}

#[test]
fn table2_improvement_signs_are_the_papers_except_the_named_deviations() {
    let rows = rows();
    for (t, phi, paper) in PAPER_IMPROVEMENTS {
        for (k, (m, rotation)) in [(Eta, false), (Eta, true), (Gain, false), (Gain, true)]
            .into_iter()
            .enumerate()
        {
            let r = find(&rows, t, phi, m);
            let ours = if rotation {
                r.improvement_phi_pct
            } else {
                r.improvement_xy_pct
            };
            let deviates = SIGN_DEVIATIONS.contains(&(t, phi, m, rotation));
            let same = ours.signum() == paper[k].signum();
            assert_eq!(
                same, !deviates,
                "{t}({phi}°) {m} {}: ours {ours:+.1} %, paper {:+.1} %; deviation named: {deviates}",
                if rotation { "Δφ" } else { "Δxy" },
                paper[k]
            );
        }
        // The paper's headline: on I and II both criteria improve both errors.
        if t != III {
            for m in [Eta, Gain] {
                let r = find(&rows, t, phi, m);
                assert!(r.improvement_xy_pct > 20.0 && r.improvement_phi_pct > 20.0);
            }
        }
    }
    // III: "using η caused a decrease of the achievable accuracy" — ours at 0° and 45°; γ does
    // better than η on Δxy at every φ of III (ties where both choose the same pattern).
    for phi in [0.0, 45.0] {
        assert!(find(&rows, III, phi, Eta).improvement_xy_pct < 0.0);
    }
    for phi in table2::PHI_DEG {
        assert!(
            find(&rows, III, phi, Gain).dxy_max_mm <= find(&rows, III, phi, Eta).dxy_max_mm + 0.5
        );
    }
}

/// Largest γ along a trajectory with δ per side.
fn largest_gamma(t: &Trajectory, deltas: &[f64]) -> f64 {
    let g = Geometry::table_i();
    let p = prrr::planning::profile::profile(
        &g,
        t,
        Default::default(),
        deltas,
        WorkingMode::default(),
        &JointErrors::paper(),
        false,
    )
    .unwrap();
    p.points.iter().map(|q| q.gamma).fold(0.0, f64::max)
}

#[test]
fn the_named_deviations_have_the_documented_cause() {
    let rows = rows();
    // III(−45°): η and γ choose the same δ on every side, at the end of the δ range.
    let (eta, gain) = (find(&rows, III, -45.0, Eta), find(&rows, III, -45.0, Gain));
    assert_eq!(eta.deltas, gain.deltas);
    assert!(
        gain.deltas.iter().all(|d| (d + 0.5).abs() < 1e-9),
        "{:?}",
        gain.deltas
    );
    // III(0°): the γ pattern has a smaller largest γ than δ = 0, and a larger largest bound.
    let t = Trajectory::paper(III, 0.0);
    let gain = find(&rows, III, 0.0, Gain);
    let base = find(&rows, III, 0.0, Rrr);
    assert!(largest_gamma(&t, &gain.deltas) < largest_gamma(&t, &[0.0; 3]));
    assert!(gain.dxy_max_mm > base.dxy_max_mm && gain.dxy_max_mm < 1.1 * base.dxy_max_mm);
}

#[test]
fn docs_reproduction_holds_the_same_table2() {
    // The workspace root: this module is also built by crates/planning/tests/reference.rs.
    let doc = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .ancestors()
        .map(|dir| dir.join("docs/reproduction.md"))
        .find(|path| path.is_file())
        .and_then(|path| std::fs::read_to_string(path).ok())
        .expect("docs/reproduction.md");
    for c in cells() {
        let line = doc_line(&c);
        assert!(
            doc.contains(&line),
            "docs/reproduction.md lacks the line\n{line}"
        );
    }
}

/// Table III: (statistic, paper 3RRR, η, γ, ours 3RRR, η, γ) over all evaluated cases of the
/// default scenario; Δxy in mm, Δφ in degrees.
#[rustfmt::skip]
const TABLE3: [(&str, [f64; 3], [f64; 3]); 4] = [
    ("μ(Δxy)", [8.13, 9.56, 2.73], [121.25, 3.13, 3.01]),
    ("μ(Δφ)", [2.53, 3.13, 0.94], [33.56, 1.09, 1.03]),
    ("σ(Δxy)", [74.75, 236.91, 3.6], [450.63, 2.44, 2.24]),
    ("σ(Δφ)", [23.82, 71.03, 1.32], [136.41, 1.06, 0.97]),
];

/// Tolerance of ours against the paper for the γ column [%]: the scenario's shapes are our own
/// seeded draw (the paper lists none), so only the γ column, which stays away from
/// singularities, is comparable in value; the 3RRR and η columns are dominated by how close a
/// few cases come to a singularity.
const TABLE3_GAIN_TOLERANCE_PCT: [f64; 4] = [15.0, 15.0, 45.0, 35.0];

#[test]
fn table3_against_the_paper() {
    let g = Geometry::table_i();
    let t = table3::table3(
        &g,
        &table3::ScenarioConfig::default(),
        &OptimiserSettings::default(),
        &JointErrors::paper(),
        &|| {},
    )
    .unwrap();
    let value = |row: usize, m: usize| {
        let (xy, phi) = t.all[m];
        match row {
            0 => xy.mean * 1e3,
            1 => phi.mean.to_degrees(),
            2 => xy.std * 1e3,
            _ => phi.std.to_degrees(),
        }
    };
    for (row, (name, paper, ours)) in TABLE3.iter().enumerate() {
        for (m, documented) in ours.iter().enumerate() {
            let v = value(row, m);
            assert!(
                (v - documented).abs() <= 0.005 + 1e-9 * v,
                "{name} {}: {v} but documented {documented}",
                Method::ALL[m],
            );
        }
        let dev = 100.0 * (value(row, 2) - paper[2]) / paper[2];
        assert!(
            dev.abs() <= TABLE3_GAIN_TOLERANCE_PCT[row],
            "{name} γ: {dev:+.1} % from the paper"
        );
        // The paper's claims: γ improves on the 3RRR, and by more than 60 % (the paper: 63–95 %).
        assert!(value(row, 2) < 0.4 * value(row, 0), "{name}");
        // γ does better than η in every statistic.
        assert!(value(row, 2) < value(row, 1), "{name}");
    }
    assert_eq!(t.all[0].0.count, 125);
    // Deviation: the paper's η is worse than the 3RRR on average (its patterns at 30° and 60°
    // were inappropriate); ours improves like γ. Named here so that a change shows.
    assert!(value(0, 1) < value(0, 0));
}

#[test]
fn the_3rrr_baseline_has_delta_zero_and_no_prismatic_error() {
    // The convention behind every 3RRR cell: δ = 0 and Δδ = 0.
    let g = Geometry::table_i();
    let t = Trajectory::paper(I, 0.0);
    let run = run_method(
        &g,
        &g,
        &t,
        Rrr,
        &OptimiserSettings::default(),
        &JointErrors::paper(),
        false,
    )
    .unwrap();
    let with_prismatic = prrr::planning::profile::profile(
        &g,
        &t,
        Default::default(),
        &[0.0; 3],
        WorkingMode::default(),
        &JointErrors::paper(),
        false,
    )
    .unwrap();
    assert!(run.profile.summary.dxy_max < with_prismatic.summary.dxy_max);
}
