//! A wing animation stored as one OBJ file per frame: a directory of `.obj`
//! files, or a glob pattern, in natural order (`wing_2.obj` before
//! `wing_10.obj`). Read whole ([`read_obj_sequence`]), or left in its
//! files and read a frame at a time as the solver asks for them
//! ([`open_obj_sequence`]).

use std::borrow::Cow;
use std::cmp::Ordering;
use std::path::{Path, PathBuf};

use glam::DVec3;
use rayon::prelude::*;
use wingbeat_core::{AnimatedMesh, AxisMap, FrameSource, Timing, Topology};

use crate::cache::FrameFailure;
use crate::error::FormatError;
use crate::obj;

/// Options for turning files into an analysis-ready mesh.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoadOptions {
    /// Metres per file unit (1 for m, 0.001 for mm, 0.01 for cm).
    pub scale: f64,
    /// Reverse every polygon's winding (when the file's normals point ventrally).
    pub flip_normals: bool,
    /// Which file axes become x forward, y up, z side. The winding is kept
    /// as it is; if the normals end up ventral the analysis warns, and
    /// `flip_normals` mends it.
    pub axes: wingbeat_core::AxisMap,
    /// The time base.
    pub timing: Timing,
    /// Accept frame numbers with holes (`wing_0019.obj`, `wing_0021.obj`):
    /// the frames there are are taken as consecutive. Off, a hole is an
    /// error naming the missing file.
    pub allow_gaps: bool,
}

/// Compares two strings in natural order: digit runs by value.
#[must_use]
pub fn natural_cmp(a: &str, b: &str) -> Ordering {
    let (mut x, mut y) = (a.as_bytes(), b.as_bytes());
    loop {
        match (x.first(), y.first()) {
            (None, None) => return a.cmp(b),
            (None, _) => return Ordering::Less,
            (_, None) => return Ordering::Greater,
            (Some(c), Some(d)) if c.is_ascii_digit() && d.is_ascii_digit() => {
                let nx = x.iter().take_while(|c| c.is_ascii_digit()).count();
                let ny = y.iter().take_while(|c| c.is_ascii_digit()).count();
                let (dx, dy) = (&x[..nx], &y[..ny]);
                let tx = dx
                    .iter()
                    .position(|&c| c != b'0')
                    .map_or(&dx[nx..], |i| &dx[i..]);
                let ty = dy
                    .iter()
                    .position(|&c| c != b'0')
                    .map_or(&dy[ny..], |i| &dy[i..]);
                let o = tx.len().cmp(&ty.len()).then_with(|| tx.cmp(ty));
                if o != Ordering::Equal {
                    return o;
                }
                x = &x[nx..];
                y = &y[ny..];
            }
            (Some(c), Some(d)) => {
                if c != d {
                    return c.cmp(d);
                }
                x = &x[1..];
                y = &y[1..];
            }
        }
    }
}

/// The frame files of `input`: the `.obj` files in a directory, or the
/// files matching a glob pattern, in natural order.
///
/// Every entry named like a frame counts: one that is not a regular file
/// (a FIFO, a device, a link to nothing) is an error naming it, not a
/// frame quietly left out.
pub fn frame_files(input: &Path) -> Result<Vec<PathBuf>, FormatError> {
    let mut files: Vec<PathBuf> = if input.is_dir() {
        std::fs::read_dir(input)
            .map_err(|e| FormatError::io(input, e))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| !p.is_dir() && p.extension().is_some_and(|x| x.eq_ignore_ascii_case("obj")))
            .collect()
    } else {
        let pattern = input.to_string_lossy();
        if !pattern.contains(['*', '?', '[']) {
            if input.exists() {
                return Err(FormatError::content(
                    input,
                    "is a single file; an animation needs a directory of OBJ frames or a pattern such as 'frames/wing_*.obj'",
                ));
            }
            return Err(FormatError::content(input, "no such directory or file"));
        }
        glob::glob(&pattern)
            .map_err(|e| FormatError::content(input, format!("bad pattern: {e}")))?
            .filter_map(Result::ok)
            .filter(|p| !p.is_dir())
            .collect()
    };
    files.sort_by(|a, b| natural_cmp(&a.to_string_lossy(), &b.to_string_lossy()));
    if files.is_empty() {
        return Err(FormatError::content(input, "contains no .obj frames"));
    }
    for f in &files {
        crate::input_file::check(f, crate::input_file::Kind::Obj)?;
    }
    Ok(files)
}

