//! Wavefront OBJ: one frame of a wing.
//!
//! Read: `v x y z [w]` vertices, `f` polygons of any size (indices `i`,
//! `i/t`, `i//n`, `i/t/n`, negative indices relative to the end), `g` and
//! `o` lines (each starts a face group of that name), `#` comments. Other
//! statements (`vn`, `vt`, `s`, `usemtl`, `mtllib`, ...) are ignored.
//!
//! Written by hand rather than with a general OBJ crate so that every error
//! names its line, polygons keep their size, and one vertex array is shared
//! by all groups (which makes the topology comparable frame to frame).

use std::fmt::Write as _;
use std::path::Path;

use glam::DVec3;

use crate::error::FormatError;

/// One OBJ file's content.
#[derive(Debug, Clone, PartialEq)]
pub struct ObjFrame {
    /// Vertex positions, in the file's units and axes.
    pub vertices: Vec<DVec3>,
    /// Polygons as 0-based vertex indices.
    pub faces: Vec<Vec<u32>>,
    /// Face groups `(name, face indices)` in order of first appearance.
    pub groups: Vec<(String, Vec<u32>)>,
}

/// Parses OBJ text; `path` is only used in error messages.
pub fn parse(text: &str, path: &Path) -> Result<ObjFrame, FormatError> {
    let mut vertices = Vec::new();
    let mut faces: Vec<Vec<u32>> = Vec::new();
    let mut groups: Vec<(String, Vec<u32>)> = Vec::new();
    let mut current: Option<usize> = None;
    for (i, raw) in text.lines().enumerate() {
        let line_no = i + 1;
        let line = raw.split('#').next().unwrap_or("").trim();
        let mut it = line.split_ascii_whitespace();
        let Some(tag) = it.next() else { continue };
        match tag {
            "v" => {
                let mut c = [0.0f64; 3];
                for (j, slot) in c.iter_mut().enumerate() {
                    let tok = it.next().ok_or_else(|| {
                        FormatError::syntax(
                            path,
                            line_no,
                            format!("vertex needs 3 coordinates, found {j}"),
                        )
                    })?;
                    let x: f64 = tok.parse().map_err(|_| {
                        FormatError::syntax(
                            path,
                            line_no,
                            format!("vertex coordinate `{tok}` is not a number"),
                        )
                    })?;
                    if !x.is_finite() {
                        return Err(FormatError::syntax(
                            path,
                            line_no,
                            format!("vertex coordinate `{tok}` is not finite"),
                        ));
                    }
                    *slot = x;
                }
                vertices.push(DVec3::from_array(c));
            }
            "f" => {
                let mut poly = Vec::new();
                for tok in it {
                    let idx = tok.split('/').next().unwrap_or("");
                    let k: i64 = idx.parse().map_err(|_| {
                        FormatError::syntax(
                            path,
                            line_no,
                            format!("face index `{tok}` is not an integer"),
                        )
                    })?;
                    let n = vertices.len() as i64;
                    let zero_based = if k > 0 { k - 1 } else { n + k };
                    if k == 0 || zero_based < 0 || zero_based >= n {
                        return Err(FormatError::syntax(
                            path,
                            line_no,
                            format!("face index {k} refers to no vertex ({n} defined so far)"),
                        ));
                    }
                    poly.push(zero_based as u32);
                }
                if poly.len() < 3 {
                    return Err(FormatError::syntax(
                        path,
                        line_no,
                        format!("a face needs at least 3 vertices, found {}", poly.len()),
                    ));
                }
                let gi = match current {
                    Some(g) => g,
                    None => {
                        groups.push(("default".into(), Vec::new()));
                        current = Some(groups.len() - 1);
                        groups.len() - 1
                    }
                };
                groups[gi].1.push(faces.len() as u32);
                faces.push(poly);
            }
            "g" | "o" => {
                let name: Vec<&str> = it.collect();
                let name = if name.is_empty() {
                    "default".to_string()
                } else {
                    name.join(" ")
                };
                current = Some(match groups.iter().position(|(n, _)| *n == name) {
                    Some(g) => g,
                    None => {
                        groups.push((name, Vec::new()));
                        groups.len() - 1
                    }
                });
            }
            _ => {}
        }
    }
    if faces.is_empty() {
        return Err(FormatError::content(
            path,
            "no faces (`f` lines) in the file",
        ));
    }
    groups.retain(|(_, f)| !f.is_empty());
    Ok(ObjFrame {
        vertices,
        faces,
        groups,
    })
}

/// Reads and parses one OBJ file.
pub fn read(path: &Path) -> Result<ObjFrame, FormatError> {
    let text = std::fs::read_to_string(path).map_err(|e| FormatError::io(path, e))?;
    parse(&text, path)
}

/// OBJ text for one frame: vertices, then each group's faces under a `g` line.
#[must_use]
pub fn to_string(vertices: &[DVec3], faces: &[&[u32]], groups: &[(&str, &[u32])]) -> String {
    let mut s = String::with_capacity(vertices.len() * 40 + faces.len() * 24);
    s.push_str("# written by wingbeat\n");
    for v in vertices {
        let _ = writeln!(s, "v {:.17e} {:.17e} {:.17e}", v.x, v.y, v.z);
    }
    for (name, members) in groups {
        let _ = writeln!(s, "g {name}");
        for &f in *members {
            s.push('f');
            for &i in faces[f as usize] {
                let _ = write!(s, " {}", i + 1);
            }
            s.push('\n');
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_groups_polygons_and_index_forms() {
        let text = "# test\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0\no plate\nf 1/1/1 2/2/2 3//3 4\ng tip\nf -4 5 -3\n";
        let o = parse(text, Path::new("t.obj")).unwrap();
        assert_eq!(o.vertices.len(), 5);
        assert_eq!(o.faces, vec![vec![0, 1, 2, 3], vec![1, 4, 2]]);
        assert_eq!(
            o.groups,
            vec![("plate".into(), vec![0]), ("tip".into(), vec![1])]
        );
    }

    #[test]
    fn errors_name_the_line() {
        let e = parse("v 0 0 0\nv 1 0 x\n", Path::new("w.obj")).unwrap_err();
        assert_eq!(
            e.to_string(),
            "w.obj:2: vertex coordinate `x` is not a number"
        );
        let e = parse("v 0 0 0\nv 1 0 0\nf 1 2 3\n", Path::new("w.obj")).unwrap_err();
        assert!(
            e.to_string()
                .starts_with("w.obj:3: face index 3 refers to no vertex"),
            "{e}"
        );
        let e = parse("v 0 0 0\nv 1 0 nan\n", Path::new("w.obj")).unwrap_err();
        assert!(e.to_string().contains("not finite"));
        let e = parse("v 0 0 0\n", Path::new("w.obj")).unwrap_err();
        assert!(e.to_string().contains("no faces"));
        let e = parse("v 0 0\n", Path::new("w.obj")).unwrap_err();
        assert!(e.to_string().contains("needs 3 coordinates"));
    }

    #[test]
    fn written_text_reads_back_exactly() {
        let v = vec![
            DVec3::new(0.1, 0.2, 0.3),
            DVec3::new(1.0 / 3.0, 0.0, -2.5),
            DVec3::new(0.0, 1e-9, 7.0),
        ];
        let faces: Vec<&[u32]> = vec![&[0, 1, 2]];
        let text = to_string(&v, &faces, &[("wing", &[0])]);
        let o = parse(&text, Path::new("x")).unwrap();
        assert_eq!(o.vertices, v);
        assert_eq!(o.faces, vec![vec![0, 1, 2]]);
    }
}
