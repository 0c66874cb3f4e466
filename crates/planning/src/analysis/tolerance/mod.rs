//! The tolerance study: Table III's testing scenario (§IV-B) over many geometries. Each
//! trajectory, φ and method is planned once on the nominal geometry; every case — a geometry
//! sampled within a manufacturing tolerance, or one given in a file — runs under those plans.
//! The rows (one per case, trajectory, φ and method) and their summary do not depend on the
//! thread count, and the shards of a run concatenate to the whole run.
//!
//! | job | module |
//! |---|---|
//! | sampled geometries, seeded per case | [`sampling`] |
//! | geometries as named columns, geometry files | [`geometry_columns`] |
//! | planning on the nominal geometry, evaluating a case | [`evaluation`] |
//! | `--shard K/N` | [`shard`] |
//! | the results CSV | [`rows`] |
//! | mean, σ, percentiles, shares | [`statistics`] |

pub mod evaluation;
pub mod geometry_columns;
pub mod rows;
pub mod sampling;
pub mod shard;
pub mod statistics;

use std::io::Write;

use rayon::prelude::*;

pub use evaluation::{CaseResult, Combination, PlannedStudy, Study, TrajectorySpec};
pub use sampling::{Cases, Distribution, Sampler};
pub use shard::Shard;
pub use statistics::{format_summary, write_summary_csv, GroupSummary, SummaryBuilder};

use rows::{push_row, Row};
use statistics::RowValues;

/// Runs the cases of `shard`, writes their rows to `csv` (header first, also for an empty shard)
/// and returns the summary. `progress` is told how many cases each finished chunk held.
pub fn run_study(
    planned: &PlannedStudy,
    shard: Shard,
    mut csv: Option<&mut dyn Write>,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<Vec<GroupSummary>, String> {
    let study = &planned.study;
    let write_error = |e: std::io::Error| format!("cannot write the results: {e}");
    if let Some(out) = csv.as_mut() {
        out.write_all(rows::header().as_bytes())
            .map_err(write_error)?;
    }
    let mut builder = SummaryBuilder::default();
    let groups: Vec<usize> = planned
        .combinations
        .iter()
        .flat_map(|c| {
            let label = &study.trajectories[c.trajectory].label;
            study
                .methods
                .iter()
                .map(|m| builder.group(label, c.phi_deg, m.name()))
                .collect::<Vec<_>>()
        })
        .collect();
    let range = shard.cases(study.cases.len());
    planned.run(range, &mut |results: &[CaseResult]| {
        if let Some(out) = csv.as_mut() {
            let text: Vec<String> = results.par_iter().map(|r| case_rows(planned, r)).collect();
            for t in text {
                out.write_all(t.as_bytes()).map_err(write_error)?;
            }
        }
        for r in results {
            for (o, &g) in r.outcomes.iter().zip(&groups) {
                builder.add(
                    g,
                    &RowValues {
                        case: r.case,
                        dxy_max_mm: o.dxy_max * 1e3,
                        dphi_max_deg: o.dphi_max.to_degrees(),
                        reachable: o.reachable,
                        feasible: o.feasible,
                        singular: o.singular,
                    },
                );
            }
        }
        progress(results.len() as u64);
        Ok(())
    })?;
    if let Some(out) = csv.as_mut() {
        out.flush().map_err(write_error)?;
    }
    Ok(builder.finish())
}

/// The CSV rows of one case.
pub fn case_rows(planned: &PlannedStudy, result: &CaseResult) -> String {
    let study = &planned.study;
    let mut text = String::with_capacity(512 * result.outcomes.len());
    let note = result.geometry_error.as_deref().unwrap_or("");
    let mut outcomes = result.outcomes.iter();
    for c in &planned.combinations {
        for (&method, outcome) in study.methods.iter().zip(&mut outcomes) {
            push_row(
                &mut text,
                &Row {
                    case: result.case,
                    trajectory: &study.trajectories[c.trajectory].label,
                    phi_deg: c.phi_deg,
                    method,
                    outcome,
                    params: &result.params,
                    note,
                },
            );
        }
    }
    text
}

/// The summary of rows read back from a results file (e.g. the merged shards of a cluster run).
pub fn summarise_results(results: &[rows::ResultRow]) -> Vec<GroupSummary> {
    let mut builder = SummaryBuilder::default();
    for r in results {
        builder.add_result(r);
    }
    builder.finish()
}