/// A frame file's name split around its frame number (the last run of
/// digits): prefix, digits, suffix.
fn numbered(p: &Path) -> Option<(String, String, String)> {
    let name = p.file_name()?.to_string_lossy().into_owned();
    let end = name.rfind(|c: char| c.is_ascii_digit())? + 1;
    let start = name[..end]
        .rfind(|c: char| !c.is_ascii_digit())
        .map_or(0, |i| i + 1);
    Some((
        name[..start].to_string(),
        name[start..end].to_string(),
        name[end..].to_string(),
    ))
}

/// A run of missing frame numbers, `first..=last`, and the file name the
/// first would have had.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Gap {
    /// The first missing frame number.
    pub first: u64,
    /// The last missing frame number.
    pub last: u64,
    /// The file the first missing frame would be.
    pub file: PathBuf,
}

impl Gap {
    /// How many frames are missing.
    #[must_use]
    pub fn len(&self) -> u64 {
        self.last - self.first + 1
    }

    /// Never: a gap holds a frame at least.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        false
    }
}

/// The holes in the frame numbers of `files` (in frame order), when all of
/// them are numbered alike (one folder, one prefix, one suffix); a number
/// given twice is an error.
pub fn missing_frames(files: &[PathBuf]) -> Result<Vec<Gap>, FormatError> {
    let parts: Option<Vec<_>> = files.iter().map(|f| numbered(f)).collect();
    let Some(parts) = parts else {
        return Ok(Vec::new());
    };
    let alike = parts
        .windows(2)
        .zip(files.windows(2))
        .all(|(p, f)| p[0].0 == p[1].0 && p[0].2 == p[1].2 && f[0].parent() == f[1].parent());
    if !alike {
        return Ok(Vec::new());
    }
    let mut gaps = Vec::new();
    for (k, pair) in parts.windows(2).enumerate() {
        let (Ok(a), Ok(b)) = (pair[0].1.parse::<u64>(), pair[1].1.parse::<u64>()) else {
            return Ok(Vec::new());
        };
        if b == a {
            return Err(FormatError::content(
                &files[k + 1],
                format!(
                    "is frame {b}, and so is {}: give each frame one file",
                    files[k].display()
                ),
            ));
        }
        if b < a {
            // Not in frame order: nothing to say about holes.
            return Ok(Vec::new());
        }
        if b - a > 1 {
            let width = pair[0].1.len();
            let name = format!("{}{:0width$}{}", pair[0].0, a + 1, pair[0].2);
            gaps.push(Gap {
                first: a + 1,
                last: b - 1,
                file: files[k].with_file_name(name),
            });
        }
    }
    Ok(gaps)
}

/// The gaps in words: "wing_0020.obj (frame 20), frames 31 to 33".
#[must_use]
pub fn describe_gaps(gaps: &[Gap]) -> String {
    let mut parts: Vec<String> = gaps
        .iter()
        .take(4)
        .map(|g| {
            if g.len() == 1 {
                format!("{} (frame {})", g.file.display(), g.first)
            } else {
                format!(
                    "{} and what follows it (frames {} to {})",
                    g.file.display(),
                    g.first,
                    g.last
                )
            }
        })
        .collect();
    if gaps.len() > 4 {
        parts.push(format!("and {} more gaps", gaps.len() - 4));
    }
    parts.join(", ")
}

/// The error for a sequence with holes.
fn gaps_error(input: &Path, files: &[PathBuf], gaps: &[Gap]) -> FormatError {
    let n: u64 = gaps.iter().map(Gap::len).sum();
    FormatError::content(
        input,
        format!(
            "{n} frame(s) missing from the numbering: {}; restore them, or pass --allow-frame-gaps to analyse the {} frames there are as consecutive frames (the summary then says which are missing)",
            describe_gaps(gaps),
            files.len()
        ),
    )
}

/// Reads an OBJ sequence into an animated mesh. The first file fixes the
/// topology; every other file must have the same vertex count and the same
/// polygons, or the error names it.
pub fn read_obj_sequence(input: &Path, options: &LoadOptions) -> Result<AnimatedMesh, FormatError> {
    let (topology, frames) = open_obj_sequence(input, options)?;
    frames.load(topology, options.timing)
}

