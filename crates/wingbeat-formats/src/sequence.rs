//! A wing animation stored as one OBJ file per frame: a directory of `.obj`
//! files, or a glob pattern, in natural order (`wing_2.obj` before
//! `wing_10.obj`).

use std::cmp::Ordering;
use std::path::{Path, PathBuf};

use glam::DVec3;
use rayon::prelude::*;
use wingbeat_core::{AnimatedMesh, Timing, Topology};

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
pub fn frame_files(input: &Path) -> Result<Vec<PathBuf>, FormatError> {
    let mut files: Vec<PathBuf> = if input.is_dir() {
        std::fs::read_dir(input)
            .map_err(|e| FormatError::io(input, e))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.is_file() && p.extension().is_some_and(|x| x.eq_ignore_ascii_case("obj")))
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
            .filter(|p| p.is_file())
            .collect()
    };
    files.sort_by(|a, b| natural_cmp(&a.to_string_lossy(), &b.to_string_lossy()));
    if files.is_empty() {
        return Err(FormatError::content(input, "contains no .obj frames"));
    }
    Ok(files)
}

/// Reads an OBJ sequence into an animated mesh. The first file fixes the
/// topology; every other file must have the same vertex count and the same
/// polygons, or the error names it.
pub fn read_obj_sequence(input: &Path, options: &LoadOptions) -> Result<AnimatedMesh, FormatError> {
    let files = frame_files(input)?;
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
    // The first file fixes the polygons; the others are read for their
    // vertices, in parallel, each checked against the first as it is read.
    let first = obj::read(&files[0])?;
    let (s, axes) = (options.scale, options.axes);
    let place =
        |v: Vec<DVec3>| -> Vec<DVec3> { v.into_iter().map(|p| axes.apply(p * s)).collect() };
    let rest: Vec<Result<Option<Vec<DVec3>>, FormatError>> = files[1..]
        .par_iter()
        .map(|f| Ok(obj::read_matching(f, &first)?.map(place)))
        .collect();
    let mut positions = Vec::with_capacity(files.len());
    positions.push(place(first.vertices.clone()));
    // In file order, so that the first bad file is the one reported.
    for (r, path) in rest.into_iter().zip(&files[1..]) {
        let vertices = match r? {
            Some(v) => v,
            // Polygons unlike the first frame's: read again, whole, to say how.
            None => place(like_first(obj::read(path)?, path, &first, &files[0])?),
        };
        if vertices.len() != first.vertices.len() {
            return Err(unlike_vertices(path, vertices.len(), &first, &files[0]));
        }
        positions.push(vertices);
    }
    let topology = Topology::with_groups(first.vertices.len(), &first.faces, first.groups.clone())
        .map_err(|e| FormatError::core(&files[0], e))?;
    let topology = if options.flip_normals {
        topology.flipped()
    } else {
        topology
    };
    AnimatedMesh::new(topology, positions, options.timing).map_err(|e| FormatError::core(input, e))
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
}
