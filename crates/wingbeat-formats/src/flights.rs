//! A marker table of several flights in one file (the layout of
//! `examples/hawk/`): a sequence column, a time column (frames may be
//! missing), body-trajectory columns, and `<name>_x`, `_y`, `_z` marker
//! columns; other columns (text such as a behaviour label) are ignored. And
//! a template of fixed points: one row of marker triples (the hawk's mean
//! shape, with the shoulders the moving markers lack).
//!
//! Values are in the file's units and axes, as read; `NaN` or an empty
//! marker cell is an untracked marker.

use std::path::Path;

use glam::DVec3;

use crate::columns::{header_and_rows, row_cells};
use crate::error::FormatError;
use crate::marker_files::{cell, marker_columns};

/// Which columns hold what.
#[derive(Debug, Clone, Copy)]
pub struct FlightColumns<'a> {
    /// The sequence's name (rows of one sequence are contiguous).
    pub sequence: &'a str,
    /// Time (s).
    pub time: &'a str,
    /// Further numeric columns read for every row (trajectory, body angle).
    pub channels: &'a [&'a str],
}

/// One sequence's rows.
#[derive(Debug, Clone, PartialEq)]
pub struct FlightRows {
    /// The sequence's name.
    pub id: String,
    /// Line of its first row (from 1).
    pub first_line: usize,
    /// Each row's time (s).
    pub times: Vec<f64>,
    /// Each channel's value at each row, in the order of
    /// [`FlightColumns::channels`].
    pub channels: Vec<Vec<f64>>,
    /// Marker positions, `rows x markers` (NaN where untracked).
    pub markers: Vec<DVec3>,
}

/// The table: marker names and the sequences in the file's order.
#[derive(Debug, Clone, PartialEq)]
pub struct FlightTable {
    /// Marker names.
    pub names: Vec<String>,
    /// The sequences.
    pub flights: Vec<FlightRows>,
}

fn column(cols: &[String], name: &str, path: &Path) -> Result<usize, FormatError> {
    cols.iter()
        .position(|c| c.eq_ignore_ascii_case(name))
        .ok_or_else(|| {
            FormatError::syntax(
                path,
                1,
                format!("no `{name}` column; the header has {}", cols.join(", ")),
            )
        })
}

/// Parses a table of several flights. Every row needs its sequence, a
/// time and every channel (a missing one is an error naming the line and
/// column); a sequence's rows must be contiguous.
pub fn parse_flights(
    text: &str,
    path: &Path,
    spec: &FlightColumns<'_>,
) -> Result<FlightTable, FormatError> {
    let (cols, lines) = header_and_rows(text, path)?;
    let seq = column(&cols, spec.sequence, path)?;
    let time = column(&cols, spec.time, path)?;
    let chans: Vec<usize> = spec
        .channels
        .iter()
        .map(|c| column(&cols, c, path))
        .collect::<Result<_, _>>()?;
    let (names, triples) = marker_columns(&cols, path)?;
    let mut flights: Vec<FlightRows> = Vec::new();
    for (i, line) in lines {
        let n = i + 1;
        let cells = row_cells(line, n, cols.len(), path)?;
        let id = cells[seq].trim();
        if id.is_empty() {
            return Err(FormatError::syntax(
                path,
                n,
                format!("column `{}`: no sequence name", cols[seq]),
            ));
        }
        let needed = |c: usize| -> Result<f64, FormatError> {
            let v = cell(path, n, &cols[c], cells[c])?;
            if v.is_nan() {
                return Err(FormatError::syntax(
                    path,
                    n,
                    format!("column `{}`: the value is missing", cols[c]),
                ));
            }
            Ok(v)
        };
        let t = needed(time)?;
        let values: Vec<f64> = chans.iter().map(|&c| needed(c)).collect::<Result<_, _>>()?;
        if flights.last().is_none_or(|f| f.id != id) {
            if let Some(f) = flights.iter().find(|f| f.id == id) {
                return Err(FormatError::syntax(
                    path,
                    n,
                    format!(
                        "sequence `{id}` starts again here; its rows began on line {} and must be together",
                        f.first_line
                    ),
                ));
            }
            flights.push(FlightRows {
                id: id.to_string(),
                first_line: n,
                times: Vec::new(),
                channels: vec![Vec::new(); chans.len()],
                markers: Vec::new(),
            });
        }
        let f = flights.last_mut().expect("pushed above");
        f.times.push(t);
        for (ch, v) in f.channels.iter_mut().zip(values) {
            ch.push(v);
        }
        for tr in &triples {
            let v: Vec<f64> = tr
                .iter()
                .map(|&c| cell(path, n, &cols[c], cells[c]))
                .collect::<Result<_, _>>()?;
            let p = DVec3::new(v[0], v[1], v[2]);
            f.markers.push(if p.is_finite() { p } else { DVec3::NAN });
        }
    }
    if flights.is_empty() {
        return Err(FormatError::content(path, "has a header but no rows"));
    }
    Ok(FlightTable { names, flights })
}

/// Reads a table of several flights (see [`parse_flights`]).
pub fn read_flights(path: &Path, spec: &FlightColumns<'_>) -> Result<FlightTable, FormatError> {
    let text = crate::input_file::read_text(path, crate::input_file::Kind::Markers)?;
    parse_flights(&text, path, spec)
}

