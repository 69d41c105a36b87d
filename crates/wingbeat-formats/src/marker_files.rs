//! Marker trajectory files:
//! - generic CSV: a `Time` (s) or `Frame` column and `<name>_x`, `<name>_y`,
//!   `<name>_z` columns, one row per frame; other columns are ignored
//!   (the layout of `examples/pigeon/`);
//! - DLTdv / Argus `*xyzpts.csv`: columns `pt1_X, pt1_Y, pt1_Z, pt2_X, ...`,
//!   one row per frame, no time column, names supplied by the user;
//! - C3D, read with the `c3dio` crate.
//!
//! `NaN`, `nan` or an empty cell is an untracked marker. Values are in the
//! file's units and axes; the caller maps them (`MarkerSet::to_analysis`).

use std::path::Path;

use glam::DVec3;
use wingbeat_mocap::MarkerSet;

use crate::columns::{header_and_rows, row_cells};
use crate::error::FormatError;

/// A file's layout.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MarkerFormat {
    /// `<name>_x/_y/_z` columns with a time or frame column.
    Csv,
    /// DLTdv / Argus `pt1_X ...` columns.
    Dltdv,
    /// C3D.
    C3d,
}

/// Guesses the format from the extension and the header.
#[must_use]
pub fn detect(path: &Path, text_head: &str) -> MarkerFormat {
    if path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("c3d"))
    {
        return MarkerFormat::C3d;
    }
    let header = text_head.lines().next().unwrap_or("");
    if header
        .split(',')
        .any(|c| c.trim().eq_ignore_ascii_case("pt1_x"))
    {
        MarkerFormat::Dltdv
    } else {
        MarkerFormat::Csv
    }
}

pub(crate) fn cell(path: &Path, line: usize, column: &str, s: &str) -> Result<f64, FormatError> {
    let t = s.trim();
    if t.is_empty() || t.eq_ignore_ascii_case("nan") {
        return Ok(f64::NAN);
    }
    match t.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        _ => Err(FormatError::syntax(
            path,
            line,
            format!("column `{column}`: `{t}` is not a number"),
        )),
    }
}

/// The marker columns of a header: each marker's name and its x, y and z
/// columns (`<name>_x`, `_y`, `_z`, in any case).
#[allow(clippy::type_complexity)]
pub(crate) fn marker_columns(
    cols: &[String],
    path: &Path,
) -> Result<(Vec<String>, Vec<[usize; 3]>), FormatError> {
    let mut names: Vec<String> = Vec::new();
    let mut triples: Vec<[usize; 3]> = Vec::new();
    for (i, c) in cols.iter().enumerate() {
        let lower = c.to_ascii_lowercase();
        if let Some(stem) = lower.strip_suffix("_x") {
            let stem_orig = &c[..stem.len()];
            let find = |s: &str| {
                cols.iter()
                    .position(|x| x.eq_ignore_ascii_case(&format!("{stem_orig}_{s}")))
            };
            match (find("y"), find("z")) {
                (Some(y), Some(z)) => {
                    names.push(stem_orig.to_string());
                    triples.push([i, y, z]);
                }
                _ => {
                    return Err(FormatError::syntax(
                        path,
                        1,
                        format!(
                            "marker `{stem_orig}` has a `{c}` column but lacks its _y or _z column"
                        ),
                    ))
                }
            }
        }
    }
    if names.is_empty() {
        return Err(FormatError::syntax(
            path,
            1,
            "no marker columns: expected <name>_x, <name>_y, <name>_z",
        ));
    }
    Ok((names, triples))
}

