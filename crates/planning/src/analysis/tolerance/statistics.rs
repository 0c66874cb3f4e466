//! The summary of a tolerance study per trajectory, φ and method: mean, σ, P50, P95, P99 and max of
//! Δxy̅_max and Δφ̅_max, how often a case is unreachable, singular or infeasible, how often the
//! 3RRR meets a singularity that the method avoids, and the improvement over the 3RRR.
//!
//! The distributions are over the *evaluated* rows: reachable, feasible and with finite bounds
//! (a sample exactly at a type-II singularity has an infinite bound; it counts as singular).
//! Percentiles interpolate linearly between order statistics (numpy's default).

use std::collections::HashMap;
use std::io::Write;

use super::super::format::{improvement_pct, TextTable};
use super::rows::ResultRow;

/// The name of the non-redundant method, the baseline of the improvements.
const BASELINE: &str = "3rrr";

/// Mean, population σ, percentiles and maximum of a list of values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Spread {
    pub mean: f64,
    pub std: f64,
    pub p50: f64,
    pub p95: f64,
    pub p99: f64,
    pub max: f64,
}

impl Spread {
    /// All NaN for an empty list.
    pub fn of(values: &[f64]) -> Self {
        let mut sorted = values.to_vec();
        sorted.sort_by(f64::total_cmp);
        Self::of_sorted(&sorted)
    }

    /// The same of values sorted in ascending order (summed in that order).
    pub fn of_sorted(sorted: &[f64]) -> Self {
        if sorted.is_empty() {
            return Self {
                mean: f64::NAN,
                std: f64::NAN,
                p50: f64::NAN,
                p95: f64::NAN,
                p99: f64::NAN,
                max: f64::NAN,
            };
        }
        let n = sorted.len() as f64;
        let mean = sorted.iter().sum::<f64>() / n;
        let var = sorted.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n;
        Self {
            mean,
            std: var.sqrt(),
            p50: percentile(sorted, 0.50),
            p95: percentile(sorted, 0.95),
            p99: percentile(sorted, 0.99),
            max: sorted[sorted.len() - 1],
        }
    }
}

/// The `q`-quantile of sorted values by linear interpolation between the order statistics around
/// the virtual index (n − 1)·q.
pub fn percentile(sorted: &[f64], q: f64) -> f64 {
    let last = sorted.len() - 1;
    let h = (last as f64 * q).clamp(0.0, last as f64);
    let below = h.floor() as usize;
    let above = (below + 1).min(last);
    let t = h - below as f64;
    let (a, b) = (sorted[below], sorted[above]);
    // The form that is exact at both ends of the interval.
    if t < 0.5 {
        a + (b - a) * t
    } else {
        b - (b - a) * (1.0 - t)
    }
}

/// One row's values as the summary needs them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RowValues {
    pub case: usize,
    pub dxy_max_mm: f64,
    pub dphi_max_deg: f64,
    pub reachable: bool,
    pub feasible: bool,
    pub singular: bool,
}

/// The rows of one trajectory, φ and method.
#[derive(Debug, Clone, PartialEq)]
struct Group {
    trajectory: String,
    phi_deg: f64,
    method: String,
    rows: usize,
    unreachable: usize,
    singular: usize,
    infeasible: usize,
    singular_cases: Vec<usize>,
    dxy: Vec<f64>,
    dphi: Vec<f64>,
}

/// Collects rows group by group, in the order the groups first appear.
#[derive(Debug, Clone, Default)]
pub struct SummaryBuilder {
    groups: Vec<Group>,
    index: HashMap<(String, u64, String), usize>,
}

