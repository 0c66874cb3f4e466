//! `prrr kinematics`: evaluates poses from a CSV file (IK, Jacobians, indices, error bounds).

use std::io::{Read, Write};
use std::path::PathBuf;

use clap::Args;

use crate::kinematics::{
    evaluate, nonlinear_worst_case, Branch, Evaluation, Geometry, JointErrors, KinematicsError,
    Pose, PoseError, WorkingMode,
};

/// Evaluate poses: inverse kinematics, Jacobians, κ, η, γ and the pose-error bounds (SI units).
///
/// `det_a` is det A of eq 10 made dimensionless by l12·l22·l32·|B'1B'3| (as the FMU's `det_a`):
/// its sign is the assembly mode, |det_a| → 0 at a type-II singularity.
#[derive(Debug, Args)]
pub struct KinematicsArgs {
    /// Input CSV with columns x,y,phi,delta [m, m, rad, m] and optionally mode1,mode2,mode3 (±1);
    /// `-` reads standard input.
    #[arg(long, short)]
    pub input: PathBuf,
    /// Output CSV; `-` writes standard output.
    #[arg(long, short, default_value = "-")]
    pub output: PathBuf,
    /// Rotary joint error Δθ_1..3 [deg] (paper: 0.1°).
    #[arg(long, default_value_t = 0.1)]
    pub joint_error_deg: f64,
    /// Prismatic joint error Δδ [µm] (paper: 10 µm).
    #[arg(long, default_value_t = 10.0)]
    pub prismatic_error_um: f64,
}

/// The output columns, in order (the same names as the FMU variables).
pub const OUTPUT_COLUMNS: [&str; 29] = [
    "x",
    "y",
    "phi",
    "delta",
    "mode1",
    "mode2",
    "mode3",
    "theta1",
    "theta2",
    "theta3",
    "psi1",
    "psi2",
    "psi3",
    "det_a",
    "kappa",
    "eta",
    "gamma",
    "err_x",
    "err_y",
    "err_phi",
    "err_xy",
    "nl_err_x",
    "nl_err_y",
    "nl_err_phi",
    "nl_err_xy",
    "singular",
    "reachable",
    "type_one",
    "message",
];

/// Reads, evaluates and writes every row; a malformed file is an error naming the line, an
/// unreachable or non-finite pose is a row with `reachable` = 0 and a message.
pub fn run(args: &KinematicsArgs) -> Result<(), String> {
    let errors = JointErrors::new([
        args.joint_error_deg.to_radians(),
        args.joint_error_deg.to_radians(),
        args.joint_error_deg.to_radians(),
        args.prismatic_error_um * 1e-6,
    ])
    .map_err(|e| e.to_string())?;
    let input: Box<dyn Read> = if args.input.as_os_str() == "-" {
        Box::new(std::io::stdin())
    } else {
        Box::new(
            std::fs::File::open(&args.input)
                .map_err(|e| format!("cannot open {}: {e}", args.input.display()))?,
        )
    };
    let output: Box<dyn Write> = if args.output.as_os_str() == "-" {
        Box::new(std::io::stdout().lock())
    } else {
        Box::new(
            std::fs::File::create(&args.output)
                .map_err(|e| format!("cannot create {}: {e}", args.output.display()))?,
        )
    };
    evaluate_csv(input, output, &Geometry::table_i(), &errors)
}

/// The CSV transformation behind `prrr kinematics`, on any reader and writer.
pub fn evaluate_csv(
    input: impl Read,
    output: impl Write,
    geometry: &Geometry,
    errors: &JointErrors,
) -> Result<(), String> {
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_reader(input);
    let headers = reader.headers().map_err(|e| e.to_string())?.clone();
    let column = |name: &str| headers.iter().position(|h| h == name);
    let required: Vec<usize> = ["x", "y", "phi", "delta"]
        .iter()
        .map(|n| column(n).ok_or(format!("input has no column '{n}' (need x,y,phi,delta)")))
        .collect::<Result<_, _>>()?;
    let modes: Option<Vec<usize>> = ["mode1", "mode2", "mode3"]
        .iter()
        .map(|n| column(n))
        .collect();
    let mut writer = csv::Writer::from_writer(output);
    writer
        .write_record(OUTPUT_COLUMNS)
        .map_err(|e| e.to_string())?;
    for (row, record) in reader.records().enumerate() {
        let line = row + 2;
        let record = record.map_err(|e| format!("line {line}: {e}"))?;
        let number = |i: usize| -> Result<f64, String> {
            let text = record.get(i).unwrap_or("");
            text.parse::<f64>().map_err(|_| {
                format!(
                    "line {line}: '{text}' in column '{}' is not a number",
                    &headers[i]
                )
            })
        };
        let [x, y, phi, delta] = [0, 1, 2, 3].map(|k| number(required[k]));
        let (x, y, phi, delta) = (x?, y?, phi?, delta?);
        let mode = match &modes {
            None => WorkingMode::default(),
            Some(cols) => {
                let mut branches = [Branch::Positive; 3];
                for (k, &c) in cols.iter().enumerate() {
                    let text = record.get(c).unwrap_or("");
                    branches[k] =
                        text.parse::<i64>()
                            .ok()
                            .and_then(Branch::from_sign)
                            .ok_or(format!(
                                "line {line}: mode{} must be 1 or -1, got '{text}'",
                                k + 1
                            ))?;
                }
                WorkingMode(branches)
            }
        };
        let pose = Pose::new(x, y, phi);
        let result = evaluate(geometry, &pose, delta, mode, errors);
        let fields = output_row(geometry, &pose, delta, mode, errors, result);
        writer.write_record(&fields).map_err(|e| e.to_string())?;
    }
    writer.flush().map_err(|e| e.to_string())
}

