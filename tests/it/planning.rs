//! The optimiser and the analyses against brute force, the paper's qualitative findings and
//! determinism.

use prrr::kinematics::*;
use prrr::planning::analysis::{fig5, table2, table3};
use prrr::planning::criterion::{segment_cost, Aggregation, Criterion};
use prrr::planning::method::{run_method, Method};
use prrr::planning::optimiser::*;
use prrr::planning::trajectory::*;

fn prepared<'g>(g: &'g Geometry, t: &Trajectory, k: usize) -> PreparedSegment<'g> {
    let poses = t.samples(Sampling::Count(51)).unwrap().swap_remove(k);
    PreparedSegment::new(g, &poses, WorkingMode::default()).unwrap()
}

#[test]
fn segment_optimum_matches_a_brute_force_scan() {
    let g = Geometry::table_i();
    for which in PaperTrajectory::ALL {
        for phi in [-45.0f64, 0.0, 45.0] {
            let t = Trajectory::paper(which, phi.to_radians());
            for criterion in [Criterion::Gain, Criterion::Dexterity] {
                let settings = OptimiserSettings::with_criterion(criterion);
                for k in 0..3 {
                    let seg = prepared(&g, &t, k);
                    let opt = optimise_segment(&g, &seg, &settings);
                    // 10 001 points = 0.1 mm spacing, far denser than the optimiser's scan.
                    let brute = (0..=10_000)
                        .map(|i| -0.5 + i as f64 * 1e-4)
                        .filter_map(|d| seg.cost(d, &settings).ok().map(|c| (d, c)))
                        .min_by(|a, b| a.1.total_cmp(&b.1));
                    match (opt.best, brute) {
                        (Some((d, c)), Some((_, cb))) => {
                            assert!(
                                c <= cb * (1.0 + 1e-6),
                                "{which}({phi}) seg {k} {criterion}: {c} > brute {cb}"
                            );
                            assert_eq!(seg.cost(d, &settings).unwrap(), c);
                        }
                        (None, None) => {}
                        (a, b) => panic!("optimiser {a:?} vs brute force {b:?}"),
                    }
                }
            }
        }
    }
}

#[test]
fn mean_aggregation_is_an_average() {
    let g = Geometry::table_i();
    let t = Trajectory::paper(PaperTrajectory::I, 0.0);
    let seg = prepared(&g, &t, 0);
    let worst = segment_cost(&seg.samples, 0.0, Criterion::Gain, Aggregation::Worst).unwrap();
    let mean = segment_cost(&seg.samples, 0.0, Criterion::Gain, Aggregation::Mean).unwrap();
    let by_hand = seg
        .samples
        .iter()
        .map(|s| s.at(0.0, &JointErrors::paper()).unwrap().indices.gain)
        .sum::<f64>()
        / 51.0;
    assert!((mean - by_hand).abs() < 1e-12 * by_hand);
    assert!(mean < worst);
}

#[test]
fn unreachable_segments_are_reported_per_segment() {
    let g = Geometry::table_i();
    // The second side runs far outside the workspace for every δ.
    let t = Trajectory::polyline(
        "out",
        vec![
            Point::new(0.5, 0.5),
            Point::new(0.6, 0.5),
            Point::new(2.5, 2.5),
        ],
        0.0,
    )
    .unwrap();
    let p = optimise_pattern(&g, &t, &OptimiserSettings::default()).unwrap();
    assert!(p.deltas[0].is_some());
    assert!(p.deltas[1].is_none());
    assert!(!p.feasible);
    assert!(
        p.segment_notes[1].contains("no feasible delta"),
        "{}",
        p.segment_notes[1]
    );
}

#[test]
fn every_switch_of_an_optimised_pattern_is_feasible() {
    let g = Geometry::table_i();
    let mut adjusted = 0;
    for which in PaperTrajectory::ALL {
        for phi in [-45.0f64, 0.0, 45.0] {
            let t = Trajectory::paper(which, phi.to_radians());
            for criterion in [Criterion::Gain, Criterion::Dexterity] {
                let settings = OptimiserSettings::with_criterion(criterion);
                let p = optimise_pattern(&g, &t, &settings).unwrap();
                assert!(p.feasible, "{which}({phi}) {criterion}: {p:?}");
                let d: Vec<f64> = p.deltas.iter().map(|d| d.unwrap()).collect();
                for k in 0..3 {
                    let c = t.corners()[k];
                    let corner =
                        PoseEvaluator::new(&g, &Pose::new(c.x, c.y, t.phi), WorkingMode::default())
                            .unwrap();
                    // Independently: walk δ in 0.1 mm steps from the previous side's value.
                    assert!(
                        switch_feasible(&corner, d[(k + 2) % 3], d[k], 1e-4),
                        "{which}({phi}) corner {k}"
                    );
                }
                if p.corner_adjusted {
                    adjusted += 1;
                    assert!(p.adjustment_cost_ratio >= 1.0);
                }
            }
        }
    }
    // II(45°) with γ needs the whole-trajectory choice: the per-side optima cannot be joined.
    assert!(adjusted >= 1);
}