impl SummaryBuilder {
    /// The index of the group of `trajectory`, `phi_deg`, `method` (created when new).
    pub fn group(&mut self, trajectory: &str, phi_deg: f64, method: &str) -> usize {
        let key = (
            trajectory.to_string(),
            phi_deg.to_bits(),
            method.to_string(),
        );
        let next = self.groups.len();
        *self.index.entry(key).or_insert_with(|| {
            self.groups.push(Group {
                trajectory: trajectory.to_string(),
                phi_deg,
                method: method.to_string(),
                rows: 0,
                unreachable: 0,
                singular: 0,
                infeasible: 0,
                singular_cases: Vec::new(),
                dxy: Vec::new(),
                dphi: Vec::new(),
            });
            next
        })
    }

    /// Adds one row to group `group`.
    pub fn add(&mut self, group: usize, row: &RowValues) {
        let g = &mut self.groups[group];
        g.rows += 1;
        g.unreachable += usize::from(!row.reachable);
        g.infeasible += usize::from(!row.feasible);
        if row.singular {
            g.singular += 1;
            g.singular_cases.push(row.case);
        }
        if row.reachable
            && row.feasible
            && row.dxy_max_mm.is_finite()
            && row.dphi_max_deg.is_finite()
        {
            g.dxy.push(row.dxy_max_mm);
            g.dphi.push(row.dphi_max_deg);
        }
    }

    /// Adds a row read back from a results file.
    pub fn add_result(&mut self, row: &ResultRow) {
        let g = self.group(&row.trajectory, row.phi_deg, &row.method);
        self.add(
            g,
            &RowValues {
                case: row.case,
                dxy_max_mm: row.dxy_max_mm,
                dphi_max_deg: row.dphi_max_deg,
                reachable: row.reachable,
                feasible: row.feasible,
                singular: row.singular,
            },
        );
    }

    /// The statistics of every group.
    pub fn finish(mut self) -> Vec<GroupSummary> {
        for g in &mut self.groups {
            g.singular_cases.sort_unstable();
            g.singular_cases.dedup();
            g.dxy.sort_by(f64::total_cmp);
            g.dphi.sort_by(f64::total_cmp);
        }
        let stats: Vec<(Spread, Spread)> = self
            .groups
            .iter()
            .map(|g| (Spread::of_sorted(&g.dxy), Spread::of_sorted(&g.dphi)))
            .collect();
        let summaries: Vec<GroupSummary> = self
            .groups
            .iter()
            .zip(&stats)
            .map(|(g, &(dxy, dphi))| {
                let base = self
                    .index
                    .get(&(
                        g.trajectory.clone(),
                        g.phi_deg.to_bits(),
                        BASELINE.to_string(),
                    ))
                    .copied();
                let share = |n: usize| n as f64 / g.rows as f64;
                let (avoided, improvement_dxy_pct, improvement_dphi_pct) = match base {
                    Some(b) if self.groups[b].method != g.method => {
                        let base_singular = &self.groups[b].singular_cases;
                        let avoided = base_singular
                            .iter()
                            .filter(|c| g.singular_cases.binary_search(c).is_err())
                            .count();
                        (
                            share(avoided),
                            improvement_pct(stats[b].0.mean, dxy.mean),
                            improvement_pct(stats[b].1.mean, dphi.mean),
                        )
                    }
                    _ => (f64::NAN, f64::NAN, f64::NAN),
                };
                GroupSummary {
                    trajectory: g.trajectory.clone(),
                    phi_deg: g.phi_deg,
                    method: g.method.clone(),
                    rows: g.rows,
                    evaluated: g.dxy.len(),
                    dxy,
                    dphi,
                    unreachable_share: share(g.unreachable),
                    singular_share: share(g.singular),
                    infeasible_share: share(g.infeasible),
                    singular_avoided_share: avoided,
                    improvement_dxy_pct,
                    improvement_dphi_pct,
                    dxy_sorted: Vec::new(),
                }
            })
            .collect();
        summaries
            .into_iter()
            .zip(self.groups)
            .map(|(s, g)| GroupSummary {
                dxy_sorted: g.dxy,
                ..s
            })
            .collect()
    }
}