/// The frame interval (s): from a uniform time column (`times`: line and
/// time), which `fps` must agree with, or from `fps`.
fn frame_interval(
    times: &[(usize, f64)],
    fps: Option<f64>,
    path: &Path,
) -> Result<f64, FormatError> {
    Ok(match (times.len() >= 2, fps) {
        (true, _) => {
            let dt = times[1].1 - times[0].1;
            if !(dt > 0.0) {
                return Err(FormatError::syntax(
                    path,
                    times[1].0,
                    "the time column does not increase",
                ));
            }
            for w in times.windows(2) {
                let d = w[1].1 - w[0].1;
                if (d - dt).abs() > 1e-6 * dt.abs().max(1e-9) + 1e-9 {
                    return Err(FormatError::syntax(
                        path,
                        w[1].0,
                        format!(
                            "the time column is not uniform: step {d} s here, {dt} s at the start"
                        ),
                    ));
                }
            }
            if let Some(f) = fps {
                // Written so that a NaN rate disagrees too.
                if !(((1.0 / f) / dt - 1.0).abs() <= 0.01) {
                    return Err(FormatError::content(
                        path,
                        format!(
                            "--fps {f} disagrees with the time column ({:.4} frames/s)",
                            1.0 / dt
                        ),
                    ));
                }
            }
            dt
        }
        (false, Some(f)) => 1.0 / f,
        (false, None) => {
            return Err(FormatError::content(
                path,
                "has no time column: give the frame rate with --fps",
            ))
        }
    })
}

/// Reads a generic marker CSV. `fps` is needed when the file has a frame
/// column but no time column; with a time column it must agree with it.
pub fn parse_csv(text: &str, path: &Path, fps: Option<f64>) -> Result<MarkerSet, FormatError> {
    let (cols, lines) = header_and_rows(text, path)?;
    let time_col = cols
        .iter()
        .position(|c| ["time", "time_s", "t"].contains(&c.to_ascii_lowercase().as_str()));
    let (names, triples) = marker_columns(&cols, path)?;
    let mut data = Vec::new();
    let mut times = Vec::new();
    for (i, line) in lines {
        let n = i + 1;
        let cells = row_cells(line, n, cols.len(), path)?;
        if let Some(tc) = time_col {
            let t = cell(path, n, &cols[tc], cells[tc])?;
            if t.is_nan() {
                return Err(FormatError::syntax(
                    path,
                    n,
                    format!("column `{}`: the time is missing", cols[tc]),
                ));
            }
            times.push((n, t));
        }
        for t in &triples {
            let v: Vec<f64> = t
                .iter()
                .map(|&c| cell(path, n, &cols[c], cells[c]))
                .collect::<Result<_, _>>()?;
            let p = DVec3::new(v[0], v[1], v[2]);
            data.push(if p.is_finite() { p } else { DVec3::NAN });
        }
    }
    let rows = data.len() / triples.len().max(1);
    if rows == 0 {
        return Err(FormatError::content(
            path,
            "has a header but no rows of marker positions",
        ));
    }
    let dt = frame_interval(&times, fps, path)?;
    if rows < 3 {
        return Err(FormatError::content(
            path,
            format!("has {rows} row(s) of marker positions; at least 3 frames are needed for velocities"),
        ));
    }
    MarkerSet::new(names, dt, data).map_err(|e| FormatError::content(path, e.to_string()))
}

