//! `prrr analyze tolerance` end to end through the real binary: it reproduces Table III's
//! computation per geometry, its rows do not depend on threads or shards, any row re-runs alone,
//! and bad input gives a clear error or a flagged row.

use crate::harness_common::prrr;
use std::path::Path;

use prrr::kinematics::{Geometry, GeometryParams, JointErrors};
use prrr::planning::analysis::table3::{self, generate_shapes, ScenarioConfig};
use prrr::planning::analysis::tolerance::geometry_columns::{values, GEOMETRY_COLUMNS};
use prrr::planning::optimiser::OptimiserSettings;
use prrr::planning::trajectory::{PaperTrajectory, Trajectory};

/// Runs `prrr analyze tolerance ARGS --quiet` and returns its stdout; fails with its stderr.
fn tolerance(args: &[&str]) -> String {
    let mut all = vec!["analyze", "tolerance", "--quiet"];
    all.extend_from_slice(args);
    let out = prrr(&all);
    assert!(
        out.status.success(),
        "prrr {all:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

/// The summary part of stdout (without the `wrote …` lines).
fn summary(stdout: &str) -> String {
    stdout
        .lines()
        .filter(|l| !l.starts_with("wrote "))
        .collect::<Vec<_>>()
        .join("\n")
}

fn write_geometries(path: &Path, geometries: &[GeometryParams]) {
    let mut text = GEOMETRY_COLUMNS.join(",") + "\n";
    for g in geometries {
        let row: Vec<String> = values(g).iter().map(f64::to_string).collect();
        text += &(row.join(",") + "\n");
    }
    std::fs::write(path, text).unwrap();
}

/// The rows of a results CSV as maps from column name to cell.
fn rows(path: &Path) -> Vec<std::collections::HashMap<String, String>> {
    let mut reader = csv::Reader::from_path(path).unwrap();
    let header: Vec<String> = reader.headers().unwrap().iter().map(String::from).collect();
    reader
        .records()
        .map(|r| {
            let r = r.unwrap();
            header
                .iter()
                .cloned()
                .zip(r.iter().map(String::from))
                .collect()
        })
        .collect()
}

/// Done-when: `--geometries g.csv --trajectory I --phi-deg 0` gives, per geometry and method,
/// what Table III's case computation gives for the same mistuned geometry and trajectory — the
/// same numbers as written to Table III's CSV.
#[test]
fn reproduces_table3_on_trajectory_i() {
    let dir = tempfile::tempdir().unwrap();
    let nominal = Geometry::table_i();
    let mistuned: Vec<Geometry> = (1..=4)
        .map(|seed| nominal.mistuned(1e-3, seed).unwrap())
        .chain([nominal.mistuned(4e-3, 9).unwrap()])
        .collect();
    let g = dir.path().join("g.csv");
    write_geometries(
        &g,
        &mistuned.iter().map(|m| *m.params()).collect::<Vec<_>>(),
    );
    let out = dir.path().join("out.csv");
    let text = tolerance(&[
        "--geometries",
        g.to_str().unwrap(),
        "--trajectory",
        "I",
        "--phi-deg",
        "0",
        "--csv",
        out.to_str().unwrap(),
    ]);
    assert!(text.contains("trajectory I, φ = 0°: 5 cases"), "{text}");
    let rows = rows(&out);
    assert_eq!(rows.len(), 3 * mistuned.len());
    let trajectory = Trajectory::paper(PaperTrajectory::I, 0.0);
    let (settings, errors) = (OptimiserSettings::default(), JointErrors::paper());
    for (case, m) in mistuned.iter().enumerate() {
        let expected = table3::run_case(&nominal, m, &trajectory, &settings, &errors).unwrap();
        for (k, method) in ["3rrr", "dexterity", "gain"].iter().enumerate() {
            let row = &rows[3 * case + k];
            assert_eq!(row["case"], case.to_string());
            assert_eq!(row["method"], *method);
            assert_eq!(row["dxy_max_mm"], (expected[k].dxy_max * 1e3).to_string());
            assert_eq!(
                row["dphi_max_deg"],
                expected[k].dphi_max.to_degrees().to_string()
            );
            assert_eq!(row["singular"], u8::from(expected[k].singular).to_string());
            assert_eq!(
                (row["reachable"].as_str(), row["feasible"].as_str()),
                ("1", "1")
            );
        }
    }
}

/// The same against the `prrr analyze table3` command itself: its generated shapes run as
/// `--corners` at all its orientations on its mistuned geometry give its CSV's numbers.
#[test]
fn reproduces_the_table3_command_on_its_shapes() {
    let dir = tempfile::tempdir().unwrap();
    let t3 = dir.path().join("t3.csv");
    let out = prrr(&[
        "analyze",
        "table3",
        "--shapes",
        "1",
        "--mistune-seed",
        "5",
        "--quiet",
        "--csv",
        t3.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let config = ScenarioConfig {
        shapes_per_kind: 1,
        mistune_seed: 5,
        ..Default::default()
    };
    let nominal = Geometry::table_i();
    let g = dir.path().join("g.csv");
    write_geometries(
        &g,
        &[*nominal.mistuned(config.mistune, 5).unwrap().params()],
    );
    let phis: Vec<String> = config
        .orientations_deg()
        .iter()
        .map(f64::to_string)
        .collect();
    let expected = rows(&t3);
    let mut compared = 0;
    for (shape, corners) in generate_shapes(&nominal, &config).iter().enumerate() {
        let corners: Vec<String> = corners
            .iter()
            .flat_map(|c| [c.x.to_string(), c.y.to_string()])
            .collect();
        let csv = dir.path().join(format!("shape{shape}.csv"));
        tolerance(&[
            "--geometries",
            g.to_str().unwrap(),
            &format!("--corners={}", corners.join(",")),
            &format!("--phi-deg={}", phis.join(",")),
            "--csv",
            csv.to_str().unwrap(),
        ]);
        for row in rows(&csv) {
            let reference = expected
                .iter()
                .find(|e| {
                    e["shape"] == shape.to_string()
                        && e["phi_deg"] == row["phi_deg"]
                        && e["method"] == row["method"]
                })
                .unwrap();
            if !reference["skipped"].is_empty() {
                assert!(row["reachable"] == "0" || row["feasible"] == "0");
                continue;
            }
            for column in ["dxy_max_mm", "dphi_max_deg", "singular"] {
                assert_eq!(row[column], reference[column], "{column} of {reference:?}");
            }
            compared += 1;
        }
    }
    assert!(compared >= 30, "only {compared} rows compared");
}

/// Bit-identical rows for 1 and 2 threads, and shards that concatenate to the whole run.
#[test]
fn rows_do_not_depend_on_threads_or_shards() {
    let dir = tempfile::tempdir().unwrap();
    let path = |name: &str| dir.path().join(name).to_str().unwrap().to_string();
    let base = [
        "--cases",
        "301",
        "--seed",
        "11",
        "--tol-mm",
        "2",
        "--trajectory",
        "I,III",
        "--phi-deg",
        "-45,0",
    ];
    let run = |extra: &[&str]| {
        let mut args = base.to_vec();
        args.extend_from_slice(extra);
        tolerance(&args)
    };
    let one = run(&["--threads", "1", "--csv", &path("one.csv")]);
    let two = run(&["--threads", "2", "--csv", &path("two.csv")]);
    let whole = std::fs::read_to_string(path("one.csv")).unwrap();
    assert_eq!(whole, std::fs::read_to_string(path("two.csv")).unwrap());
    assert_eq!(summary(&one), summary(&two));
    assert_eq!(whole.lines().count(), 1 + 301 * 2 * 2 * 3);

    let mut joined = String::new();
    for k in 1..=3 {
        let name = format!("shard{k}.csv");
        run(&["--shard", &format!("{k}/3"), "--csv", &path(&name)]);
        let text = std::fs::read_to_string(path(&name)).unwrap();
        let (header, body) = text.split_once('\n').unwrap();
        if k == 1 {
            joined = format!("{header}\n");
        }
        joined += body;
    }
    assert_eq!(joined, whole);
    // The summary of the merged file is the run's own.
    let again = tolerance(&["--summarize", &path("one.csv")]);
    assert_eq!(summary(&again), summary(&one));
}

/// Any row of a big run, its geometry given alone in a file, gives the same row (but for the
/// case number).
#[test]
fn a_row_re_runs_alone() {
    let dir = tempfile::tempdir().unwrap();
    let big = dir.path().join("big.csv");
    tolerance(&[
        "--cases",
        "400",
        "--tol-mm",
        "3",
        "--tol-deg",
        "0.5",
        "--distribution",
        "normal",
        "--csv",
        big.to_str().unwrap(),
    ]);
    let all = rows(&big);
    for case in [0usize, 137, 399] {
        let row = &all[3 * case];
        let g = dir.path().join("one.csv");
        let geometry: Vec<&str> = GEOMETRY_COLUMNS.iter().map(|c| row[*c].as_str()).collect();
        std::fs::write(
            &g,
            format!("{}\n{}\n", GEOMETRY_COLUMNS.join(","), geometry.join(",")),
        )
        .unwrap();
        let alone = dir.path().join("alone.csv");
        tolerance(&[
            "--geometries",
            g.to_str().unwrap(),
            "--csv",
            alone.to_str().unwrap(),
        ]);
        let again = rows(&alone);
        assert_eq!(again.len(), 3);
        for (k, r) in again.iter().enumerate() {
            let mut expected = all[3 * case + k].clone();
            expected.insert("case".into(), "0".into());
            assert_eq!(r, &expected);
        }
    }
}

/// Bad flags and files are refused with a message naming the problem, never a panic.
#[test]
fn bad_arguments_are_clear_errors() {
    let dir = tempfile::tempdir().unwrap();
    let unknown = dir.path().join("unknown.csv");
    std::fs::write(&unknown, "x_A1,l13\n0.6,0.6\n").unwrap();
    let not_a_number = dir.path().join("nan.csv");
    std::fs::write(&not_a_number, "l11\n0.6\nsix\n").unwrap();
    let unknown = unknown.to_str().unwrap();
    let not_a_number = not_a_number.to_str().unwrap();
    let cases: [(&[&str], &str); 10] = [
        (&["--shard", "0/3"], "K must be between 1 and N = 3"),
        (&["--shard", "4/3"], "K must be between 1 and N = 3"),
        (&["--shard", "1/0"], "N must be at least 1"),
        (
            &["--tol-mm", "-1"],
            "--tol-mm must be finite and >= 0, got -1",
        ),
        (&["--tol-deg", "-0.1"], "--tol-deg must be finite and >= 0"),
        (&["--geometries", unknown], "unknown column 'l13'"),
        (
            &["--geometries", not_a_number],
            "row 1, column l11: 'six' is not a number",
        ),
        (
            &["--corners", "0.5,0.5,0.6"],
            "x,y pairs of at least 3 corners",
        ),
        (&["--corners", "0.5,0.5,0.6,0.5,0.5,0.5"], "coincide"),
        (&["--methods", "3rrr,fast"], "unknown method 'fast'"),
    ];
    for (args, message) in cases {
        let mut all = vec!["analyze", "tolerance", "--quiet"];
        all.extend_from_slice(args);
        let out = prrr(&all);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{args:?} succeeded");
        assert!(stderr.contains(message), "{args:?}: {stderr}");
        assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
    }
}

/// Geometries that cannot be built or cannot reach the trajectory are flagged rows.
#[test]
fn unassemblable_geometries_are_flagged_rows() {
    let dir = tempfile::tempdir().unwrap();
    let g = dir.path().join("g.csv");
    std::fs::write(&g, "l11,x_B2p,y_B2p,x_A2\n-0.6,,,\n,0,0,\n,,,5\n,,,\n").unwrap();
    let out = dir.path().join("out.csv");
    tolerance(&[
        "--geometries",
        g.to_str().unwrap(),
        "--csv",
        out.to_str().unwrap(),
    ]);
    let rows = rows(&out);
    assert_eq!(rows.len(), 12);
    let case = |c: usize| &rows[3 * c..3 * c + 3];
    for r in case(0) {
        assert_eq!(
            (r["reachable"].as_str(), r["singular"].as_str()),
            ("0", "1")
        );
        assert!(r["note"].contains("invalid geometry: link length l11 must be positive"));
        assert_eq!(r["dxy_max_mm"], "inf");
    }
    assert!(case(1)[0]["note"].contains("collinear or coincident"));
    for r in case(2) {
        assert_eq!((r["reachable"].as_str(), r["note"].as_str()), ("0", ""));
    }
    for r in case(3) {
        assert_eq!(r["reachable"], "1");
        assert_eq!(r["x_A2"], "0");
    }
}
