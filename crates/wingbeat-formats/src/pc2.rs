//! Point caches (`.pc2`, Blender and 3ds Max) beside a base OBJ that gives
//! the topology. Layout, little-endian: the 12-byte signature
//! `POINTCACHE2\0`, `i32` version (1), `i32` number of points, `f32` start
//! frame, `f32` sample rate, `i32` number of samples, then for every sample
//! every point's `f32` x, y, z.

use std::path::Path;

use glam::DVec3;
use rayon::prelude::*;
use wingbeat_core::{AnimatedMesh, Topology};

use crate::cache::CacheFile;
use crate::error::FormatError;
use crate::sequence::LoadOptions;

const HEADER: usize = 32;

/// The positions in a point cache: `frames` x `points`, in the file's units.
pub fn parse(bytes: &[u8], path: &Path) -> Result<(usize, usize, Vec<DVec3>), FormatError> {
    let (samples, points) = header(&bytes[..bytes.len().min(HEADER)], bytes.len() as u64, path)?;
    let data = decode(&bytes[HEADER..], points, path, f32::from_le_bytes, |p| p)?;
    Ok((samples, points, data))
}

/// The number of samples and of points, from a cache's first bytes
/// `bytes` (its first [`HEADER`], or all of a shorter file), checked against the
/// file's length `len`.
fn header(bytes: &[u8], len: u64, path: &Path) -> Result<(usize, usize), FormatError> {
    if len < HEADER as u64 || bytes.len() < HEADER {
        return Err(FormatError::content(
            path,
            format!("is {len} bytes, shorter than a PC2 header ({HEADER} bytes)"),
        ));
    }
    if &bytes[..12] != b"POINTCACHE2\0" {
        return Err(FormatError::content(
            path,
            "is not a PC2 point cache (its first 12 bytes are not `POINTCACHE2`)",
        ));
    }
    let i32_at =
        |o: usize| i32::from_le_bytes([bytes[o], bytes[o + 1], bytes[o + 2], bytes[o + 3]]);
    let version = i32_at(12);
    if version != 1 {
        return Err(FormatError::content(
            path,
            format!("PC2 version {version}; only version 1 is known"),
        ));
    }
    let (points, samples) = (i32_at(16), i32_at(28));
    if points <= 0 || samples <= 0 {
        return Err(FormatError::content(
            path,
            format!("header gives {points} points and {samples} samples"),
        ));
    }
    let (points, samples) = (points as usize, samples as usize);
    let want = samples
        .checked_mul(points)
        .and_then(|n| n.checked_mul(12))
        .and_then(|n| n.checked_add(HEADER));
    if want.map(|w| w as u64) != Some(len) {
        let need = want.map_or("more than can be addressed".to_string(), |w| w.to_string());
        return Err(FormatError::content(
            path,
            format!("is {len} bytes, but {samples} samples of {points} points need {need}"),
        ));
    }
    Ok((samples, points))
}

/// One point from its 12 bytes (`f32` x, y, z, read by `float`).
#[inline]
pub(crate) fn point(b: &[u8], float: fn([u8; 4]) -> f32) -> DVec3 {
    let f = |i: usize| f64::from(float([b[i], b[i + 1], b[i + 2], b[i + 3]]));
    DVec3::new(f(0), f(4), f(8))
}

/// The points of a cache's data (`f32` x, y, z each, read by `float` from
/// their bytes in the file's order), mapped by `map`, in parallel; the first
/// non-finite point (in the file's order) is an error.
pub(crate) fn decode(
    data: &[u8],
    points: usize,
    path: &Path,
    float: fn([u8; 4]) -> f32,
    map: impl Fn(DVec3) -> DVec3 + Sync,
) -> Result<Vec<DVec3>, FormatError> {
    const CHUNK: usize = 1 << 16;
    let n = data.len() / 12;
    let mut out = vec![DVec3::ZERO; n];
    let bad = out
        .par_chunks_mut(CHUNK)
        .enumerate()
        .map(|(c, chunk)| {
            let bytes = &data[12 * CHUNK * c..];
            for (j, slot) in chunk.iter_mut().enumerate() {
                let p = point(&bytes[12 * j..12 * j + 12], float);
                if !p.is_finite() {
                    return Some((CHUNK * c + j, p));
                }
                *slot = map(p);
            }
            None
        })
        .find_first(Option::is_some)
        .flatten();
    if let Some((i, p)) = bad {
        return Err(FormatError::content(
            path,
            format!(
                "sample {}, point {}: coordinate is not finite ({}, {}, {})",
                i / points,
                i % points,
                p.x,
                p.y,
                p.z
            ),
        ));
    }
    Ok(out)
}

