//! Coefficient tables from CSV: columns angle of attack (degrees), `C_L`,
//! `C_D`, one row per angle. A header row is allowed (detected when its
//! first field is not a number); `#` starts a comment line.

use std::path::Path;

use wingbeat_core::CoefficientTable;

use crate::error::FormatError;

/// The table a scenario's `model.coefficients` names, relative to `base`:
/// none for a model name, else the CSV file read.
pub fn scenario_table(
    coefficients: &str,
    base: &Path,
) -> Result<Option<CoefficientTable>, FormatError> {
    Ok(match coefficients {
        "thesis" | "dickinson-1999" | "stalled-plate" | "attached-plate" => None,
        rel => Some(read_table(&base.join(rel))?),
    })
}

/// Parses a coefficient table from CSV text; `path` names it in errors.
pub fn parse_table(text: &str, path: &Path) -> Result<CoefficientTable, FormatError> {
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        .comment(Some(b'#'))
        .trim(csv::Trim::All)
        .flexible(true)
        .from_reader(text.as_bytes());
    let mut rows = Vec::new();
    for (i, rec) in reader.records().enumerate() {
        let rec = rec.map_err(|e| FormatError::content(path, e.to_string()))?;
        let line = rec.position().map_or(i + 1, |p| p.line() as usize);
        if rec.iter().all(str::is_empty) {
            continue;
        }
        if rows.is_empty() && i == 0 && rec.get(0).is_some_and(|s| s.parse::<f64>().is_err()) {
            continue; // header
        }
        if rec.len() < 3 {
            return Err(FormatError::syntax(
                path,
                line,
                format!(
                    "expected 3 columns (alpha_deg, C_L, C_D), found {}",
                    rec.len()
                ),
            ));
        }
        let mut v = [0.0; 3];
        for (j, name) in ["alpha_deg", "C_L", "C_D"].iter().enumerate() {
            let s = &rec[j];
            v[j] = s
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| {
                    FormatError::syntax(path, line, format!("{name} `{s}` is not a finite number"))
                })?;
        }
        if v[0].abs() > 90.0 {
            return Err(FormatError::syntax(
                path,
                line,
                format!("alpha_deg {} is outside -90..90 degrees", v[0]),
            ));
        }
        rows.push((v[0].to_radians(), v[1], v[2]));
    }
    CoefficientTable::new(&rows).map_err(|e| FormatError::core(path, e))
}

/// Reads a coefficient table from a CSV file.
pub fn read_table(path: &Path) -> Result<CoefficientTable, FormatError> {
    let text = crate::input_file::read_text(path, crate::input_file::Kind::Coefficients)?;
    parse_table(&text, path)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_a_half_table_with_header() {
        let text = "alpha_deg,C_L,C_D\n0,0,0.1\n45,1.5,1.4\n90,0,3\n";
        let t = parse_table(text, Path::new("c.csv")).unwrap();
        let (cl, cd) = t.eval((-45f64).to_radians());
        assert!((cl + 1.5).abs() < 1e-12 && (cd - 1.4).abs() < 1e-12);
    }

    #[test]
    fn bad_cells_name_line_and_column() {
        let e = parse_table("alpha_deg,C_L,C_D\n0,0,0\n45,x,1\n", Path::new("c.csv")).unwrap_err();
        assert_eq!(e.to_string(), "c.csv:3: C_L `x` is not a finite number");
        let e = parse_table("0,0\n", Path::new("c.csv")).unwrap_err();
        assert!(e.to_string().contains("expected 3 columns"), "{e}");
        let e = parse_table("0,0,0\n100,0,0\n", Path::new("c.csv")).unwrap_err();
        assert!(e.to_string().contains("outside -90..90"), "{e}");
        let e = parse_table("0,0,0\n45,1,1\n", Path::new("c.csv")).unwrap_err();
        assert!(e.to_string().contains("must cover"), "{e}");
    }
}
