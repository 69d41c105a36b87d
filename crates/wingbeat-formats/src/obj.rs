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
    let mut keep = Keep::default();
    let vertices = scan(text, path, 0, &mut keep)?;
    if keep.faces.is_empty() {
        return Err(FormatError::content(
            path,
            "no faces (`f` lines) in the file",
        ));
    }
    let Keep {
        faces, mut groups, ..
    } = keep;
    groups.retain(|(_, f)| !f.is_empty());
    Ok(ObjFrame {
        vertices,
        faces,
        groups,
    })
}

/// Reads and parses one OBJ file.
pub fn read(path: &Path) -> Result<ObjFrame, FormatError> {
    let text = crate::input_file::read_text(path, crate::input_file::Kind::Obj)?;
    parse(&text, path)
}

/// Reads one OBJ file's vertices if its polygons are exactly `reference`'s
/// (the same faces in the same order; groups are not compared), without
/// keeping its polygons: the frames after the first of a sequence.
/// `Ok(None)` if they differ, for [`read`] to describe; an error the file
/// has is the error [`read`] would give.
pub fn read_matching(path: &Path, reference: &ObjFrame) -> Result<Option<Vec<DVec3>>, FormatError> {
    let text = crate::input_file::read_text(path, crate::input_file::Kind::Obj)?;
    let mut m = Match {
        reference: &reference.faces,
        seen: 0,
        unlike: false,
    };
    let vertices = scan(&text, path, reference.vertices.len(), &mut m)?;
    let same = !m.unlike && m.seen == reference.faces.len();
    Ok(same.then_some(vertices))
}

/// What a scan does with the polygons and group lines it meets.
trait Faces {
    /// A polygon (0-based indices, at least three); false stops the scan.
    fn face(&mut self, poly: &[u32]) -> bool;
    /// A `g` or `o` line's name tokens.
    fn group(&mut self, name: std::str::SplitAsciiWhitespace<'_>);
}

/// Keeps the polygons and their groups.
#[derive(Default)]
struct Keep {
    faces: Vec<Vec<u32>>,
    groups: Vec<(String, Vec<u32>)>,
    current: Option<usize>,
}

impl Faces for Keep {
    fn face(&mut self, poly: &[u32]) -> bool {
        let gi = match self.current {
            Some(g) => g,
            None => {
                self.groups.push(("default".into(), Vec::new()));
                self.current = Some(self.groups.len() - 1);
                self.groups.len() - 1
            }
        };
        self.groups[gi].1.push(self.faces.len() as u32);
        self.faces.push(poly.to_vec());
        true
    }
    fn group(&mut self, name: std::str::SplitAsciiWhitespace<'_>) {
        let name: Vec<&str> = name.collect();
        let name = if name.is_empty() {
            "default".to_string()
        } else {
            name.join(" ")
        };
        self.current = Some(match self.groups.iter().position(|(n, _)| *n == name) {
            Some(g) => g,
            None => {
                self.groups.push((name, Vec::new()));
                self.groups.len() - 1
            }
        });
    }
}

/// Compares the polygons with a reference's, in order, and stops at the
/// first that differs.
struct Match<'a> {
    reference: &'a [Vec<u32>],
    seen: usize,
    unlike: bool,
}

impl Faces for Match<'_> {
    fn face(&mut self, poly: &[u32]) -> bool {
        // Element by element: polygons are short, and a call to memcmp
        // for each showed in profiles.
        let same = self
            .reference
            .get(self.seen)
            .is_some_and(|r| r.len() == poly.len() && r.iter().zip(poly).all(|(a, b)| a == b));
        self.seen += 1;
        self.unlike = !same;
        same
    }
    fn group(&mut self, _: std::str::SplitAsciiWhitespace<'_>) {}
}

/// The lines of `text` as [`str::lines`] gives them (split at `\n`, a `\r`
/// before it dropped, no empty line after a final `\n`, a last line without
/// one kept whole), found by the `memchr` crate's vector search, which
/// profiles showed faster than the standard library's.
fn lines(text: &str) -> impl Iterator<Item = &str> {
    let bytes = text.as_bytes();
    let mut start = 0;
    let breaks = memchr::memchr_iter(b'\n', bytes).map(Some).chain(
        // The last line, when the text does not end with a line break.
        (!text.is_empty() && !text.ends_with('\n')).then_some(None),
    );
    breaks.map(move |end| match end {
        Some(end) => {
            let line = &text[start..end];
            start = end + 1;
            line.strip_suffix('\r').unwrap_or(line)
        }
        None => &text[start..],
    })
}

