//! MDD point caches (LightWave's Motion Designer format, which Blender's MDD
//! exporter, Maya, Houdini and 3ds Max also write) beside a base OBJ that
//! gives the topology. Layout, big-endian: `i32` number of frames `F`, `i32`
//! number of points `P`, `F` `f32` frame times (s), then for every frame
//! every point's `f32` x, y, z.
//!
//! Blender's exporter (its 3.4 source, and files it wrote, checked) writes
//! its scene's world coordinates as they are (z up, a model facing -y),
//! which [`mdd_axes`] maps to wingbeat's. Its frame times are `k / fps` with
//! its own FPS setting (25 unless set, at most 120), not necessarily the
//! scene's rate. With its Rest Frame option it writes the first frame's
//! points twice, and counts both: a file whose first two sets of points are
//! identical has the first dropped.

use std::path::Path;

use wingbeat_core::{AnimatedMesh, AxisMap, Timing, Topology};

use crate::cache::CacheFile;
use crate::error::FormatError;

/// How to read an MDD cache.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MddOptions {
    /// Metres per file unit (m).
    pub scale: f64,
    /// Reverse every polygon's winding.
    pub flip_normals: bool,
    /// File axes to wingbeat's ([`mdd_axes`] for Blender's scene).
    pub axes: AxisMap,
    /// The frame interval (s); `None` for the one the file's frame times
    /// give.
    pub dt: Option<f64>,
    /// The frames are one period.
    pub periodic: bool,
}

/// What was read, for the summary.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MddInfo {
    /// Frames read.
    pub frames: usize,
    /// The file's first two sets of points were identical (Blender's Rest
    /// Frame), and the first was dropped.
    pub dropped_rest_frame: bool,
    /// The frame interval the file's times give (s), when they are evenly
    /// spaced.
    pub file_dt: Option<f64>,
}

/// Blender's scene axes (z up, a model facing -y, so its right wing at -x),
/// which its MDD exporter writes, as wingbeat's (x forward, y up, z side):
/// `(-y, z, -x)`, a rotation.
#[must_use]
pub fn mdd_axes() -> AxisMap {
    AxisMap::from_up_forward("z", "-y").expect("a valid axis pair")
}

/// What an MDD file's header says, checked against the file's length.
struct Header {
    frames: usize,
    points: usize,
    /// Each frame's time (s).
    times: Vec<f64>,
    /// The byte where the frames' points start.
    start: usize,
}

/// The header of an MDD file `len` bytes long, checked against that length;
/// `read(at, n)` gives `n` bytes from byte `at`.
fn header(
    len: u64,
    mut read: impl FnMut(u64, usize) -> Result<Vec<u8>, FormatError>,
    path: &Path,
) -> Result<Header, FormatError> {
    let bad = |m: String| FormatError::content(path, m);
    if len < 8 {
        return Err(bad(format!(
            "is {len} bytes, shorter than an MDD header (8 bytes)"
        )));
    }
    let counts = read(0, 8)?;
    let word = |b: &[u8], o: usize| [b[o], b[o + 1], b[o + 2], b[o + 3]];
    let (frames, points) = (
        i32::from_be_bytes(word(&counts, 0)),
        i32::from_be_bytes(word(&counts, 4)),
    );
    if frames <= 0 || points <= 0 {
        return Err(bad(format!(
            "header gives {frames} frames and {points} points (an MDD file starts with two big-endian counts)"
        )));
    }
    let (frames, points) = (frames as usize, points as usize);
    let need = points
        .checked_mul(frames)
        .and_then(|n| n.checked_mul(12))
        .and_then(|n| n.checked_add(8 + 4 * frames));
    if need.map(|n| n as u64) != Some(len) {
        return Err(bad(format!(
            "is {len} bytes, but {frames} frames of {points} points need {}",
            need.map_or("more than can be addressed".to_string(), |n| n.to_string())
        )));
    }
    let stamps = read(8, 4 * frames)?;
    let times = (0..frames)
        .map(|k| f64::from(f32::from_be_bytes(word(&stamps, 4 * k))))
        .collect();
    Ok(Header {
        frames,
        points,
        times,
        start: 8 + 4 * frames,
    })
}

/// The frame interval the times give, when they are finite, increasing and
/// evenly spaced (to a thousandth of a step, for 32-bit times).
fn even_step(times: &[f64]) -> Option<f64> {
    let (first, last) = (*times.first()?, *times.last()?);
    if times.len() < 2 || !(first.is_finite() && last.is_finite()) {
        return None;
    }
    let dt = (last - first) / (times.len() - 1) as f64;
    let even = times
        .windows(2)
        .all(|w| ((w[1] - w[0]) - dt).abs() <= 1e-3 * dt);
    (dt > 0.0 && even).then_some(dt)
}

/// Reads an MDD cache with the topology of `base` (an OBJ), every frame
/// into memory.
pub fn read(
    mdd: &Path,
    base: &Path,
    options: &MddOptions,
) -> Result<(AnimatedMesh, MddInfo), FormatError> {
    let (topology, cache, timing, info) = open(mdd, base, options)?;
    Ok((cache.load(topology, timing)?, info))
}

