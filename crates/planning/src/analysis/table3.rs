//! Table III of the paper (§IV-B): a generated, seeded set of triangles and rectangles across the
//! workspace at φ = −90°…90° in 30° steps; patterns optimised on the nominal geometry, evaluated on
//! a mistuned one; mean, standard deviation and median of the largest errors per method.

use std::io::Write;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use crate::method::Method;
use crate::optimiser::OptimiserSettings;
use crate::trajectory::Trajectory;
use prrr_kinematics::{Geometry, GeometryError, JointErrors, Point, PoseEvaluator};

use super::format::{improvement_pct, TextTable};
use super::nominal_plan::{evaluate_plans, NominalPlan, StudyMethod};

/// What the scenario is made of.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScenarioConfig {
    /// Shapes of each kind (triangles, rectangles); every shape is run at every φ.
    pub shapes_per_kind: usize,
    /// Orientations [deg].
    pub phi_min_deg: f64,
    pub phi_max_deg: f64,
    pub phi_step_deg: f64,
    /// Seed of the shape generator.
    pub seed: u64,
    /// Mistuning amplitude ε [m] and its seed.
    pub mistune: f64,
    pub mistune_seed: u64,
}

impl Default for ScenarioConfig {
    fn default() -> Self {
        Self {
            shapes_per_kind: 10,
            phi_min_deg: -90.0,
            phi_max_deg: 90.0,
            phi_step_deg: 30.0,
            seed: 2008,
            mistune: 1e-3,
            mistune_seed: 1,
        }
    }
}

impl ScenarioConfig {
    pub fn orientations_deg(&self) -> Vec<f64> {
        let n = ((self.phi_max_deg - self.phi_min_deg) / self.phi_step_deg + 1e-9).floor() as usize;
        (0..=n)
            .map(|k| self.phi_min_deg + self.phi_step_deg * k as f64)
            .collect()
    }
}

/// The generated shapes: corner lists, triangles first. Centres lie in the central part of the
/// workspace, sizes 0.1–0.3 m, orientation random; a shape is kept only when the non-redundant
/// robot reaches its corners at φ = 0 (so shapes are "located all over the workspace", not
/// outside it).
pub fn generate_shapes(geometry: &Geometry, config: &ScenarioConfig) -> Vec<Vec<Point>> {
    let mut rng = ChaCha8Rng::seed_from_u64(config.seed);
    let mut shapes = Vec::new();
    for kind in 0..2 {
        let mut made = 0;
        while made < config.shapes_per_kind {
            let centre = Point::new(rng.random_range(0.25..0.95), rng.random_range(0.1..0.85));
            let size = rng.random_range(0.1..0.3);
            let rotation: f64 = rng.random_range(0.0..std::f64::consts::TAU);
            let corners: Vec<Point> = if kind == 0 {
                // Three angles at least 60° apart around the centre.
                let mut a = [0.0, rng.random_range(1.05..3.1), 0.0];
                a[2] = rng
                    .random_range((a[1] + 1.05)..(std::f64::consts::TAU - 1.05).max(a[1] + 1.06));
                a.iter()
                    .map(|t| {
                        centre
                            + Point::new((t + rotation).cos(), (t + rotation).sin()) * (size / 2.0)
                    })
                    .collect()
            } else {
                let aspect = rng.random_range(0.4..1.0);
                let (w, h) = (size, size * aspect);
                let (c, s) = (rotation.cos(), rotation.sin());
                [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
                    .iter()
                    .map(|(u, v)| {
                        let p = Point::new(u * w / 2.0, v * h / 2.0);
                        centre + Point::new(c * p.x - s * p.y, s * p.x + c * p.y)
                    })
                    .collect()
            };
            let reachable = corners.iter().all(|p| {
                PoseEvaluator::new(
                    geometry,
                    &prrr_kinematics::Pose::new(p.x, p.y, 0.0),
                    Default::default(),
                )
                .and_then(|e| e.inverse(0.0))
                .is_ok()
            });
            if reachable {
                shapes.push(corners);
                made += 1;
            }
        }
    }
    shapes
}

/// The largest errors of one method on one case.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CaseResult {
    pub dxy_max: f64,
    pub dphi_max: f64,
    pub singular: bool,
}

/// One trajectory of the scenario with its three results, or why it was skipped.
#[derive(Debug, Clone, PartialEq)]
pub struct Case {
    pub shape: usize,
    pub phi_deg: f64,
    /// Indexed like [`Method::ALL`].
    pub outcome: Result<[CaseResult; 3], String>,
}