/// The polygons and face groups of the OBJ `base` for the point cache
/// `cache` of `points` points (which must be the OBJ's vertex count),
/// rewound when `flip`.
pub(crate) fn base_topology(
    cache: &Path,
    base: &Path,
    points: usize,
    flip: bool,
) -> Result<Topology, FormatError> {
    let obj = crate::obj::read(base)?;
    if obj.vertices.len() != points {
        return Err(FormatError::content(
            cache,
            format!(
                "has {points} points, but the base mesh {} has {} vertices",
                base.display(),
                obj.vertices.len()
            ),
        ));
    }
    let topology = Topology::with_groups(points, &obj.faces, obj.groups)
        .map_err(|e| FormatError::core(base, e))?;
    Ok(if flip { topology.flipped() } else { topology })
}

/// Reads a point cache with the topology of `base` (an OBJ), every frame
/// into memory.
pub fn read(pc2: &Path, base: &Path, options: &LoadOptions) -> Result<AnimatedMesh, FormatError> {
    let (topology, cache) = open(pc2, base, options)?;
    cache.load(topology, options.timing)
}

/// Opens a point cache: its header checked against the file's length, and
/// the topology of `base` (an OBJ, rewound with `flip_normals`), without
/// reading its frames; [`CacheFile`] reads them on demand or loads them.
pub fn open(
    pc2: &Path,
    base: &Path,
    options: &LoadOptions,
) -> Result<(Topology, CacheFile), FormatError> {
    let io = |e| FormatError::io(pc2, e);
    let (file, len) = crate::input_file::open(pc2, crate::input_file::Kind::PointCache)?;
    let head = crate::cache::read_at(&file, 0, len.min(HEADER as u64) as usize).map_err(io)?;
    let (frames, points) = header(&head, len, pc2)?;
    let topology = base_topology(pc2, base, points, options.flip_normals)?;
    let cache = CacheFile::new(
        pc2,
        file,
        HEADER as u64,
        points,
        frames,
        f32::from_le_bytes,
        options.scale,
        options.axes,
    );
    Ok((topology, cache))
}

/// PC2 bytes for `frames` of positions (for writing caches and for tests).
#[must_use]
pub fn to_bytes(mesh: &AnimatedMesh) -> Vec<u8> {
    let v = mesh.topology.vertex_count();
    let mut b = Vec::with_capacity(HEADER + mesh.flat_positions().len() * 12);
    b.extend_from_slice(b"POINTCACHE2\0");
    b.extend_from_slice(&1i32.to_le_bytes());
    b.extend_from_slice(&(v as i32).to_le_bytes());
    b.extend_from_slice(&0f32.to_le_bytes());
    b.extend_from_slice(&1f32.to_le_bytes());
    b.extend_from_slice(&(mesh.frame_count() as i32).to_le_bytes());
    for p in mesh.flat_positions() {
        for c in p.to_array() {
            b.extend_from_slice(&(c as f32).to_le_bytes());
        }
    }
    b
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_first_bad_point_in_order_is_named_and_the_rest_decode() {
        // 200,000 points in parallel chunks of 65,536; two bad ones in
        // different chunks.
        let n = 200_000usize;
        let mut data = Vec::with_capacity(12 * n);
        for i in 0..n {
            for k in 0..3 {
                data.extend_from_slice(&((i * 3 + k) as f32).to_le_bytes());
            }
        }
        let path = Path::new("x.pc2");
        let all = decode(&data, 1000, path, f32::from_le_bytes, |p| p * 2.0).unwrap();
        assert_eq!(all[150_001], DVec3::new(900_006.0, 900_008.0, 900_010.0));
        let put = |d: &mut Vec<u8>, i: usize, v: f32| {
            d[12 * i + 4..12 * i + 8].copy_from_slice(&v.to_le_bytes())
        };
        put(&mut data, 190_000, f32::NAN);
        put(&mut data, 70_123, f32::INFINITY);
        let e = decode(&data, 1000, path, f32::from_le_bytes, |p| p)
            .unwrap_err()
            .to_string();
        assert!(e.contains("sample 70, point 123"), "{e}");
    }
}