/// Parses a template of fixed points: a header of marker triples and one
/// row; every point must be a number.
pub fn parse_template(text: &str, path: &Path) -> Result<Vec<(String, DVec3)>, FormatError> {
    let (cols, mut lines) = header_and_rows(text, path)?;
    let (names, triples) = marker_columns(&cols, path)?;
    let (i, line) = lines
        .next()
        .ok_or_else(|| FormatError::content(path, "has a header but no row of points"))?;
    let cells = row_cells(line, i + 1, cols.len(), path)?;
    names
        .into_iter()
        .zip(triples)
        .map(|(name, tr)| {
            let v: Vec<f64> = tr
                .iter()
                .map(|&c| cell(path, i + 1, &cols[c], cells[c]))
                .collect::<Result<_, _>>()?;
            let p = DVec3::new(v[0], v[1], v[2]);
            if !p.is_finite() {
                return Err(FormatError::syntax(
                    path,
                    i + 1,
                    format!("point `{name}` is missing a coordinate"),
                ));
            }
            Ok((name, p))
        })
        .collect()
}

/// Reads a template of fixed points (see [`parse_template`]).
pub fn read_template(path: &Path) -> Result<Vec<(String, DVec3)>, FormatError> {
    let text = crate::input_file::read_text(path, crate::input_file::Kind::Markers)?;
    parse_template(&text, path)
}

#[cfg(test)]
mod tests {
    use super::*;

    const SPEC: FlightColumns<'static> = FlightColumns {
        sequence: "seqID",
        time: "time_s",
        channels: &["horz_distance_m", "body_pitch_deg"],
    };

    #[test]
    fn sequences_are_grouped_with_their_channels_and_markers() {
        let text = "seqID,time_s,horz_distance_m,body_pitch_deg,behaviour,tip_x,tip_y,tip_z\n\
                    a,0.0,8.0,1.5,flapping,0.1,0.2,0.3\n\
                    a,0.01,7.9,2.0,flapping,,,\n\
                    b,-0.02,8.1,0.5,flapping_initial,0.4,0.5,0.6\n";
        let t = parse_flights(text, Path::new("h.csv"), &SPEC).unwrap();
        assert_eq!(t.names, ["tip"]);
        assert_eq!(t.flights.len(), 2);
        let a = &t.flights[0];
        assert_eq!((a.id.as_str(), a.first_line), ("a", 2));
        assert_eq!(a.times, [0.0, 0.01]);
        assert_eq!(a.channels, [vec![8.0, 7.9], vec![1.5, 2.0]]);
        assert_eq!(a.markers[0], DVec3::new(0.1, 0.2, 0.3));
        assert!(a.markers[1].is_nan());
        assert_eq!(t.flights[1].first_line, 4);
    }

    #[test]
    fn bad_tables_name_the_line_and_column() {
        let e = |text: &str| {
            parse_flights(text, Path::new("h.csv"), &SPEC)
                .unwrap_err()
                .to_string()
        };
        let head = "seqID,time_s,horz_distance_m,body_pitch_deg,tip_x,tip_y,tip_z\n";
        let s = e(&format!(
            "{head}a,0,8,1,0,0,0\nb,0,8,1,0,0,0\na,0.01,8,1,0,0,0\n"
        ));
        assert!(
            s.contains("h.csv:4")
                && s.contains("sequence `a` starts again here")
                && s.contains("line 2"),
            "{s}"
        );
        let s = e(&format!("{head}a,0,8,,0,0,0\n"));
        assert!(
            s.contains("h.csv:2") && s.contains("column `body_pitch_deg`: the value is missing"),
            "{s}"
        );
        let s = e(&format!("{head}a,zero,8,1,0,0,0\n"));
        assert!(s.contains("column `time_s`"), "{s}");
        let s = e("seqID,time_s,body_pitch_deg,tip_x,tip_y,tip_z\na,0,1,0,0,0\n");
        assert!(s.contains("no `horz_distance_m` column"), "{s}");
        let s = e(&format!("{head},0,8,1,0,0,0\n"));
        assert!(s.contains("no sequence name"), "{s}");
    }

    #[test]
    fn a_template_gives_named_points() {
        let p =
            parse_template("a_x,a_y,a_z,b_x,b_y,b_z\n1,2,3,4,5,6\n", Path::new("t.csv")).unwrap();
        assert_eq!(
            p,
            [
                ("a".to_string(), DVec3::new(1.0, 2.0, 3.0)),
                ("b".to_string(), DVec3::new(4.0, 5.0, 6.0))
            ]
        );
        let e = parse_template("a_x,a_y,a_z\n1,,3\n", Path::new("t.csv"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("point `a` is missing a coordinate"), "{e}");
    }

    #[test]
    fn the_hawk_data_reads_whole() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/hawk");
        let spec = FlightColumns {
            sequence: "seqID",
            time: "time_s",
            channels: &["horz_distance_m", "vert_distance_m", "body_pitch_deg"],
        };
        let t = read_flights(&dir.join("hawk_toothless_flapping_9m.csv"), &spec).unwrap();
        assert_eq!(t.flights.len(), 34);
        assert_eq!(t.flights.iter().map(|f| f.times.len()).sum::<usize>(), 2337);
        assert_eq!(t.names.len(), 8);
        let shape = read_template(&dir.join("mean_hawk_shape.csv")).unwrap();
        assert_eq!(shape.len(), 14);
        assert!(shape
            .iter()
            .any(|(n, p)| n == "right_shoulder" && (p.x - 0.06).abs() < 1e-12));
    }
}
