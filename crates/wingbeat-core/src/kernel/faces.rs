//! The geometry stage: each face's area, unit normal and centroid at one
//! frame, and the prefetch of the next group's vertices.

use glam::DVec3;

use super::{madd, slot, Lanes, LANES};
use crate::geometry::{self, DEGENERATE_AREA};

/// The cache lines (64-byte blocks from the start of a frame's positions)
/// that hold the vertices `ids`, each once and in order, into `lines`:
/// found once per group for [`prefetch`], which uses them in every frame.
pub(crate) fn cache_lines(ids: &[u32], lines: &mut Vec<u32>) {
    const SIZE: u64 = std::mem::size_of::<DVec3>() as u64;
    lines.clear();
    for &v in ids {
        // A vertex may straddle two lines.
        let first = u64::from(v) * SIZE;
        for byte in [first, first + SIZE - 1] {
            // At most (2^32 * 24) / 64 < 2^32: a u32 vertex's line fits.
            lines.push((byte / 64) as u32);
        }
    }
    lines.sort_unstable();
    lines.dedup();
}

/// Asks the processor to bring the cache `lines` (see [`cache_lines`]) of
/// the positions `pos` into cache.
#[inline(always)]
pub(crate) fn prefetch(pos: &[DVec3], lines: &[u32]) {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::{_mm_prefetch, _MM_HINT_T0};
        let bytes = std::mem::size_of_val(pos);
        let base = pos.as_ptr().cast::<i8>();
        for &line in lines {
            let off = line as usize * 64;
            if off < bytes {
                // SAFETY: `off < bytes`, so the address is inside `pos`; a
                // prefetch only hints the cache and reads nothing.
                unsafe { _mm_prefetch::<_MM_HINT_T0>(base.add(off)) };
            }
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = (pos, lines);
}

/// Area, unit normal and centroid of the group's faces (as given to
/// [`Lanes::begin`]) at local frame `l`, whose positions are `pos`.
#[inline(always)]
// `x - x` is the point: it is zero exactly when `x` is finite.
#[allow(clippy::eq_op)]
pub(crate) fn geometry<const FMA: bool, I: super::isa::Isa>(
    isa: I,
    s: &mut Lanes,
    faces: &[&[u32]],
    l: usize,
    pos: &[DVec3],
) {
    let k = slot(l);
    if s.small {
        quads::<FMA, I>(isa, s, k, pos);
    } else {
        general::<FMA>(s, faces, k, pos);
        // As in `quads`: a non-finite position makes a centroid non-finite.
        let (cx, cy, cz, check) = (&s.cx[k], &s.cy[k], &s.cz[k], &mut s.check);
        for i in 0..LANES {
            check[i] += (cx[i] - cx[i]) + (cy[i] - cy[i]) + (cz[i] - cz[i]);
        }
    }
}

/// Area, unit normal and centroid of faces with more than four corners
/// (into slot `k`), one face at a time.
#[inline(always)]
fn general<const FMA: bool>(s: &mut Lanes, faces: &[&[u32]], k: usize, pos: &[DVec3]) {
    let m = s.m;
    for (i, face) in faces.iter().enumerate() {
        let g = geometry::polygon(pos, face);
        s.cx[k][i] = g.centroid.x;
        s.cy[k][i] = g.centroid.y;
        s.cz[k][i] = g.centroid.z;
        s.nx[k][i] = g.area_vector.x;
        s.ny[k][i] = g.area_vector.y;
        s.nz[k][i] = g.area_vector.z;
    }
    for i in m..LANES {
        s.cx[k][i] = 0.0;
        s.cy[k][i] = 0.0;
        s.cz[k][i] = 0.0;
        s.nx[k][i] = 0.0;
        s.ny[k][i] = 0.0;
        s.nz[k][i] = 0.0;
    }
    let (nx, ny, nz, area) = (&mut s.nx[k], &mut s.ny[k], &mut s.nz[k], &mut s.area[k]);
    for i in 0..LANES {
        let (a, inv) = area_and_inverse::<FMA>(nx[i], ny[i], nz[i]);
        nx[i] *= inv;
        ny[i] *= inv;
        nz[i] *= inv;
        area[i] = a;
    }
}

/// The area `|v|` (m^2) of the area vector `v`, and its inverse (1/m^2),
/// both zero for a degenerate face.
#[inline(always)]
fn area_and_inverse<const FMA: bool>(vx: f64, vy: f64, vz: f64) -> (f64, f64) {
    let a = madd::<FMA>(vx, vx, madd::<FMA>(vy, vy, vz * vz)).sqrt();
    let ok = a > DEGENERATE_AREA;
    if ok {
        (a, 1.0 / a)
    } else {
        (0.0, 0.0)
    }
}

/// Area vectors (into the normal lanes of slot `l`) and centroids of
/// triangles and quads, vectorised: a triangle is a quad whose last two
/// corners coincide, for which the quad formulas reduce to the triangle's.
/// Empty lanes get zero.
#[inline(always)]
// `x - x` is the point: it is zero exactly when `x` is finite.
#[allow(clippy::eq_op)]
fn quads<const FMA: bool, I: super::isa::Isa>(isa: I, s: &mut Lanes, l: usize, pos: &[DVec3]) {
    super::corners::gather_corners(isa, s, pos);
    let [p0, p1, p2, p3] = &*s.corners;
    // One loop over the lanes with plain arithmetic (no closures called
    // through a pointer, which would be compiled apart from the vector
    // paths), so that it vectorises. These are the quad formulas of
    // `geometry::polygon`.
    let (cx, cy, cz) = (&mut s.cx[l], &mut s.cy[l], &mut s.cz[l]);
    let (ax, ay, az) = (&mut s.nx[l], &mut s.ny[l], &mut s.nz[l]);
    let ar = &mut s.area[l];
    let check = &mut s.check;
    for i in 0..LANES {
        let (x0, y0, z0) = (p0[0][i], p0[1][i], p0[2][i]);
        let (x1, y1, z1) = (p1[0][i], p1[1][i], p1[2][i]);
        let (x2, y2, z2) = (p2[0][i], p2[1][i], p2[2][i]);
        let (x3, y3, z3) = (p3[0][i], p3[1][i], p3[2][i]);
        // e20 = p2 - p0, e31 = p3 - p1, e10 = p1 - p0, e21 = p2 - p1.
        let (ex, ey, ez) = (x2 - x0, y2 - y0, z2 - z0);
        let (fx, fy, fz) = (x3 - x1, y3 - y1, z3 - z1);
        let (gx, gy, gz) = (x1 - x0, y1 - y0, z1 - z0);
        let (hx, hy, hz) = (x2 - x1, y2 - y1, z2 - z1);
        // Area vector: half of e20 x e31.
        let vx = 0.5 * (ey * fz - ez * fy);
        let vy = 0.5 * (ez * fx - ex * fz);
        let vz = 0.5 * (ex * fy - ey * fx);
        // Weight of the triangle (p0 p1 p2), twice its area vector dotted
        // with v. The cross product is not fused, so that parallel edges
        // give exactly zero.
        let (k1x, k1y, k1z) = (gy * ez - gz * ey, gz * ex - gx * ez, gx * ey - gy * ex);
        let w1 = madd::<FMA>(k1x, vx, madd::<FMA>(k1y, vy, k1z * vz));
        // And of the triangle (p1 p2 p3), across the other diagonal.
        let (k2x, k2y, k2z) = (hy * fz - hz * fy, hz * fx - hx * fz, hx * fy - hy * fx);
        let u1 = madd::<FMA>(k2x, vx, madd::<FMA>(k2y, vy, k2z * vz));
        // Across p0 p2, the triangles' centroids are their corner sums s1
        // and s2 over 3, weighted by w1 and w2; their doubled area vectors
        // sum to 2 v, so w1 + w2 = 2 |v|^2 =: w, and the weighted mean
        // (s1 w1 + s2 w2) / (3 w) is (p0 + p2 + p3) / 3 - (p3 - p1) w1 / (3 w);
        // across p1 p3 it is (p0 + p1 + p3) / 3 + (p2 - p0) u1 / (3 w). The
        // centroid is their mean, which no rotation or reversal of the
        // corners changes. The area's inverse, needed for the unit normal,
        // gives 1 / w.
        let (a, inv) = area_and_inverse::<FMA>(vx, vy, vz);
        let ok = inv > 0.0;
        let t = w1 * (inv * inv * (1.0 / 6.0));
        let u = u1 * (inv * inv * (1.0 / 6.0));
        let centroid = |a: f64, b: f64, e: f64, f: f64, d31: f64, d20: f64| {
            if ok {
                let across_02 = madd::<FMA>(-d31, t, (a + e + f) * (1.0 / 3.0));
                let across_13 = madd::<FMA>(d20, u, (a + b + f) * (1.0 / 3.0));
                0.5 * (across_02 + across_13)
            } else {
                (a + b + e + f) * 0.25
            }
        };
        let (px, py, pz) = (
            centroid(x0, x1, x2, x3, fx, ex),
            centroid(y0, y1, y2, y3, fy, ey),
            centroid(z0, z1, z2, z3, fz, ez),
        );
        cx[i] = px;
        cy[i] = py;
        cz[i] = pz;
        ax[i] = vx * inv;
        ay[i] = vy * inv;
        az[i] = vz * inv;
        ar[i] = a;
        // Every corner enters its face's centroid, so a non-finite position
        // makes a centroid non-finite: `x - x` is then NaN, else zero.
        check[i] += (px - px) + (py - py) + (pz - pz);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cache_lines_are_every_line_a_vertex_touches_once() {
        let mut lines = Vec::new();
        // Vertex 2 is bytes 48..72, across lines 0 and 1; vertex 8 is line
        // 3 (192..216); vertices 0 and 1 share line 0.
        cache_lines(&[8, 2, 0, 1, 2], &mut lines);
        assert_eq!(lines, [0, 1, 3]);
        cache_lines(&[], &mut lines);
        assert!(lines.is_empty());
        // The last vertex a u32 can number: its line, not a wrapped one.
        cache_lines(&[u32::MAX], &mut lines);
        assert_eq!(lines, [1_610_612_735]);
    }
}