/// The summary of one trajectory, φ and method.
#[derive(Debug, Clone, PartialEq)]
pub struct GroupSummary {
    pub trajectory: String,
    pub phi_deg: f64,
    pub method: String,
    /// Rows (cases) of the group, and how many entered the distributions.
    pub rows: usize,
    pub evaluated: usize,
    /// Δxy̅_max [mm] and Δφ̅_max [°] over the evaluated rows.
    pub dxy: Spread,
    pub dphi: Spread,
    /// Shares of all rows.
    pub unreachable_share: f64,
    pub singular_share: f64,
    pub infeasible_share: f64,
    /// Share of the cases where the 3RRR is singular and this method is not (NaN for the 3RRR or
    /// without a 3RRR run).
    pub singular_avoided_share: f64,
    /// Improvement of the mean over the 3RRR's [%] (NaN likewise).
    pub improvement_dxy_pct: f64,
    pub improvement_dphi_pct: f64,
    /// The evaluated Δxy̅_max values [mm], ascending (for plotting the distribution).
    pub dxy_sorted: Vec<f64>,
}

/// The summary as printed: per trajectory and φ, a table of Δxy̅, one of Δφ̅ and one of shares.
pub fn format_summary(groups: &[GroupSummary]) -> String {
    let mut out = String::new();
    let mut start = 0;
    while start < groups.len() {
        let (trajectory, phi) = (&groups[start].trajectory, groups[start].phi_deg);
        let end = start
            + groups[start..]
                .iter()
                .take_while(|g| &g.trajectory == trajectory && g.phi_deg == phi)
                .count();
        let block = &groups[start..end];
        out.push_str(&format!(
            "trajectory {trajectory}, φ = {phi}°: {} cases\n",
            block[0].rows
        ));
        let spread_header = |unit: &str| {
            [
                format!("method ({unit})"),
                "n".into(),
                "mean".into(),
                "σ".into(),
                "P50".into(),
                "P95".into(),
                "P99".into(),
                "max".into(),
                "mean vs 3RRR (%)".into(),
            ]
        };
        for (unit, pick, improvement) in [
            (
                "Δxy̅_max [mm]",
                (|g: &GroupSummary| g.dxy) as fn(&GroupSummary) -> Spread,
                (|g: &GroupSummary| g.improvement_dxy_pct) as fn(&GroupSummary) -> f64,
            ),
            ("Δφ̅_max [°]", |g| g.dphi, |g| g.improvement_dphi_pct),
        ] {
            let header = spread_header(unit);
            let mut table = TextTable::new(&header.iter().map(String::as_str).collect::<Vec<_>>());
            for g in block {
                let s = pick(g);
                let mut cells = vec![g.method.clone(), g.evaluated.to_string()];
                cells.extend(
                    [s.mean, s.std, s.p50, s.p95, s.p99, s.max]
                        .iter()
                        .map(|v| format!("{v:.3}")),
                );
                cells.push(percent(improvement(g), 1));
                table.row(cells);
            }
            out.push_str(&table.render());
        }
        let mut table = TextTable::new(&[
            "method (shares [%])",
            "unreachable",
            "singular",
            "infeasible",
            "singular 3RRR avoided",
        ]);
        for g in block {
            table.row(vec![
                g.method.clone(),
                percent(100.0 * g.unreachable_share, 2),
                percent(100.0 * g.singular_share, 2),
                percent(100.0 * g.infeasible_share, 2),
                percent(100.0 * g.singular_avoided_share, 2),
            ]);
        }
        out.push_str(&table.render());
        out.push('\n');
        start = end;
    }
    out
}

/// A percentage with `digits` decimals, `-` where undefined.
fn percent(v: f64, digits: usize) -> String {
    if v.is_nan() {
        "-".into()
    } else {
        format!("{v:.digits$}")
    }
}

