//! The design parameters ξ as named columns — the names of the manipulator FMU's parameters, in
//! SI units (m, rad) — and reading a file of geometries, one per row.

use std::io::Read;

use prrr_kinematics::GeometryParams;

/// The columns of a geometry, in the order they are written.
pub const GEOMETRY_COLUMNS: [&str; 21] = [
    "x_A1",
    "y_A1",
    "x_A2",
    "y_A2",
    "x_A3",
    "y_A3",
    "x_B1p",
    "y_B1p",
    "x_B2p",
    "y_B2p",
    "x_B3p",
    "y_B3p",
    "l11",
    "l12",
    "l21",
    "l22",
    "l31",
    "l32",
    "alpha",
    "delta_min",
    "delta_max",
];

/// The parameter of column `column` (an index into [`GEOMETRY_COLUMNS`]).
pub fn parameter(params: &mut GeometryParams, column: usize) -> &mut f64 {
    match column {
        0..=5 => {
            let p = &mut params.base[column / 2];
            if column % 2 == 0 {
                &mut p.x
            } else {
                &mut p.y
            }
        }
        6..=11 => {
            let p = &mut params.platform[(column - 6) / 2];
            if column % 2 == 0 {
                &mut p.x
            } else {
                &mut p.y
            }
        }
        12..=17 => {
            let chain = (column - 12) / 2;
            if column % 2 == 0 {
                &mut params.proximal[chain]
            } else {
                &mut params.distal[chain]
            }
        }
        18 => &mut params.alpha,
        19 => &mut params.delta_min,
        _ => &mut params.delta_max,
    }
}

/// The values of every column, in the order of [`GEOMETRY_COLUMNS`].
pub fn values(params: &GeometryParams) -> [f64; 21] {
    let mut p = *params;
    std::array::from_fn(|c| *parameter(&mut p, c))
}

/// Reads geometries from CSV: a header naming some of [`GEOMETRY_COLUMNS`] (any order; a
/// missing or empty cell is the `nominal` value), one geometry per row. An unknown or repeated
/// column, or a cell that is not a number, is an error naming the row and column. Values are
/// not validated here: a geometry that cannot be built is flagged per case later.
pub fn read_geometries(
    input: impl Read,
    source: &str,
    nominal: &GeometryParams,
) -> Result<Vec<GeometryParams>, String> {
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_reader(input);
    let header = reader
        .headers()
        .map_err(|e| format!("{source}: cannot read the header: {e}"))?
        .clone();
    let mut columns = Vec::with_capacity(header.len());
    for name in &header {
        let Some(c) = GEOMETRY_COLUMNS.iter().position(|n| *n == name) else {
            return Err(format!(
                "{source}: unknown column '{name}' (known: {})",
                GEOMETRY_COLUMNS.join(", ")
            ));
        };
        if columns.contains(&c) {
            return Err(format!("{source}: column '{name}' appears twice"));
        }
        columns.push(c);
    }
    let mut geometries = Vec::new();
    for (row, record) in reader.records().enumerate() {
        let record = record.map_err(|e| format!("{source}: row {row}: {e}"))?;
        let mut params = *nominal;
        for (cell, &c) in record.iter().zip(&columns) {
            if cell.is_empty() {
                continue;
            }
            *parameter(&mut params, c) = cell.parse().map_err(|_| {
                format!(
                    "{source}: row {row}, column {}: '{cell}' is not a number",
                    GEOMETRY_COLUMNS[c]
                )
            })?;
        }
        geometries.push(params);
    }
    Ok(geometries)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_parameter_has_one_column() {
        let mut p = GeometryParams::table_i();
        for c in 0..GEOMETRY_COLUMNS.len() {
            *parameter(&mut p, c) = c as f64 + 0.5;
        }
        assert_eq!(values(&p), std::array::from_fn(|c| c as f64 + 0.5));
        assert_eq!(p.base[1].y, 3.5);
        assert_eq!(p.platform[2].x, 10.5);
        assert_eq!(p.distal[0], 13.5);
        assert_eq!(p.proximal[2], 16.5);
        assert_eq!((p.alpha, p.delta_min, p.delta_max), (18.5, 19.5, 20.5));
    }

    #[test]
    fn missing_columns_are_nominal_and_errors_are_named() {
        let nominal = GeometryParams::table_i();
        let g = read_geometries("l11,x_A2\n0.61,0.001\n,\n".as_bytes(), "g.csv", &nominal).unwrap();
        assert_eq!(g.len(), 2);
        assert_eq!((g[0].proximal[0], g[0].base[1].x), (0.61, 0.001));
        assert_eq!(g[0].distal, nominal.distal);
        assert_eq!(g[1], nominal);
        let e = read_geometries("l11,l13\n0.6,0.6\n".as_bytes(), "g.csv", &nominal).unwrap_err();
        assert!(e.contains("unknown column 'l13'"), "{e}");
        let e = read_geometries("l11\n0.6\nabc\n".as_bytes(), "g.csv", &nominal).unwrap_err();
        assert!(e.contains("row 1, column l11: 'abc'"), "{e}");
        let e = read_geometries("l11,l11\n0.6,0.6\n".as_bytes(), "g.csv", &nominal).unwrap_err();
        assert!(e.contains("twice"), "{e}");
    }
}