#[test]
fn the_papers_qualitative_findings_hold() {
    let g = Geometry::table_i();
    let rows = table2::table2(&g, &OptimiserSettings::default(), &JointErrors::paper()).unwrap();
    assert_eq!(rows.len(), 27);
    let find = |t: PaperTrajectory, phi: f64, m: Method| {
        rows.iter()
            .find(|r| r.trajectory == t && r.phi_deg == phi && r.method == m)
            .unwrap()
    };
    for t in [PaperTrajectory::I, PaperTrajectory::II] {
        for phi in table2::PHI_DEG {
            let gain = find(t, phi, Method::Gain);
            let base = find(t, phi, Method::NonRedundant);
            assert!(
                gain.improvement_xy_pct > 20.0,
                "{t}({phi}) γ improves Δxy: {gain:?}"
            );
            assert!(gain.improvement_phi_pct > 20.0, "{t}({phi}) γ improves Δφ");
            assert!(!gain.singular && gain.feasible);
            assert!(gain.dxy_max_mm < base.dxy_max_mm);
        }
    }
    // I(−45°): the 3RRR passes a singularity, the γ pattern avoids it.
    assert!(find(PaperTrajectory::I, -45.0, Method::NonRedundant).singular);
    assert!(find(PaperTrajectory::I, -45.0, Method::NonRedundant).dxy_max_mm > 100.0);
    assert!(find(PaperTrajectory::I, -45.0, Method::Gain).dxy_max_mm < 10.0);
    // III(45°): η does clearly worse than the 3RRR, γ does not.
    let eta = find(PaperTrajectory::III, 45.0, Method::Dexterity);
    let gamma = find(PaperTrajectory::III, 45.0, Method::Gain);
    assert!(eta.improvement_xy_pct < -10.0, "{eta:?}");
    assert!(gamma.improvement_xy_pct > 0.0, "{gamma:?}");
    // Each cell against the paper's value, to its own documented tolerance: paper_tables.rs.
}

#[test]
fn analyses_do_not_depend_on_the_thread_count() {
    let g = Geometry::table_i();
    let config = table3::ScenarioConfig {
        shapes_per_kind: 3,
        ..Default::default()
    };
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| {
                let t2 = table2::table2(&g, &OptimiserSettings::default(), &JointErrors::paper())
                    .unwrap();
                let t3 = table3::table3(
                    &g,
                    &config,
                    &OptimiserSettings::default(),
                    &JointErrors::paper(),
                    &|| {},
                )
                .unwrap();
                (t2, t3)
            })
    };
    assert_eq!(run(1), run(2));
}

#[test]
fn table3_counts_every_case_and_skip() {
    let g = Geometry::table_i();
    let config = table3::ScenarioConfig {
        shapes_per_kind: 4,
        ..Default::default()
    };
    let counter = std::sync::atomic::AtomicUsize::new(0);
    let t = table3::table3(
        &g,
        &config,
        &OptimiserSettings::default(),
        &JointErrors::paper(),
        &|| {
            counter.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        },
    )
    .unwrap();
    assert_eq!(t.cases.len(), 8 * 7);
    assert_eq!(counter.into_inner(), 56);
    let skipped: usize = t.skipped().iter().map(|s| s.1).sum();
    assert_eq!(t.all[0].0.count + skipped, 56);
    // γ on the mistuned robot: better than the 3RRR on average and in the median.
    assert!(t.all[2].0.mean < t.all[0].0.mean);
    assert!(t.all[2].0.median < t.all[0].0.median);
    let text = table3::format_table(&t);
    assert!(text.contains("μ(Δxy)") && text.contains("evaluated"));
}

#[test]
fn prismatic_error_has_a_marginal_influence() {
    let g = Geometry::table_i();
    let f = fig5::fig5(
        &g,
        &OptimiserSettings::default(),
        &JointErrors::paper(),
        &fig5::PRISMATIC_ERRORS,
    )
    .unwrap();
    let max: Vec<f64> = f.profiles.iter().map(|p| p.1.summary.dxy_max).collect();
    assert!(max.windows(2).all(|w| w[0] <= w[1]), "error grows with Δδ");
    assert!(max[1] / max[0] < 1.01, "10 µm changes Δxy by under 1 %");
    assert!(max[3] / max[0] < 1.25, "even 500 µm stays a modest change");
}

#[test]
fn the_3rrr_baseline_uses_no_prismatic_error() {
    let g = Geometry::table_i();
    let t = Trajectory::paper(PaperTrajectory::II, 0.0);
    let s = OptimiserSettings::default();
    let run = run_method(
        &g,
        &g,
        &t,
        Method::NonRedundant,
        &s,
        &JointErrors::paper(),
        false,
    )
    .unwrap();
    assert!(run.pattern.is_none() && run.deltas == vec![0.0; 3]);
    let p0 = t.corners()[0];
    let ev = evaluate(
        &g,
        &Pose::new(p0.x, p0.y, 0.0),
        0.0,
        WorkingMode::default(),
        &JointErrors::paper().with_prismatic(0.0).unwrap(),
    )
    .unwrap();
    assert_eq!(run.profile.points[0].bound, ev.bound);
}