fn output_row(
    geometry: &Geometry,
    pose: &Pose,
    delta: f64,
    mode: WorkingMode,
    errors: &JointErrors,
    result: Result<Evaluation, KinematicsError>,
) -> Vec<String> {
    let mut fields: Vec<String> = [pose.x, pose.y, pose.phi, delta]
        .iter()
        .map(f64::to_string)
        .chain(mode.signs().iter().map(|s| (*s as i64).to_string()))
        .collect();
    let numbers = |values: &[f64]| values.iter().map(f64::to_string).collect::<Vec<_>>();
    match result {
        Ok(ev) => {
            fields.extend(numbers(&ev.ik.theta()));
            fields.extend(numbers(&ev.ik.psi()));
            let ix = ev.indices;
            fields.extend(numbers(&[ev.jacobian.det_a, ix.kappa, ix.eta, ix.gain]));
            let b = ev.bound;
            fields.extend(numbers(&[b.x, b.y, b.phi, b.xy]));
            let (nl, message) = match nonlinear_worst_case(geometry, &ev.ik, errors) {
                Ok(nl) => (nl, String::new()),
                Err(e) => (PoseError::INFINITE, format!("nonlinear worst case: {e}")),
            };
            fields.extend(numbers(&[nl.x, nl.y, nl.phi, nl.xy]));
            fields.push(u8::from(ev.singular()).to_string());
            fields.push("1".into());
            fields.push(ev.jacobian.type_one.to_string());
            fields.push(message);
        }
        Err(e) => {
            fields.extend(std::iter::repeat_n(String::new(), 6));
            fields.push(String::new()); // det_a
            fields.extend(numbers(&[f64::INFINITY, 0.0, f64::INFINITY]));
            fields.extend(std::iter::repeat_n("inf".to_string(), 8));
            fields.push("1".into());
            fields.push("0".into());
            fields.push(String::new());
            fields.push(e.to_string());
        }
    }
    fields
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run_csv(input: &str) -> Result<Vec<csv::StringRecord>, String> {
        let mut out = Vec::new();
        evaluate_csv(
            input.as_bytes(),
            &mut out,
            &Geometry::table_i(),
            &JointErrors::paper(),
        )?;
        let mut reader = csv::Reader::from_reader(out.as_slice());
        assert_eq!(
            reader.headers().unwrap().iter().collect::<Vec<_>>(),
            OUTPUT_COLUMNS
        );
        Ok(reader.records().map(Result::unwrap).collect())
    }

    #[test]
    fn rows_are_evaluated_and_unreachable_rows_kept() {
        let rows = run_csv("x,y,phi,delta\n0.37,0.55,0,0.1\n3,3,0,0\nnan,0.5,0,0\n").unwrap();
        assert_eq!(rows.len(), 3);
        let col = |name: &str| OUTPUT_COLUMNS.iter().position(|c| *c == name).unwrap();
        assert_eq!(&rows[0][col("reachable")], "1");
        let ev = evaluate(
            &Geometry::table_i(),
            &Pose::new(0.37, 0.55, 0.0),
            0.1,
            WorkingMode::default(),
            &JointErrors::paper(),
        )
        .unwrap();
        let gamma: f64 = rows[0][col("gamma")].parse().unwrap();
        assert_eq!(gamma, ev.indices.gain);
        assert_eq!(&rows[1][col("reachable")], "0");
        assert_eq!(&rows[1][col("kappa")], "inf");
        assert_eq!(&rows[1][col("eta")], "0");
        assert!(rows[1][col("message")].contains("unreachable"));
        assert!(rows[2][col("message")].contains("not finite"));
    }

    #[test]
    fn modes_are_read_and_bad_files_named() {
        let rows = run_csv("x,y,phi,delta,mode1,mode2,mode3\n0.37,0.55,0,0.1,-1,1,-1\n").unwrap();
        assert_eq!((&rows[0][4], &rows[0][5], &rows[0][6]), ("-1", "1", "-1"));
        assert!(run_csv("x,y,delta\n1,2,3\n").unwrap_err().contains("'phi'"));
        assert!(run_csv("x,y,phi,delta\n1,abc,0,0\n")
            .unwrap_err()
            .contains("line 2"));
        assert!(
            run_csv("x,y,phi,delta,mode1,mode2,mode3\n0.4,0.5,0,0,1,0,1\n")
                .unwrap_err()
                .contains("mode2")
        );
    }
}