/// The columns of `--summary-csv`.
pub const SUMMARY_COLUMNS: [&str; 23] = [
    "trajectory",
    "phi_deg",
    "method",
    "rows",
    "evaluated",
    "dxy_mean_mm",
    "dxy_std_mm",
    "dxy_p50_mm",
    "dxy_p95_mm",
    "dxy_p99_mm",
    "dxy_max_mm",
    "dphi_mean_deg",
    "dphi_std_deg",
    "dphi_p50_deg",
    "dphi_p95_deg",
    "dphi_p99_deg",
    "dphi_max_deg",
    "unreachable_share",
    "singular_share",
    "infeasible_share",
    "singular_avoided_share",
    "improvement_dxy_mean_pct",
    "improvement_dphi_mean_pct",
];

/// The summary with full precision, one row per group (NaN where undefined).
pub fn write_summary_csv(groups: &[GroupSummary], out: impl Write) -> Result<(), csv::Error> {
    let mut w = csv::Writer::from_writer(out);
    w.write_record(SUMMARY_COLUMNS)?;
    for g in groups {
        let mut record = vec![
            g.trajectory.clone(),
            g.phi_deg.to_string(),
            g.method.clone(),
            g.rows.to_string(),
            g.evaluated.to_string(),
        ];
        for s in [g.dxy, g.dphi] {
            record.extend([s.mean, s.std, s.p50, s.p95, s.p99, s.max].map(|v| v.to_string()));
        }
        record.extend(
            [
                g.unreachable_share,
                g.singular_share,
                g.infeasible_share,
                g.singular_avoided_share,
                g.improvement_dxy_pct,
                g.improvement_dphi_pct,
            ]
            .map(|v| v.to_string()),
        );
        w.write_record(record)?;
    }
    w.flush()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentiles_interpolate_between_order_statistics() {
        let sorted = [1.0, 2.0, 4.0, 8.0, 16.0];
        assert_eq!(percentile(&sorted, 0.5), 4.0);
        assert_eq!(percentile(&sorted, 0.0), 1.0);
        assert_eq!(percentile(&sorted, 1.0), 16.0);
        // (n − 1)·0.95 = 3.8: 8 + 0.8·(16 − 8).
        assert!((percentile(&sorted, 0.95) - 14.4).abs() < 1e-12);
        assert_eq!(percentile(&[3.0], 0.99), 3.0);
        let s = Spread::of(&[2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0]);
        assert_eq!((s.mean, s.std, s.max), (5.0, 2.0, 9.0));
        assert!(Spread::of(&[]).mean.is_nan());
    }

    #[test]
    fn shares_pair_the_3rrr_by_case() {
        let mut b = SummaryBuilder::default();
        let row = |case, dxy: f64, singular| RowValues {
            case,
            dxy_max_mm: dxy,
            dphi_max_deg: 1.0,
            reachable: dxy.is_finite(),
            feasible: true,
            singular,
        };
        let (base, gain) = (b.group("I", 0.0, "3rrr"), b.group("I", 0.0, "gain"));
        for (case, (x, s, y, t)) in [
            (10.0, true, 2.0, false),
            (f64::INFINITY, true, 3.0, true),
            (4.0, false, 2.0, true),
            (6.0, false, 1.0, false),
        ]
        .into_iter()
        .enumerate()
        {
            b.add(base, &row(case, x, s));
            b.add(gain, &row(case, y, t));
        }
        let g = b.finish();
        assert_eq!((g[0].rows, g[0].evaluated), (4, 3));
        assert_eq!(g[0].unreachable_share, 0.25);
        assert_eq!(g[0].singular_share, 0.5);
        assert!(g[0].singular_avoided_share.is_nan());
        // Only case 0 is singular for the 3RRR and not for γ.
        assert_eq!(g[1].singular_avoided_share, 0.25);
        assert_eq!(g[1].dxy.mean, 2.0);
        assert!(
            (g[1].improvement_dxy_pct - 100.0 * (20.0 / 3.0 - 2.0) / (20.0 / 3.0)).abs() < 1e-12
        );
        let text = format_summary(&g);
        assert!(text.contains("trajectory I, φ = 0°: 4 cases"), "{text}");
    }
}
