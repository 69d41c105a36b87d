//! MDD point caches (LightWave's Motion Designer format, which Blender's MDD
//! exporter, Maya, Houdini and 3ds Max also write) beside a base OBJ that
//! gives the topology. Layout, big-endian: `i32` number of frames `F`, `i32`
//! number of points `P`, `F` `f32` frame times (s), then for every frame
//! every point's `f32` x, y, z.
//!
//! Blender's exporter writes one set of points more than it has frames: the
//! first frame twice, the extra one first (a "rest frame"). A file of that
//! length has its first set dropped.
//!
//! The coordinates are LightWave's: y up, left-handed, a model facing -z
//! ([`mdd_axes`] maps them to wingbeat's).

use std::path::Path;

use wingbeat_core::{AnimatedMesh, AxisMap, Timing};

use crate::error::FormatError;

/// How to read an MDD cache.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MddOptions {
    /// Metres per file unit.
    pub scale: f64,
    /// Reverse every polygon's winding.
    pub flip_normals: bool,
    /// File axes to wingbeat's ([`mdd_axes`] for LightWave's).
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
    /// The file held Blender's extra first frame, which was dropped.
    pub dropped_rest_frame: bool,
    /// The frame interval the file's times give (s), when they are evenly
    /// spaced.
    pub file_dt: Option<f64>,
}

/// LightWave's axes (y up, a model facing -z, left-handed) as wingbeat's
/// (x forward, y up, z side): forward is -z, side is -x. The map is a
/// reflection, which undoes the file's: Blender's exporter writes its
/// scene's (x, y, z) as (x, z, y).
#[must_use]
pub fn mdd_axes() -> AxisMap {
    AxisMap::parse("-z,y,-x").expect("a valid axis map")
}

/// What an MDD file's header says, checked against the file's length.
struct Header {
    frames: usize,
    points: usize,
    /// Each frame's time (s).
    times: Vec<f64>,
    /// The byte where the frames' points start.
    start: usize,
    /// Blender's extra first frame comes before them.
    rest_frame: bool,
}

fn header(bytes: &[u8], path: &Path) -> Result<Header, FormatError> {
    let bad = |m: String| FormatError::content(path, m);
    if bytes.len() < 8 {
        return Err(bad(format!(
            "is {} bytes, shorter than an MDD header (8 bytes)",
            bytes.len()
        )));
    }
    let word = |o: usize| [bytes[o], bytes[o + 1], bytes[o + 2], bytes[o + 3]];
    let (frames, points) = (i32::from_be_bytes(word(0)), i32::from_be_bytes(word(4)));
    if frames <= 0 || points <= 0 {
        return Err(bad(format!(
            "header gives {frames} frames and {points} points (an MDD file starts with two big-endian counts)"
        )));
    }
    let (frames, points) = (frames as usize, points as usize);
    let size = |sets: usize| {
        sets.checked_mul(points)
            .and_then(|n| n.checked_mul(12))
            .and_then(|n| n.checked_add(8 + 4 * frames))
    };
    let (plain, rest) = (size(frames), size(frames + 1));
    let rest_frame = if Some(bytes.len()) == plain {
        false
    } else if Some(bytes.len()) == rest {
        true
    } else {
        let show = |s: Option<usize>| {
            s.map_or("more than can be addressed".to_string(), |n| n.to_string())
        };
        return Err(bad(format!(
            "is {} bytes, but {frames} frames of {points} points need {} (or {} with Blender's extra first frame)",
            bytes.len(),
            show(plain),
            show(rest)
        )));
    };
    let times = (0..frames)
        .map(|k| f64::from(f32::from_be_bytes(word(8 + 4 * k))))
        .collect();
    Ok(Header {
        frames,
        points,
        times,
        start: 8 + 4 * frames + if rest_frame { 12 * points } else { 0 },
        rest_frame,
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

/// Reads an MDD cache with the topology of `base` (an OBJ).
pub fn read(
    mdd: &Path,
    base: &Path,
    options: &MddOptions,
) -> Result<(AnimatedMesh, MddInfo), FormatError> {
    let bytes = std::fs::read(mdd).map_err(|e| FormatError::io(mdd, e))?;
    let Header {
        frames,
        points,
        times,
        start,
        rest_frame,
    } = header(&bytes, mdd)?;
    if frames < 3 {
        return Err(FormatError::content(
            mdd,
            format!(
                "has {frames} frame(s); at least 3 are needed for velocities and accelerations"
            ),
        ));
    }
    let file_dt = even_step(&times);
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
    crate::memory::positions_fit(points, frames).map_err(|e| FormatError::content(mdd, e))?;
    let (s, axes) = (options.scale, options.axes);
    let positions = crate::pc2::decode(&bytes[start..], points, mdd, f32::from_be_bytes, |p| {
        axes.apply(p * s)
    })?;
    let timing = Timing {
        dt,
        periodic: options.periodic,
    };
    let mesh = AnimatedMesh::from_flat(topology, positions, frames, timing)
        .map_err(|e| FormatError::core(mdd, e))?;
    Ok((
        mesh,
        MddInfo {
            frames,
            dropped_rest_frame: rest_frame,
            file_dt,
        },
    ))
}

/// MDD bytes for a mesh's frames (times `k dt` from 0), in the file's axes
/// given by `to_file` (for tests and for writing caches); with
/// `rest_frame`, the first frame is written twice, as Blender's exporter
/// does.
#[must_use]
pub fn to_bytes(
    mesh: &AnimatedMesh,
    to_file: impl Fn(glam::DVec3) -> glam::DVec3,
    rest_frame: bool,
) -> Vec<u8> {
    let (n, v) = (mesh.frame_count(), mesh.topology.vertex_count());
    let mut b = Vec::with_capacity(8 + 4 * n + 12 * v * (n + 1));
    b.extend_from_slice(&(n as i32).to_be_bytes());
    b.extend_from_slice(&(v as i32).to_be_bytes());
    for k in 0..n {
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
    fn lightwave_axes_undo_blenders_swap_of_y_and_z() {
        // Blender's scene: z up, a bird facing -y with its right wing at -x.
        // Its MDD exporter writes (x, z, y). In wingbeat the bird faces +x,
        // is up +y, and has its right wing at +z (z = forward x up).
        let file = |b: glam::DVec3| glam::DVec3::new(b.x, b.z, b.y);
        let m = mdd_axes();
        let (front, up, right) = (
            glam::DVec3::new(0.0, -1.0, 0.0),
            glam::DVec3::Z,
            glam::DVec3::new(-1.0, 0.0, 0.0),
        );
        assert_eq!(m.apply(file(front)), glam::DVec3::X);
        assert_eq!(m.apply(file(up)), glam::DVec3::Y);
        assert_eq!(m.apply(file(right)), glam::DVec3::Z);
        assert!(!m.is_proper());
    }
}