/// Reads a DLTdv / Argus `xyzpts` file; `names` names `pt1`, `pt2`, ...
/// (missing names stay `pt<i>`).
pub fn parse_dltdv(
    text: &str,
    path: &Path,
    names: &[String],
    fps: f64,
) -> Result<MarkerSet, FormatError> {
    let (cols, lines) = header_and_rows(text, path)?;
    if cols.len() % 3 != 0 || cols.is_empty() {
        return Err(FormatError::syntax(
            path,
            1,
            format!(
                "{} columns; DLTdv files have three per point (pt1_X, pt1_Y, pt1_Z, ...)",
                cols.len()
            ),
        ));
    }
    let points = cols.len() / 3;
    for p in 0..points {
        for (j, axis) in ["X", "Y", "Z"].iter().enumerate() {
            let want = format!("pt{}_{axis}", p + 1);
            if !cols[3 * p + j].eq_ignore_ascii_case(&want) {
                return Err(FormatError::syntax(
                    path,
                    1,
                    format!(
                        "column {} is `{}`, expected `{want}`",
                        3 * p + j + 1,
                        cols[3 * p + j]
                    ),
                ));
            }
        }
    }
    if names.len() > points {
        return Err(FormatError::content(
            path,
            format!("{} names given for {points} points", names.len()),
        ));
    }
    let names: Vec<String> = (0..points)
        .map(|p| {
            names
                .get(p)
                .cloned()
                .unwrap_or_else(|| format!("pt{}", p + 1))
        })
        .collect();
    let mut data = Vec::new();
    for (i, line) in lines {
        let cells = row_cells(line, i + 1, cols.len(), path)?;
        for p in 0..points {
            let v: Vec<f64> = (0..3)
                .map(|j| cell(path, i + 1, &cols[3 * p + j], cells[3 * p + j]))
                .collect::<Result<_, _>>()?;
            let q = DVec3::new(v[0], v[1], v[2]);
            data.push(if q.is_finite() { q } else { DVec3::NAN });
        }
    }
    if !(fps.is_finite() && fps > 0.0) {
        return Err(FormatError::content(
            path,
            "DLTdv files carry no time: give the frame rate with --fps",
        ));
    }
    MarkerSet::new(names, 1.0 / fps, data).map_err(|e| FormatError::content(path, e.to_string()))
}

#[cfg(feature = "c3d")]
/// Refuses a C3D file whose header claims more frames of points than the
/// file could hold. c3dio sizes its grid of points from the header's point
/// count and frame range (words 2, 4 and 5) before it reads any data, and an
/// allocation that fails ends the process, where no guard can catch it.
/// Every point of every frame takes at least 8 bytes of data (four 16-bit
/// integers), so a header that needs more than the file's length is
/// damaged. The header's byte order is the processor's, named later in the
/// file; the smaller of the two readings is checked, so that no whole file
/// is refused for it.
fn check_c3d_size(path: &Path, len: u64) -> Result<(), FormatError> {
    use std::io::Read;
    let mut head = [0u8; 10];
    let (file, _) = crate::input_file::open(path, crate::input_file::Kind::C3d)?;
    if file.take(10).read_exact(&mut head).is_err() {
        return Ok(()); // Too short to hold a header: c3dio says so.
    }
    let need = |word: fn([u8; 2]) -> u16| {
        let points = u64::from(word([head[2], head[3]]));
        let (first, last) = (word([head[6], head[7]]), word([head[8], head[9]]));
        // The frame count as c3dio computes it (16-bit, wrapping).
        let frames = u64::from(last.wrapping_sub(first).wrapping_add(1));
        (points * frames * 8, points, frames)
    };
    let (le, be) = (need(u16::from_le_bytes), need(u16::from_be_bytes));
    let (bytes, points, frames) = if le.0 <= be.0 { le } else { be };
    if bytes > len {
        return Err(FormatError::content(
            path,
            format!(
                "the C3D header claims {frames} frames of {points} points, which need at least {bytes} bytes of data, and the file has {len}: it is damaged"
            ),
        ));
    }
    Ok(())
}

/// Reads a C3D file's points: without the `c3d` feature, an error saying
/// this build reads no C3D.
#[cfg(not(feature = "c3d"))]
pub fn read_c3d(path: &Path) -> Result<MarkerSet, FormatError> {
    Err(FormatError::content(
        path,
        "this build of wingbeat reads no C3D files (its `c3d` feature is off)",
    ))
}

/// A C3D reader's error in words: its `Display` prints the debug form
/// (`C3dParseError: MissingGroup("POINT")`), which reads here as "missing
/// group POINT".
#[cfg(feature = "c3d")]
fn c3d_words(e: &c3dio::C3dParseError) -> String {
    if let c3dio::C3dParseError::ReadError(io) = e {
        return crate::io_words(io);
    }
    let debug = format!("{e:?}");
    let (name, payload) = match debug.find('(') {
        Some(i) => (&debug[..i], debug[i + 1..].trim_end_matches(')')),
        None => (debug.as_str(), ""),
    };
    let mut words = String::new();
    for (i, c) in name.chars().enumerate() {
        if c.is_ascii_uppercase() && i > 0 {
            words.push(' ');
        }
        words.push(c.to_ascii_lowercase());
    }
    let payload = payload.replace('"', "");
    if payload.is_empty() {
        words
    } else {
        format!("{words} ({payload})")
    }
}

