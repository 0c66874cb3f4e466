//! Small formatting helpers shared by the analyses: aligned text tables, percentages, δ lists.

/// Improvement of `value` over `baseline` in percent (positive = smaller error).
pub fn improvement_pct(baseline: f64, value: f64) -> f64 {
    if baseline.is_finite() && baseline > 0.0 {
        100.0 * (baseline - value) / baseline
    } else {
        f64::NAN
    }
}

/// δ values in metres separated by `;` (the CSV `deltas` column).
pub fn join_deltas(deltas: &[f64]) -> String {
    deltas
        .iter()
        .map(f64::to_string)
        .collect::<Vec<_>>()
        .join(";")
}

/// A plain-text table with right-aligned columns under a header and a rule.
pub struct TextTable {
    rows: Vec<Vec<String>>,
}

impl TextTable {
    pub fn new(header: &[&str]) -> Self {
        Self {
            rows: vec![header.iter().map(|h| h.to_string()).collect()],
        }
    }

    pub fn row(&mut self, cells: Vec<String>) {
        self.rows.push(cells);
    }

    pub fn render(&self) -> String {
        let columns = self.rows.iter().map(Vec::len).max().unwrap_or(0);
        let width: Vec<usize> = (0..columns)
            .map(|c| {
                self.rows
                    .iter()
                    .filter_map(|r| r.get(c))
                    .map(|s| s.chars().count())
                    .max()
                    .unwrap_or(0)
            })
            .collect();
        let mut out = String::new();
        for (i, row) in self.rows.iter().enumerate() {
            let line: Vec<String> = row
                .iter()
                .enumerate()
                .map(|(c, s)| format!("{}{s}", " ".repeat(width[c] - s.chars().count())))
                .collect();
            out.push_str(line.join("  ").trim_end());
            out.push('\n');
            if i == 0 {
                let total = width.iter().sum::<usize>() + 2 * columns.saturating_sub(1);
                out.push_str(&"-".repeat(total));
                out.push('\n');
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn helpers_format_as_documented() {
        assert_eq!(join_deltas(&[0.1, -0.25]), "0.1;-0.25");
        assert!((improvement_pct(10.0, 3.0) - 70.0).abs() < 1e-12);
        assert!(improvement_pct(f64::INFINITY, 3.0).is_nan());
        let mut t = TextTable::new(&["a", "bb"]);
        t.row(vec!["123".into(), "4".into()]);
        assert_eq!(t.render(), "  a  bb\n-------\n123   4\n");
    }
}