/// The vertices of OBJ text, handing each polygon and group line to
/// `faces` (until it says stop); `hint` vertices are expected.
fn scan(
    text: &str,
    path: &Path,
    hint: usize,
    faces: &mut impl Faces,
) -> Result<Vec<DVec3>, FormatError> {
    // A byte-order mark (some Windows editors write one) is not content.
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut vertices = Vec::with_capacity(hint);
    // One polygon's indices, reused from face to face.
    let mut poly: Vec<u32> = Vec::new();
    // `#` starts a comment. The next one in the text is found ahead, once,
    // rather than looked for in every line.
    let bytes = text.as_bytes();
    let mut hash = memchr::memchr(b'#', bytes);
    for (i, raw) in lines(text).enumerate() {
        let line_no = i + 1;
        let start = raw.as_ptr() as usize - bytes.as_ptr() as usize;
        let end = start + raw.len();
        // `hash` is never before this line: only line breaks lie between
        // the lines, and it moves past each line it cuts.
        let line = match hash {
            Some(h) if h < end => {
                hash = memchr::memchr(b'#', &bytes[end..]).map(|k| k + end);
                // ASCII, so the cut is a char boundary.
                &raw[..h - start]
            }
            _ => raw,
        }
        .trim();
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
                poly.clear();
                for tok in it {
                    // The vertex index, before any `/t` or `/t/n`.
                    let idx = &tok[..tok.bytes().position(|b| b == b'/').unwrap_or(tok.len())];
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
                if !faces.face(&poly) {
                    break;
                }
            }
            "g" | "o" => faces.group(it),
            _ => {}
        }
    }
    Ok(vertices)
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
    fn lines_are_the_standard_librarys() {
        for text in [
            "",
            "\n",
            "a",
            "a\n",
            "a\r\n",
            "a\nb",
            "a\r\nb\r\n",
            "\r\n\r\n",
            "a\rb\n",
            "a\n\nb\r",
            "\r",
            "v 1 2 3\r\nf 1 2 3",
        ] {
            let ours: Vec<&str> = lines(text).collect();
            let std: Vec<&str> = text.lines().collect();
            assert_eq!(ours, std, "{text:?}");
        }
    }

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
    fn a_comment_anywhere_cuts_its_line_there() {
        // A `#` put at each place of a file in turn reads as the file with
        // that line cut at it (and nothing else changed).
        let good = "v 0 0 0\nv 1 0 0 # c\r\nv 1 1 0\ng a#b\nf 1 2 3\n# x\nv 0 1 0\nf 1 3 4\n";
        for i in 0..good.len() {
            let mut t = good.to_string();
            t.replace_range(i..=i, "#");
            let cut: String = t
                .split_inclusive('\n')
                .map(|l| match l.find('#') {
                    Some(h) => format!("{}\n", &l[..h]),
                    None => l.to_string(),
                })
                .collect();
            let (a, b) = (parse(&t, Path::new("t")), parse(&cut, Path::new("t")));
            match (a, b) {
                (Ok(a), Ok(b)) => assert_eq!(a, b, "{t:?}"),
                (Err(a), Err(b)) => assert_eq!(a.to_string(), b.to_string(), "{t:?}"),
                (a, b) => panic!("{t:?}: {a:?} vs {b:?}"),
            }
        }
    }

    #[test]
    fn a_byte_order_mark_is_not_content() {
        let o = parse(
            "\u{feff}v 0 0 0\nv 1 0 0\nv 1 1 0\nf 1 2 3\n",
            Path::new("t.obj"),
        )
        .unwrap();
        assert_eq!(o.vertices.len(), 3);
        assert_eq!(o.faces, vec![vec![0, 1, 2]]);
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

    /// `read_matching` on `text` against the reference `base`.
    fn matching(base: &str, text: &str) -> Result<Option<Vec<DVec3>>, FormatError> {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("w.obj");
        std::fs::write(&path, text).unwrap();
        let reference = parse(base, Path::new("base.obj")).unwrap();
        read_matching(&path, &reference)
    }

    #[test]
    fn a_later_frame_is_read_for_its_vertices_if_its_polygons_match() {
        let base = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\ng a\nf 1 2 3 4\nf 1 3 4\n";
        // Other vertices, comments (whole lines, after numbers, `#` with no
        // space), CRLF endings, other index forms and groups: the same
        // polygons.
        let text = "# frame 7\r\nv 0 0 1 # lifted\r\nv 1 0 1#x\r\nv 1 1 1\r\nv 0 1 1\r\n\
                    o other\r\nf 1/1 2/2/2 3//3 -1 # quad\r\nf 1 3 4\r\n# end\r\n";
        let v = matching(base, text).unwrap().expect("the same polygons");
        assert_eq!(v, parse(text, Path::new("w.obj")).unwrap().vertices);
        assert_eq!(v[0], DVec3::new(0.0, 0.0, 1.0));
        assert_eq!(v[1], DVec3::new(1.0, 0.0, 1.0));
        // A `#` inside a face line cuts it there: a triangle, not the quad.
        assert_eq!(
            matching(base, &text.replace("-1 # quad", "# -1")).unwrap(),
            None
        );
        // Another polygon, one more, one fewer: not the same.
        for other in [
            text.replace("f 1 3 4", "f 1 2 4"),
            format!("{text}f 2 3 4\n"),
            text.replace("f 1 3 4\r\n", ""),
        ] {
            assert_eq!(matching(base, &other).unwrap(), None, "{other}");
        }
        // An error in the file is the one a whole read gives.
        let bad = text.replace("v 1 1 1", "v 1 x 1");
        let e = matching(base, &bad).unwrap_err().to_string();
        assert!(
            e.ends_with("w.obj:4: vertex coordinate `x` is not a number"),
            "{e}"
        );
        assert!(matching(base, "v 0 0 0\n").unwrap().is_none());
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