/// Reads a C3D file's points (a negative residual marks an untracked sample).
#[cfg(feature = "c3d")]
pub fn read_c3d(path: &Path) -> Result<MarkerSet, FormatError> {
    let len = crate::input_file::check(path, crate::input_file::Kind::C3d)?;
    check_c3d_size(path, len)?;
    // c3dio indexes some of a file's fields without checking them. (Its
    // `from_bytes` refuses files that `load_path` reads.)
    let c3d = crate::guard::guarded(
        path,
        "not a readable C3D file (the C3D reader failed on it)",
        || {
            c3dio::C3d::load_path(path.to_path_buf()).map_err(|e| {
                FormatError::content(path, format!("not a readable C3D file: {}", c3d_words(&e)))
            })
        },
    )?;
    let pts = &c3d.points;
    let (frames, markers) = pts.points.size();
    if markers == 0 || frames == 0 {
        return Err(FormatError::content(path, "has no marker points"));
    }
    let names: Vec<String> = (0..markers)
        .map(|m| {
            pts.labels
                .get(m)
                .map(|s| s.trim().to_string())
                .unwrap_or_else(|| format!("point{}", m + 1))
        })
        .collect();
    let mut data = Vec::with_capacity(frames * markers);
    for k in 0..frames {
        for m in 0..markers {
            let p = pts.points[(k, m)];
            let q = DVec3::new(
                f64::from(p.point[0]),
                f64::from(p.point[1]),
                f64::from(p.point[2]),
            );
            data.push(if p.residual < 0.0 || !q.is_finite() {
                DVec3::NAN
            } else {
                q
            });
        }
    }
    let fps = f64::from(pts.frame_rate);
    if !(fps > 0.0) {
        return Err(FormatError::content(
            path,
            "the C3D header gives no frame rate",
        ));
    }
    MarkerSet::new(names, 1.0 / fps, data).map_err(|e| FormatError::content(path, e.to_string()))
}

/// Whether the file at `path` is read as C3D: `format` says so, or, not
/// given, the file's name does.
#[must_use]
pub fn is_c3d(path: &Path, format: Option<MarkerFormat>) -> bool {
    format.unwrap_or_else(|| detect(path, "")) == MarkerFormat::C3d
}

