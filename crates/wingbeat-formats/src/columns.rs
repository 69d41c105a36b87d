//! Comma-separated text with a header row of column names: the shared
//! front end of the marker, outline and angle readers.

use std::path::Path;

use crate::error::FormatError;

/// The header's column names and the remaining non-blank lines with their
/// 0-based line indices.
pub(crate) fn header_and_rows<'a>(
    text: &'a str,
    path: &Path,
) -> Result<(Vec<String>, impl Iterator<Item = (usize, &'a str)>), FormatError> {
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
    let (_, header) = lines
        .next()
        .ok_or_else(|| FormatError::content(path, "is empty"))?;
    let cols = header
        .split(',')
        .map(|c| c.trim().trim_matches('"').to_string())
        .collect();
    Ok((cols, lines))
}

/// A row's comma-separated cells, which must be as many as the header's
/// `width` columns; the error names the file and `line` (from 1).
pub(crate) fn row_cells<'a>(
    line: &'a str,
    line_no: usize,
    width: usize,
    path: &Path,
) -> Result<Vec<&'a str>, FormatError> {
    let cells: Vec<&str> = line.split(',').collect();
    if cells.len() != width {
        return Err(FormatError::syntax(
            path,
            line_no,
            format!("{} fields, the header has {width}", cells.len()),
        ));
    }
    Ok(cells)
}

/// The named columns (matched without regard to case) as finite numbers,
/// one vector per name. Errors name the file, the line and the column.
pub fn numeric_columns(
    text: &str,
    path: &Path,
    names: &[&str],
) -> Result<Vec<Vec<f64>>, FormatError> {
    let (cols, lines) = header_and_rows(text, path)?;
    let idx = names
        .iter()
        .map(|n| {
            cols.iter()
                .position(|c| c.eq_ignore_ascii_case(n))
                .ok_or_else(|| {
                    FormatError::syntax(
                        path,
                        1,
                        format!(
                            "no column `{n}` in the header (it has: {})",
                            cols.join(", ")
                        ),
                    )
                })
        })
        .collect::<Result<Vec<_>, _>>()?;
    let mut out = vec![Vec::new(); names.len()];
    for (i, line) in lines {
        let cells: Vec<&str> = line.split(',').map(str::trim).collect();
        for (k, &j) in idx.iter().enumerate() {
            let cell = cells.get(j).copied().unwrap_or("");
            let v = cell
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| {
                    FormatError::syntax(
                        path,
                        i + 1,
                        format!("column `{}`: `{cell}` is not a finite number", names[k]),
                    )
                })?;
            out[k].push(v);
        }
    }
    if out[0].is_empty() {
        return Err(FormatError::content(path, "has a header but no rows"));
    }
    Ok(out)
}