/// μ, σ and median of a list of values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Statistics {
    pub mean: f64,
    pub std: f64,
    pub median: f64,
    pub count: usize,
}

impl Statistics {
    pub fn of(values: &[f64]) -> Self {
        let n = values.len();
        if n == 0 {
            return Self {
                mean: f64::NAN,
                std: f64::NAN,
                median: f64::NAN,
                count: 0,
            };
        }
        let mean = values.iter().sum::<f64>() / n as f64;
        let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n as f64;
        let mut sorted = values.to_vec();
        sorted.sort_by(f64::total_cmp);
        let median = if n % 2 == 1 {
            sorted[n / 2]
        } else {
            0.5 * (sorted[n / 2 - 1] + sorted[n / 2])
        };
        Self {
            mean,
            std: var.sqrt(),
            median,
            count: n,
        }
    }
}

/// The whole scenario's results.
#[derive(Debug, Clone, PartialEq)]
pub struct Table3 {
    pub config: ScenarioConfig,
    pub cases: Vec<Case>,
    /// Per method: statistics of max Δxy [m] and max Δφ [rad] over all evaluated cases…
    pub all: [(Statistics, Statistics); 3],
    /// …and over the cases where the 3RRR stays non-singular.
    pub regular: [(Statistics, Statistics); 3],
}

impl Table3 {
    /// Skipped cases grouped by reason, with counts.
    pub fn skipped(&self) -> Vec<(String, usize)> {
        let mut reasons: Vec<(String, usize)> = Vec::new();
        for case in &self.cases {
            if let Err(why) = &case.outcome {
                match reasons.iter_mut().find(|(r, _)| r == why) {
                    Some((_, n)) => *n += 1,
                    None => reasons.push((why.clone(), 1)),
                }
            }
        }
        reasons
    }
}

/// Runs the scenario (cases in parallel; the result does not depend on the thread count).
/// `on_case` is called once per finished case (for a progress bar).
pub fn table3(
    nominal: &Geometry,
    config: &ScenarioConfig,
    settings: &OptimiserSettings,
    errors: &JointErrors,
    on_case: &(dyn Fn() + Sync),
) -> Result<Table3, GeometryError> {
    let mistuned = nominal.mistuned(config.mistune, config.mistune_seed)?;
    let shapes = generate_shapes(nominal, config);
    let jobs: Vec<(usize, f64)> = config
        .orientations_deg()
        .iter()
        .flat_map(|&phi| (0..shapes.len()).map(move |s| (s, phi)))
        .collect();
    let cases: Vec<Case> = jobs
        .par_iter()
        .map(|&(shape, phi_deg)| {
            let outcome = Trajectory::polygon("case", shapes[shape].clone(), phi_deg.to_radians())
                .map_err(|e| e.to_string())
                .and_then(|t| run_case(nominal, &mistuned, &t, settings, errors));
            on_case();
            Case {
                shape,
                phi_deg,
                outcome,
            }
        })
        .collect();
    let stats = |filter: &dyn Fn(&[CaseResult; 3]) -> bool| -> [(Statistics, Statistics); 3] {
        std::array::from_fn(|m| {
            let chosen: Vec<&CaseResult> = cases
                .iter()
                .filter_map(|c| c.outcome.as_ref().ok())
                .filter(|r| filter(r))
                .map(|r| &r[m])
                .collect();
            let dxy: Vec<f64> = chosen.iter().map(|r| r.dxy_max).collect();
            let dphi: Vec<f64> = chosen.iter().map(|r| r.dphi_max).collect();
            (Statistics::of(&dxy), Statistics::of(&dphi))
        })
    };
    Ok(Table3 {
        config: *config,
        all: stats(&|_| true),
        regular: stats(&|r| !r[0].singular),
        cases,
    })
}