/// Opens an OBJ sequence: reads its first file, which fixes the polygons
/// and groups (reversed with `flip_normals`), and finds the others, whose
/// frames [`ObjFrames`] reads when asked.
pub fn open_obj_sequence(
    input: &Path,
    options: &LoadOptions,
) -> Result<(Topology, ObjFrames), FormatError> {
    let files = frame_files(input)?;
    let missing = missing_frames(&files)?;
    if !missing.is_empty() && !options.allow_gaps {
        return Err(gaps_error(input, &files, &missing));
    }
    if files.len() < 3 {
        return Err(FormatError::content(
            input,
            format!(
                "has {} frame(s); at least 3 are needed for velocities and accelerations",
                files.len()
            ),
        ));
    }
    if !(options.scale.is_finite() && options.scale > 0.0) {
        return Err(FormatError::content(
            input,
            format!("unit scale must be positive, got {:?}", options.scale),
        ));
    }
    let first = obj::read(&files[0])?;
    let topology = Topology::with_groups(first.vertices.len(), &first.faces, first.groups.clone())
        .map_err(|e| FormatError::core(&files[0], e))?;
    let topology = if options.flip_normals {
        topology.flipped()
    } else {
        topology
    };
    let frames = ObjFrames {
        input: input.to_path_buf(),
        files,
        first,
        scale: options.scale,
        axes: options.axes,
        failure: FrameFailure::default(),
        gaps: missing,
    };
    Ok((topology, frames))
}

/// An open OBJ sequence: its files in frame order, the first file's
/// content, and how its vertices become positions (m, wingbeat's axes).
/// Loaded whole ([`ObjFrames::load`]), or read one file at a time as the
/// solver asks for a frame (it is a [`FrameSource`]), so that a sequence
/// whose positions would not fit in memory can be analysed.
#[derive(Debug)]
pub struct ObjFrames {
    /// The directory or pattern the files were found by.
    input: PathBuf,
    files: Vec<PathBuf>,
    first: obj::ObjFrame,
    /// Metres per file unit.
    scale: f64,
    axes: AxisMap,
    /// The frame that could not be read, and why.
    failure: FrameFailure,
    /// Holes in the files' frame numbers (accepted with `allow_gaps`).
    gaps: Vec<Gap>,
}

impl ObjFrames {
    /// The holes in the files' frame numbers, in order (empty unless
    /// [`LoadOptions::allow_gaps`] let them through).
    #[must_use]
    pub fn gaps(&self) -> &[Gap] {
        &self.gaps
    }

    /// Bytes that every frame's positions would take in memory (24 per
    /// vertex and frame).
    #[must_use]
    pub fn held_bytes(&self) -> u128 {
        self.first.vertices.len() as u128 * self.files.len() as u128 * 24
    }

    /// Every frame in memory, with `topology` and `timing`. The files after
    /// the first are read in parallel; of several bad ones, the first in
    /// frame order is reported. Refused before reading when the positions
    /// would not fit in the memory available.
    pub fn load(&self, topology: Topology, timing: Timing) -> Result<AnimatedMesh, FormatError> {
        crate::memory::positions_fit(self.first.vertices.len(), self.files.len())
            .map_err(|e| FormatError::content(&self.input, e))?;
        let positions: Vec<Result<Vec<DVec3>, FormatError>> = (0..self.files.len())
            .into_par_iter()
            .map(|k| self.positions(k))
            .collect();
        let positions = positions.into_iter().collect::<Result<Vec<_>, _>>()?;
        AnimatedMesh::new(topology, positions, timing)
            .map_err(|e| FormatError::core(&self.input, e))
    }

    /// The lowest-numbered frame that [`FrameSource::frame`] could not
    /// read (its positions were given as NaN, which the solver refuses),
    /// taken: check this before reporting the solver's error.
    pub fn take_failure(&self) -> Option<FormatError> {
        self.failure.take()
    }

    /// Frame `k`'s positions (m, wingbeat's axes), checked against the
    /// first frame's vertex count and polygons.
    fn positions(&self, k: usize) -> Result<Vec<DVec3>, FormatError> {
        let (first, first_path) = (&self.first, &self.files[0]);
        let vertices = if k == 0 {
            first.vertices.clone()
        } else {
            let path = &self.files[k];
            match obj::read_matching(path, first)? {
                Some(v) => v,
                // Polygons unlike the first frame's: read again, whole, to say how.
                None => like_first(obj::read(path)?, path, first, first_path)?,
            }
        };
        if vertices.len() != first.vertices.len() {
            let path = &self.files[k];
            return Err(unlike_vertices(path, vertices.len(), first, first_path));
        }
        let (s, axes) = (self.scale, self.axes);
        Ok(vertices.into_iter().map(|p| axes.apply(p * s)).collect())
    }
}

impl FrameSource for ObjFrames {
    fn frame_count(&self) -> usize {
        self.files.len()
    }