/// Opens an MDD cache: its header checked against the file's length, its
/// timing (the options' interval, or the one its frame times give), and the
/// topology of `base` (an OBJ), without reading its frames beyond the first
/// two (compared for Blender's Rest Frame); [`CacheFile`] reads them on
/// demand or loads them.
pub fn open(
    mdd: &Path,
    base: &Path,
    options: &MddOptions,
) -> Result<(Topology, CacheFile, Timing, MddInfo), FormatError> {
    let io = |e| FormatError::io(mdd, e);
    let (file, len) = crate::input_file::open(mdd, crate::input_file::Kind::PointCache)?;
    let mut read = |at: u64, n: usize| crate::cache::read_at(&file, at, n).map_err(io);
    let Header {
        frames,
        points,
        times,
        start,
    } = header(len, &mut read, mdd)?;
    // Blender's Rest Frame: the first frame's points written twice.
    let set = 12 * points;
    let rest_frame = frames >= 2 && read(start as u64, set)? == read((start + set) as u64, set)?;
    let (frames, times, start) = if rest_frame {
        (frames - 1, &times[1..], start + set)
    } else {
        (frames, &times[..], start)
    };
    if frames < 3 {
        return Err(FormatError::content(
            mdd,
            format!(
                "has {frames} frame(s){}; at least 3 are needed for velocities and accelerations",
                if rest_frame {
                    " after the repeated first one"
                } else {
                    ""
                }
            ),
        ));
    }
    let file_dt = even_step(times);
    let dt = match (options.dt, file_dt) {
        (Some(dt), _) => dt,
        (None, Some(dt)) => dt,
        (None, None) => {
            return Err(FormatError::content(
                mdd,
                format!(
                    "its frame times ({} to {} s over {frames} frames) are not evenly spaced and increasing; give the frame rate with --fps",
                    times[0],
                    times[frames - 1]
                ),
            ))
        }
    };
    let topology = crate::pc2::base_topology(mdd, base, points, options.flip_normals)?;
    let timing = Timing {
        dt,
        periodic: options.periodic,
    };
    let cache = CacheFile::new(
        mdd,
        file,
        start as u64,
        points,
        frames,
        f32::from_be_bytes,
        options.scale,
        options.axes,
    );
    Ok((
        topology,
        cache,
        timing,
        MddInfo {
            frames,
            dropped_rest_frame: rest_frame,
            file_dt,
        },
    ))
}

/// MDD bytes for a mesh's frames (times `k dt` from 0), in the file's axes
/// given by `to_file` (for tests and for writing caches); with
/// `rest_frame`, the first frame is written twice and counted twice, as
/// Blender's exporter does with its Rest Frame option.
#[must_use]
pub fn to_bytes(
    mesh: &AnimatedMesh,
    to_file: impl Fn(glam::DVec3) -> glam::DVec3,
    rest_frame: bool,
) -> Vec<u8> {
    let (n, v) = (mesh.frame_count(), mesh.topology.vertex_count());
    let sets = n + usize::from(rest_frame);
    let mut b = Vec::with_capacity(8 + 4 * sets + 12 * v * sets);
    b.extend_from_slice(&(sets as i32).to_be_bytes());
    b.extend_from_slice(&(v as i32).to_be_bytes());
    for k in 0..sets {
        b.extend_from_slice(&((k as f64 * mesh.timing.dt) as f32).to_be_bytes());
    }
    let sets = std::iter::once(0).filter(|_| rest_frame).chain(0..n);
    for k in sets {
        for p in mesh.positions(k) {
            for c in to_file(*p).to_array() {
                b.extend_from_slice(&(c as f32).to_be_bytes());
            }
        }
    }
    b
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn even_steps_are_found_and_uneven_ones_refused() {
        assert_eq!(even_step(&[0.0, 0.04, 0.08]), Some(0.04));
        assert!((even_step(&[1.0, 1.02, 1.04, 1.06]).unwrap() - 0.02).abs() < 1e-12);
        assert_eq!(even_step(&[0.0, 0.04, 0.1]), None);
        assert_eq!(even_step(&[0.0, 0.0, 0.0]), None);
        assert_eq!(even_step(&[0.08, 0.04, 0.0]), None);
        assert_eq!(even_step(&[0.0]), None);
        assert_eq!(even_step(&[0.0, f64::NAN, 0.08]), None);
    }

    #[test]
    fn blenders_scene_axes_become_ours() {
        // Blender's scene: z up, a bird facing -y with its right wing at -x,
        // written as it is. In wingbeat the bird faces +x, is up +y, and has
        // its right wing at +z (z = forward x up).
        let m = mdd_axes();
        let (front, up, right) = (
            glam::DVec3::new(0.0, -1.0, 0.0),
            glam::DVec3::Z,
            glam::DVec3::new(-1.0, 0.0, 0.0),
        );
        assert_eq!(m.apply(front), glam::DVec3::X);
        assert_eq!(m.apply(up), glam::DVec3::Y);
        assert_eq!(m.apply(right), glam::DVec3::Z);
        assert!(m.is_proper());
    }
}