/// One case of the scenario: the three methods planned on `nominal`, run on `mistuned`; a case
/// where a method cannot reach every sample of the mistuned geometry or has no feasible pattern
/// is skipped with the reason.
pub fn run_case(
    nominal: &Geometry,
    mistuned: &Geometry,
    trajectory: &Trajectory,
    settings: &OptimiserSettings,
    errors: &JointErrors,
) -> Result<[CaseResult; 3], String> {
    let samples = trajectory
        .samples(settings.sampling)
        .map_err(|e| e.to_string())?;
    let plans: Vec<NominalPlan> = Method::ALL
        .iter()
        .map(|&m| {
            let method = StudyMethod::Fixed(m);
            NominalPlan::new(nominal, trajectory, &samples, method, settings, errors)
        })
        .collect::<Result<_, _>>()
        .map_err(|e| e.to_string())?;
    let mut outcomes = Vec::with_capacity(plans.len());
    evaluate_plans(mistuned, &samples, settings.mode, &plans, &mut outcomes);
    let mut results = [CaseResult {
        dxy_max: 0.0,
        dphi_max: 0.0,
        singular: false,
    }; 3];
    for (k, (method, s)) in Method::ALL.iter().zip(&outcomes).enumerate() {
        if !s.reachable {
            return Err(format!(
                "unreachable for the {method} on the mistuned geometry"
            ));
        }
        if !s.feasible {
            return Err(format!("no feasible {method} pattern"));
        }
        results[k] = CaseResult {
            dxy_max: s.dxy_max,
            dphi_max: s.dphi_max,
            singular: s.singular,
        };
    }
    Ok(results)
}

/// A printed row: its label, which statistic, and whether it is of Δxy (else Δφ).
type StatisticRow = (&'static str, fn(&Statistics) -> f64, bool);

/// The printed table: μ, σ and median per method with % against the 3RRR, for all cases and the
/// non-singular subset, then the skipped cases with reasons.
pub fn format_table(t: &Table3) -> String {
    let mut out = String::new();
    for (title, stats) in [
        ("all evaluated cases", &t.all),
        ("cases where the 3RRR stays non-singular", &t.regular),
    ] {
        out.push_str(&format!("{title} (n = {})\n", stats[0].0.count));
        let mut table = TextTable::new(&["value", "3RRR", "dexterity η", "(%)", "gain γ", "(%)"]);
        let rows: [StatisticRow; 6] = [
            ("μ(Δxy) [mm]", |s| s.mean, true),
            ("σ(Δxy) [mm]", |s| s.std, true),
            ("median(Δxy) [mm]", |s| s.median, true),
            ("μ(Δφ) [°]", |s| s.mean, false),
            ("σ(Δφ) [°]", |s| s.std, false),
            ("median(Δφ) [°]", |s| s.median, false),
        ];
        for (name, pick, xy) in rows {
            let value = |m: usize| {
                let s = if xy { &stats[m].0 } else { &stats[m].1 };
                let v = pick(s);
                if xy {
                    v * 1e3
                } else {
                    v.to_degrees()
                }
            };
            table.row(vec![
                name.to_string(),
                format!("{:.2}", value(0)),
                format!("{:.2}", value(1)),
                format!("{:.1}", improvement_pct(value(0), value(1))),
                format!("{:.2}", value(2)),
                format!("{:.1}", improvement_pct(value(0), value(2))),
            ]);
        }
        out.push_str(&table.render());
        out.push('\n');
    }
    let skipped = t.skipped();
    let total: usize = skipped.iter().map(|s| s.1).sum();
    out.push_str(&format!(
        "{} cases, {} evaluated, {} skipped\n",
        t.cases.len(),
        t.cases.len() - total,
        total
    ));
    for (why, n) in skipped {
        out.push_str(&format!("  skipped {n}: {why}\n"));
    }
    out
}

/// Per case and method: `shape,phi_deg,method,dxy_max_mm,dphi_max_deg,singular,skipped`.
pub fn write_csv(t: &Table3, out: impl Write) -> Result<(), csv::Error> {
    let mut w = csv::Writer::from_writer(out);
    w.write_record([
        "shape",
        "phi_deg",
        "method",
        "dxy_max_mm",
        "dphi_max_deg",
        "singular",
        "skipped",
    ])?;
    for c in &t.cases {
        for (k, m) in Method::ALL.iter().enumerate() {
            match &c.outcome {
                Ok(r) => w.write_record([
                    c.shape.to_string(),
                    c.phi_deg.to_string(),
                    m.to_string(),
                    (r[k].dxy_max * 1e3).to_string(),
                    r[k].dphi_max.to_degrees().to_string(),
                    u8::from(r[k].singular).to_string(),
                    String::new(),
                ])?,
                Err(why) => w.write_record([
                    c.shape.to_string(),
                    c.phi_deg.to_string(),
                    m.to_string(),
                    String::new(),
                    String::new(),
                    String::new(),
                    why.clone(),
                ])?,
            }
        }
    }
    w.flush()?;
    Ok(())
}