    fn frame(&self, k: usize) -> Cow<'_, [DVec3]> {
        let mut out = Vec::new();
        self.frame_into(k, &mut out);
        Cow::Owned(out)
    }

    fn frame_into(&self, k: usize, out: &mut Vec<DVec3>) -> bool {
        match self.positions(k) {
            Ok(p) => *out = p,
            Err(e) => {
                self.failure.keep(k, e);
                out.clear();
                out.resize(self.first.vertices.len(), DVec3::NAN);
            }
        }
        true
    }
}

/// The vertices of frame `f` (read from `path`) if it has the first
/// frame's vertex count and polygons, else the error that says how it
/// differs.
fn like_first(
    f: obj::ObjFrame,
    path: &Path,
    first: &obj::ObjFrame,
    first_path: &Path,
) -> Result<Vec<DVec3>, FormatError> {
    if f.vertices.len() != first.vertices.len() {
        return Err(unlike_vertices(path, f.vertices.len(), first, first_path));
    }
    if f.faces != first.faces {
        let i = f
            .faces
            .iter()
            .zip(&first.faces)
            .position(|(a, b)| a != b)
            .unwrap_or(f.faces.len().min(first.faces.len()));
        return Err(FormatError::content(
            path,
            format!(
                "polygon list differs from the first frame {} ({} faces here, {} there; first difference at face {})",
                first_path.display(),
                f.faces.len(),
                first.faces.len(),
                i + 1
            ),
        ));
    }
    Ok(f.vertices)
}

/// The error for a frame (`path`) of `count` vertices where the first
/// frame has another number.
fn unlike_vertices(
    path: &Path,
    count: usize,
    first: &obj::ObjFrame,
    first_path: &Path,
) -> FormatError {
    FormatError::content(
        path,
        format!(
            "has {count} vertices, but the first frame {} has {}; every frame needs the same topology",
            first_path.display(),
            first.vertices.len()
        ),
    )
}

/// Writes an animated mesh as an OBJ sequence `dir/{stem}_{k:04}.obj`, in
/// metres. Returns the files written.
pub fn write_obj_sequence(
    mesh: &AnimatedMesh,
    dir: &Path,
    stem: &str,
) -> Result<Vec<PathBuf>, FormatError> {
    std::fs::create_dir_all(dir).map_err(|e| FormatError::io(dir, e))?;
    let topo = &mesh.topology;
    let faces: Vec<&[u32]> = topo.faces().collect();
    let groups: Vec<(&str, &[u32])> = topo
        .groups()
        .iter()
        .map(|g| (g.name.as_str(), g.faces.as_slice()))
        .collect();
    (0..mesh.frame_count())
        .into_par_iter()
        .map(|k| {
            let path = dir.join(format!("{stem}_{k:04}.obj"));
            std::fs::write(&path, obj::to_string(mesh.positions(k), &faces, &groups))
                .map_err(|e| FormatError::io(&path, e))?;
            Ok(path)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn natural_order_sorts_numbers_by_value() {
        let mut v = vec!["w10.obj", "w2.obj", "w1.obj", "w002b.obj", "w02a.obj"];
        v.sort_by(|a, b| natural_cmp(a, b));
        assert_eq!(
            v,
            vec!["w1.obj", "w2.obj", "w02a.obj", "w002b.obj", "w10.obj"]
        );
    }

    fn names(v: &[&str]) -> Vec<PathBuf> {
        v.iter().map(|n| Path::new("f").join(n)).collect()
    }

    #[test]
    fn holes_are_found_only_in_a_numbering_shared_by_every_file() {
        let gaps = missing_frames(&names(&["w_008.obj", "w_009.obj", "w_012.obj"])).unwrap();
        assert_eq!(
            gaps,
            [Gap {
                first: 10,
                last: 11,
                file: Path::new("f").join("w_010.obj")
            }]
        );
        assert_eq!(gaps[0].len(), 2);
        // No holes: consecutive, unnumbered, or unlike names.
        assert!(missing_frames(&names(&["a1.obj", "a2.obj", "a3.obj"]))
            .unwrap()
            .is_empty());
        assert!(missing_frames(&names(&["up.obj", "down.obj"]))
            .unwrap()
            .is_empty());
        assert!(missing_frames(&names(&["l1.obj", "r5.obj"]))
            .unwrap()
            .is_empty());
        // Numbers too long for u64, and the largest there is.
        let huge = [
            "w99999999999999999999999.obj",
            "w99999999999999999999999.obj",
        ];
        assert!(missing_frames(&names(&huge)).unwrap().is_empty());
        let max = format!("w{}.obj", u64::MAX);
        let e = missing_frames(&names(&[&max, &max]))
            .unwrap_err()
            .to_string();
        assert!(e.contains("and so is"), "{e}");
    }
}
