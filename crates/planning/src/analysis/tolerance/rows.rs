//! The results CSV of a tolerance study: one row per case, trajectory, φ and method, with the
//! geometry it ran on (so any row can be re-run alone with `--geometries`).

use std::fmt::Write as _;

use prrr_kinematics::GeometryParams;

use super::super::nominal_plan::{Outcome, StudyMethod};
use super::geometry_columns::{values, GEOMETRY_COLUMNS};

/// The result columns, before the geometry's and the final `note`.
pub const RESULT_COLUMNS: [&str; 9] = [
    "case",
    "trajectory",
    "phi_deg",
    "method",
    "dxy_max_mm",
    "dphi_max_deg",
    "reachable",
    "feasible",
    "singular",
];

/// The header line (with its newline).
pub fn header() -> String {
    let mut line = RESULT_COLUMNS.join(",");
    for c in GEOMETRY_COLUMNS {
        line.push(',');
        line.push_str(c);
    }
    line.push_str(",note\n");
    line
}

/// One row to write.
pub struct Row<'a> {
    pub case: usize,
    pub trajectory: &'a str,
    pub phi_deg: f64,
    pub method: StudyMethod,
    pub outcome: &'a Outcome,
    pub params: &'a GeometryParams,
    /// Why the geometry could not be built, or empty.
    pub note: &'a str,
}

/// Appends `row` as a CSV line. Numbers are written in Rust's shortest round-trip form (the
/// geometry reads back bit for bit); Δxy̅ in mm and Δφ̅ in degrees as in Table III's CSV.
pub fn push_row(out: &mut String, row: &Row<'_>) {
    let o = row.outcome;
    // Writing into a String cannot fail.
    let _ = write!(
        out,
        "{},{},{},{},{},{},{},{},{}",
        row.case,
        quoted(row.trajectory),
        row.phi_deg,
        row.method,
        o.dxy_max * 1e3,
        o.dphi_max.to_degrees(),
        u8::from(o.reachable),
        u8::from(o.feasible),
        u8::from(o.singular),
    );
    for v in values(row.params) {
        let _ = write!(out, ",{v}");
    }
    out.push(',');
    out.push_str(&quoted(row.note));
    out.push('\n');
}

/// A CSV field, quoted when it has to be.
fn quoted(field: &str) -> std::borrow::Cow<'_, str> {
    if field.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", field.replace('"', "\"\"")).into()
    } else {
        field.into()
    }
}

/// The columns a summary needs, read back from a results file.
#[derive(Debug, Clone, PartialEq)]
pub struct ResultRow {
    pub case: usize,
    pub trajectory: String,
    pub phi_deg: f64,
    pub method: String,
    pub dxy_max_mm: f64,
    pub dphi_max_deg: f64,
    pub reachable: bool,
    pub feasible: bool,
    pub singular: bool,
}

/// Reads the rows of a results file (`source` names it in errors).
pub fn read_results(input: impl std::io::Read, source: &str) -> Result<Vec<ResultRow>, String> {
    let mut reader = csv::Reader::from_reader(input);
    let header = reader
        .headers()
        .map_err(|e| format!("{source}: cannot read the header: {e}"))?
        .clone();
    let index: Vec<usize> = RESULT_COLUMNS
        .iter()
        .map(|name| {
            header.iter().position(|h| h == *name).ok_or_else(|| {
                format!("{source}: no column '{name}' (not a tolerance results file?)")
            })
        })
        .collect::<Result<_, _>>()?;
    let mut rows = Vec::new();
    for (line, record) in reader.records().enumerate() {
        let record = record.map_err(|e| format!("{source}: row {line}: {e}"))?;
        let cell = |k: usize| record.get(index[k]).unwrap_or("");
        let bad = |k: usize| {
            format!(
                "{source}: row {line}, column {}: '{}'",
                RESULT_COLUMNS[k],
                cell(k)
            )
        };
        let number = |k: usize| cell(k).parse::<f64>().map_err(|_| bad(k));
        let flag = |k: usize| match cell(k) {
            "0" => Ok(false),
            "1" => Ok(true),
            _ => Err(bad(k)),
        };
        rows.push(ResultRow {
            case: cell(0).parse().map_err(|_| bad(0))?,
            trajectory: cell(1).to_string(),
            phi_deg: number(2)?,
            method: cell(3).to_string(),
            dxy_max_mm: number(4)?,
            dphi_max_deg: number(5)?,
            reachable: flag(6)?,
            feasible: flag(7)?,
            singular: flag(8)?,
        });
    }
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::method::Method;

    #[test]
    fn a_written_row_reads_back() {
        let params = GeometryParams::table_i();
        let outcome = Outcome {
            dxy_max: 0.006_57,
            dphi_max: f64::INFINITY,
            reachable: true,
            feasible: false,
            singular: true,
        };
        let mut text = header();
        push_row(
            &mut text,
            &Row {
                case: 12,
                trajectory: "I",
                phi_deg: -45.0,
                method: StudyMethod::Fixed(Method::Gain),
                outcome: &outcome,
                params: &params,
                note: "a, \"b\"",
            },
        );
        let rows = read_results(text.as_bytes(), "t.csv").unwrap();
        assert_eq!(
            rows,
            vec![ResultRow {
                case: 12,
                trajectory: "I".into(),
                phi_deg: -45.0,
                method: "gain".into(),
                dxy_max_mm: 0.006_57 * 1e3,
                dphi_max_deg: f64::INFINITY,
                reachable: true,
                feasible: false,
                singular: true,
            }]
        );
        let mut reader = csv::Reader::from_reader(text.as_bytes());
        let record = reader.records().next().unwrap().unwrap();
        assert_eq!(record.len(), 31);
        assert_eq!(&record[30], "a, \"b\"");
        assert_eq!(record[10].parse::<f64>().unwrap(), params.base[0].y);
    }
}