/// Reads a marker file of any of the three formats.
pub fn read(
    path: &Path,
    format: Option<MarkerFormat>,
    names: &[String],
    fps: Option<f64>,
) -> Result<MarkerSet, FormatError> {
    if is_c3d(path, format) {
        return read_c3d(path);
    }
    let text = crate::input_file::read_text(path, crate::input_file::Kind::Markers)?;
    match format.unwrap_or_else(|| detect(path, &text)) {
        MarkerFormat::Csv => parse_csv(&text, path, fps),
        MarkerFormat::Dltdv => parse_dltdv(
            &text,
            path,
            names,
            fps.ok_or_else(|| {
                FormatError::content(
                    path,
                    "DLTdv files carry no time: give the frame rate with --fps",
                )
            })?,
        ),
        MarkerFormat::C3d => read_c3d(path),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn generic_csv_reads_names_gaps_and_time() {
        let text = "Frame,Time,A_x,A_y,A_z,B_x,B_y,B_z,Label\n1,0,1,2,3,NaN,NaN,NaN,x\n2,0.005,1,2,4,5,6,7,y\n3,0.01,,2,5,5,6,8,z\n";
        let s = parse_csv(text, Path::new("m.csv"), None).unwrap();
        assert_eq!(s.names, vec!["A", "B"]);
        assert!((s.dt - 0.005).abs() < 1e-15);
        assert_eq!(s.get(0, 0), Some(DVec3::new(1.0, 2.0, 3.0)));
        assert_eq!(s.get(0, 1), None);
        assert_eq!(s.get(2, 0), None, "an empty cell is untracked");
    }

    #[test]
    fn csv_errors_name_line_and_column() {
        let p = Path::new("m.csv");
        // A rate that is not a number disagrees with the time column.
        let e = parse_csv(
            "Time,A_x,A_y,A_z\n0,1,2,3\n0.005,1,2,3\n",
            p,
            Some(f64::NAN),
        )
        .unwrap_err();
        assert!(
            e.to_string().contains("disagrees with the time column"),
            "{e}"
        );
        // A header and no rows; one row; a row with a field too many.
        let e = parse_csv("Time,A_x,A_y,A_z\n", p, None).unwrap_err();
        assert_eq!(
            e.to_string(),
            "m.csv: has a header but no rows of marker positions"
        );
        let e = parse_csv("Time,A_x,A_y,A_z\n0,1,2,3\n", p, Some(200.0)).unwrap_err();
        assert!(
            e.to_string()
                .contains("has 1 row(s) of marker positions; at least 3"),
            "{e}"
        );
        let e = parse_csv("Time,A_x,A_y,A_z\n0,1,2,3\n0.005,1,2,3,4\n", p, None).unwrap_err();
        assert_eq!(e.to_string(), "m.csv:3: 5 fields, the header has 4");
        let e = parse_csv("Time,A_x,A_y\n0,1,2\n", p, None).unwrap_err();
        assert!(e.to_string().contains("lacks its _y or _z"), "{e}");
        let e = parse_csv("Time,A_x,A_y,A_z\n0,1,2,3\n0.005,1,zz,3\n", p, None).unwrap_err();
        assert_eq!(e.to_string(), "m.csv:3: column `A_y`: `zz` is not a number");
        let e = parse_csv(
            "Time,A_x,A_y,A_z\n0,1,2,3\n0.005,1,2,3\n0.02,1,2,3\n",
            p,
            None,
        )
        .unwrap_err();
        assert!(
            e.to_string()
                .starts_with("m.csv:4: the time column is not uniform"),
            "{e}"
        );
        let e = parse_csv("Frame,A_x,A_y,A_z\n1,1,2,3\n", p, None).unwrap_err();
        assert!(e.to_string().contains("--fps"), "{e}");
        let e = parse_csv("Time,A_x,A_y,A_z\n0,1,2,3\n0.005,1,2,3\n", p, Some(100.0)).unwrap_err();
        assert!(e.to_string().contains("disagrees"), "{e}");
    }

    #[test]
    fn dltdv_reads_points_with_given_names() {
        let text = "pt1_X,pt1_Y,pt1_Z,pt2_X,pt2_Y,pt2_Z\n1,2,3,NaN,NaN,NaN\n1,2,3,4,5,6\n";
        let s = parse_dltdv(text, Path::new("xyzpts.csv"), &["wrist".into()], 500.0).unwrap();
        assert_eq!(s.names, vec!["wrist", "pt2"]);
        assert_eq!(s.get(1, 1), Some(DVec3::new(4.0, 5.0, 6.0)));
        assert!(s.get(0, 1).is_none());
        let e =
            parse_dltdv("pt1_X,pt1_Y,pt2_Z\n1,2,3\n", Path::new("x.csv"), &[], 500.0).unwrap_err();
        assert!(e.to_string().contains("expected `pt1_Z`"), "{e}");
        assert_eq!(detect(Path::new("a.csv"), text), MarkerFormat::Dltdv);
    }

    #[cfg(feature = "c3d")]
    #[test]
    fn c3d_errors_read_as_words() {
        use c3dio::C3dParseError as E;
        assert_eq!(
            c3d_words(&E::MissingGroup("POINT".into())),
            "missing group (POINT)"
        );
        assert_eq!(
            c3d_words(&E::InvalidParameterStartBlock),
            "invalid parameter start block"
        );
        let io = E::ReadError(std::io::Error::from(std::io::ErrorKind::UnexpectedEof));
        assert_eq!(c3d_words(&io), "the file ends too soon");
    }
}
