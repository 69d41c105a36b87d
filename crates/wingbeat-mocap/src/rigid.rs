//! The pose of a rigid body from three or more of its markers: the
//! rotation and translation that carry the markers' reference positions
//! onto their positions at a frame with the least squared error (Horn,
//! "Closed-form solution of absolute orientation using unit quaternions",
//! J. Opt. Soc. Am. A 4, 1987: the rotation is the eigenvector of the
//! largest eigenvalue of a symmetric 4 x 4 matrix built from the
//! markers' cross-covariance).
//!
//! The 4 x 4 eigenproblem is solved here by Jacobi rotations rather than
//! with a linear-algebra crate: it is a few lines, exact to rounding for a
//! symmetric matrix this small, and the only decomposition wingbeat needs.

use glam::{DMat3, DQuat, DVec3};

/// The rigid motion `(R, t)` with `R r_i + t ≈ c_i` for the reference
/// points `r` and current points `c` (same order, at least three, not all
/// on a line); `None` if there are fewer than three or they are
/// degenerate (collinear or coincident), where the rotation is not defined.
#[must_use]
pub fn fit(reference: &[DVec3], current: &[DVec3]) -> Option<(DMat3, DVec3)> {
    let n = reference.len();
    if n < 3 || current.len() != n {
        return None;
    }
    let mean = |p: &[DVec3]| p.iter().sum::<DVec3>() / n as f64;
    let (mr, mc) = (mean(reference), mean(current));
    // Cross-covariance S_ab = sum (r - mr)_a (c - mc)_b.
    let mut s = [[0.0f64; 3]; 3];
    let mut spread = 0.0;
    for (r, c) in reference.iter().zip(current) {
        let (a, b) = ((*r - mr).to_array(), (*c - mc).to_array());
        spread += (*r - mr).length_squared();
        for i in 0..3 {
            for j in 0..3 {
                s[i][j] += a[i] * b[j];
            }
        }
    }
    let [[xx, xy, xz], [yx, yy, yz], [zx, zy, zz]] = s;
    let k = [
        [xx + yy + zz, yz - zy, zx - xz, xy - yx],
        [yz - zy, xx - yy - zz, xy + yx, zx + xz],
        [zx - xz, xy + yx, -xx + yy - zz, yz + zy],
        [xy - yx, zx + xz, yz + zy, -xx - yy + zz],
    ];
    let (values, vectors) = jacobi(k);
    let mut order = [0, 1, 2, 3];
    order.sort_by(|&a, &b| values[b].total_cmp(&values[a]));
    // A unique best rotation needs the points to span a plane: then the
    // largest eigenvalue stands clear of the next.
    if spread <= 0.0 || values[order[0]] - values[order[1]] <= 1e-9 * spread {
        return None;
    }
    let q = vectors[order[0]];
    let rot = DMat3::from_quat(DQuat::from_xyzw(q[1], q[2], q[3], q[0]).normalize());
    Some((rot, mc - rot * mr))
}

/// Eigenvalues and eigenvectors (`vectors[i]` belongs to `values[i]`) of
/// a symmetric 4 x 4 matrix, by cyclic Jacobi rotations.
fn jacobi(mut a: [[f64; 4]; 4]) -> ([f64; 4], [[f64; 4]; 4]) {
    let mut v = [[0.0; 4]; 4];
    for (i, row) in v.iter_mut().enumerate() {
        row[i] = 1.0;
    }
    for _ in 0..64 {
        let off: f64 = (0..4)
            .flat_map(|p| (0..4).filter(move |&q| q != p).map(move |q| (p, q)))
            .map(|(p, q)| a[p][q] * a[p][q])
            .sum();
        let scale: f64 = (0..4).map(|i| a[i][i] * a[i][i]).sum::<f64>() + off;
        if off <= 1e-30 * scale.max(f64::MIN_POSITIVE) {
            break;
        }
        for p in 0..3 {
            for q in p + 1..4 {
                if a[p][q] == 0.0 {
                    continue;
                }
                let theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
                let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                let t = if theta == 0.0 { 1.0 } else { t };
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                for row in a.iter_mut() {
                    let (akp, akq) = (row[p], row[q]);
                    row[p] = c * akp - s * akq;
                    row[q] = s * akp + c * akq;
                }
                let (rp, rq) = (a[p], a[q]);
                for k in 0..4 {
                    a[p][k] = c * rp[k] - s * rq[k];
                    a[q][k] = s * rp[k] + c * rq[k];
                }
                for row in &mut v {
                    let (vp, vq) = (row[p], row[q]);
                    row[p] = c * vp - s * vq;
                    row[q] = s * vp + c * vq;
                }
            }
        }
    }
    let values = [a[0][0], a[1][1], a[2][2], a[3][3]];
    let vectors = [0, 1, 2, 3].map(|i| [v[0][i], v[1][i], v[2][i], v[3][i]]);
    (values, vectors)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn body() -> Vec<DVec3> {
        vec![
            DVec3::new(0.05, 0.02, 0.0),
            DVec3::new(-0.08, 0.01, 0.02),
            DVec3::new(-0.02, 0.04, -0.03),
            DVec3::new(0.01, -0.03, 0.01),
        ]
    }

    #[test]
    fn a_known_rotation_and_translation_are_recovered() {
        for (axis, angle) in [
            (DVec3::Z, 0.3),
            (DVec3::new(1.0, 2.0, -0.5).normalize(), 2.9),
            (DVec3::X, -1.2),
            (DVec3::Y, 3.1),
        ] {
            let r = DMat3::from_axis_angle(axis, angle);
            let t = DVec3::new(2.5, 0.3, -1.0);
            let cur: Vec<DVec3> = body().iter().map(|p| r * *p + t).collect();
            let (rf, tf) = fit(&body(), &cur).unwrap();
            assert!(
                (rf - r).abs_diff_eq(DMat3::ZERO, 1e-12),
                "{axis} {angle}: {rf} against {r}"
            );
            assert!((tf - t).length() < 1e-12);
            // Three points are enough.
            let (r3, _) = fit(&body()[..3], &cur[..3]).unwrap();
            assert!((r3 - r).abs_diff_eq(DMat3::ZERO, 1e-12));
        }
    }

    #[test]
    fn noise_moves_the_fit_a_little_and_degenerate_sets_have_none() {
        let r = DMat3::from_rotation_z(0.2);
        let jitter = [
            DVec3::new(1e-4, 0.0, 0.0),
            DVec3::new(0.0, -1e-4, 0.0),
            DVec3::new(0.0, 0.0, 1e-4),
            DVec3::new(-1e-4, 1e-4, 0.0),
        ];
        let cur: Vec<DVec3> = body().iter().zip(jitter).map(|(p, j)| r * *p + j).collect();
        let (rf, _) = fit(&body(), &cur).unwrap();
        assert!((rf - r).abs_diff_eq(DMat3::ZERO, 5e-3));
        assert!(fit(&body()[..2], &cur[..2]).is_none());
        let line = [DVec3::ZERO, DVec3::X, 2.0 * DVec3::X];
        assert!(fit(&line, &line).is_none());
    }
}
