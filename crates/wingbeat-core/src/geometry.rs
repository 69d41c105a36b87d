//! Per-polygon geometry at one frame: area vector, area, dorsal normal and
//! area-weighted centroid (physics.md, "Per face, per frame").

use glam::DVec3;

/// Area below which a face is treated as degenerate (m^2): 1e-18 m^2 is a
/// square a nanometre on a side.
pub const DEGENERATE_AREA: f64 = 1e-18;

/// The geometry of one polygon at one frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PolygonGeometry {
    /// Area vector `a = 1/2 sum p_j x p_(j+1)` (m^2, analysis frame). Its
    /// direction is the dorsal normal.
    pub area_vector: DVec3,
    /// Area-weighted centroid (m, analysis frame).
    pub centroid: DVec3,
}

impl PolygonGeometry {
    /// Area `|a|` (m^2).
    #[must_use]
    pub fn area(&self) -> f64 {
        self.area_vector.length()
    }

    /// Unit dorsal normal `a/|a|`, or zero for a degenerate polygon.
    #[must_use]
    pub fn normal(&self) -> DVec3 {
        let a = self.area();
        if a > DEGENERATE_AREA {
            self.area_vector / a
        } else {
            DVec3::ZERO
        }
    }
}

/// The area vector alone (m^2, analysis frame): the same as
/// [`polygon`]'s, bit for bit, without the centroid's work.
#[must_use]
#[inline]
pub fn area_vector(positions: &[DVec3], face: &[u32]) -> DVec3 {
    let p = |j: usize| positions[face[j] as usize];
    match face.len() {
        3 => 0.5 * (p(1) - p(0)).cross(p(2) - p(0)),
        4 => 0.5 * (p(2) - p(0)).cross(p(3) - p(1)),
        n => {
            0.5 * (0..n)
                .map(|j| p(j).cross(p((j + 1) % n)))
                .fold(DVec3::ZERO, |a, c| a + c)
        }
    }
}

/// Geometry of the polygon whose vertices are `positions[i]` for `i` in
/// `face`, by Newell's method (exact for planar polygons; for non-planar ones
/// the vector area of the closed loop). The centroid is exact for planar
/// polygons, and for non-planar ones depends neither on which vertex the
/// face lists first nor on its winding:
/// - a triangle's is the mean of its corners;
/// - a quad's is the mean of the area-weighted centroids of its two
///   triangulations (across the diagonal `p0 p2`, and across `p1 p3`), each
///   triangle weighted by its area vector projected on the quad's; a
///   rotation or reversal of the corners keeps the pair of diagonals;
/// - a larger polygon's is the area-weighted mean of the centroids of the
///   fan of triangles from the mean of its corners, weighted the same way
///   (a rotation keeps the fan, a reversal turns every weight's two signs).
#[must_use]
#[inline]
pub fn polygon(positions: &[DVec3], face: &[u32]) -> PolygonGeometry {
    match face.len() {
        3 => {
            let (p0, p1, p2) = (
                positions[face[0] as usize],
                positions[face[1] as usize],
                positions[face[2] as usize],
            );
            PolygonGeometry {
                area_vector: area_vector(positions, face),
                centroid: (p0 + p1 + p2) / 3.0,
            }
        }
        4 => {
            let (p0, p1, p2, p3) = (
                positions[face[0] as usize],
                positions[face[1] as usize],
                positions[face[2] as usize],
                positions[face[3] as usize],
            );
            let area_vector = area_vector(positions, face);
            // Across p0 p2: the triangles (p0 p1 p2) and (p0 p2 p3) have
            // centroids s1 / 3 and s2 / 3 (corner sums) and weights w1 and
            // w2 (twice their area vectors dotted with the quad's v); those
            // area vectors sum to v, so w1 + w2 = 2 |v|^2 =: w, and the
            // weighted mean (s1 w1 + s2 w2) / (3 w) is
            // (p0 + p2 + p3) / 3 - (p3 - p1) w1 / (3 w). Across p1 p3, the
            // same with the corners shifted by one: (p1 p2 p3) weighs u1,
            // and the mean is (p0 + p1 + p3) / 3 + (p2 - p0) u1 / (3 w).
            let w1 = (p1 - p0).cross(p2 - p0).dot(area_vector);
            let u1 = (p2 - p1).cross(p3 - p1).dot(area_vector);
            let w = 2.0 * area_vector.length_squared();
            let centroid = if w > 0.0 {
                let across_02 = (p0 + p2 + p3) * (1.0 / 3.0) - (p3 - p1) * (w1 / (3.0 * w));
                let across_13 = (p0 + p1 + p3) * (1.0 / 3.0) + (p2 - p0) * (u1 / (3.0 * w));
                0.5 * (across_02 + across_13)
            } else {
                (p0 + p1 + p2 + p3) * 0.25
            };
            PolygonGeometry {
                area_vector,
                centroid,
            }
        }
        _ => general(positions, face),
    }
}

fn general(positions: &[DVec3], face: &[u32]) -> PolygonGeometry {
    let n = face.len();
    let area_vector = area_vector(positions, face);
    let p = |j: usize| positions[face[j % n] as usize];
    let mean = (0..n).map(p).sum::<DVec3>() / n as f64;
    let mut weighted = DVec3::ZERO;
    let mut total = 0.0;
    for j in 0..n {
        let (p1, p2) = (p(j), p(j + 1));
        let w = (p1 - mean).cross(p2 - mean).dot(area_vector);
        weighted += (mean + p1 + p2) / 3.0 * w;
        total += w;
    }
    let centroid = if total.abs() > 0.0 {
        weighted / total
    } else {
        mean
    };
    PolygonGeometry {
        area_vector,
        centroid,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_area_vector_is_newells_sum_for_any_polygon() {
        // Non-planar and irregular: the triangle, quad (diagonal) and
        // general formulas all equal half the sum of the edges' cross
        // products, written out here independently.
        let p: Vec<DVec3> = (0..6)
            .map(|i| {
                let a = 1.1 * i as f64;
                DVec3::new(a.cos() * 0.3, 0.01 * a * a, a.sin() * 0.7)
            })
            .collect();
        let faces: [&[u32]; 4] = [
            &[0, 1, 2],
            &[0, 1, 2, 3],
            &[5, 1, 4, 2, 3],
            &[0, 1, 2, 3, 4, 5],
        ];
        for f in faces {
            let n = f.len();
            let mut newell = DVec3::ZERO;
            for j in 0..n {
                let (a, b) = (p[f[j] as usize], p[f[(j + 1) % n] as usize]);
                newell.x += (a.y - b.y) * (a.z + b.z);
                newell.y += (a.z - b.z) * (a.x + b.x);
                newell.z += (a.x - b.x) * (a.y + b.y);
            }
            let newell = 0.5 * newell;
            let a = area_vector(&p, f);
            assert!(
                (a - newell).length() <= 1e-14 * newell.length(),
                "{f:?}: {a} vs {newell}"
            );
            assert_eq!(a, polygon(&p, f).area_vector);
        }
    }

    #[test]
    fn unit_square_counter_clockwise_points_up_z() {
        let p = [
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::new(1.0, 0.0, 0.0),
            DVec3::new(1.0, 1.0, 0.0),
            DVec3::new(0.0, 1.0, 0.0),
        ];
        let g = polygon(&p, &[0, 1, 2, 3]);
        assert!((g.area_vector - DVec3::Z).length() < 1e-15);
        assert!((g.centroid - DVec3::new(0.5, 0.5, 0.0)).length() < 1e-15);
        let g5 = general(&p, &[0, 1, 2, 3]);
        assert!((g5.area_vector - g.area_vector).length() < 1e-15);
        assert!((g5.centroid - g.centroid).length() < 1e-15);
    }

    /// The area-weighted centroid of triangles (each weighted by its area
    /// vector dotted with `normal`), written out plainly for the tests.
    fn weighted(tris: &[[DVec3; 3]], normal: DVec3) -> DVec3 {
        let (mut c, mut w) = (DVec3::ZERO, 0.0);
        for t in tris {
            let wt = (t[1] - t[0]).cross(t[2] - t[0]).dot(normal);
            c += (t[0] + t[1] + t[2]) / 3.0 * wt;
            w += wt;
        }
        c / w
    }

    const QUADS: [[(f64, f64, f64); 4]; 3] = [
        [
            (0.0, 0.0, 0.0),
            (3.0, 0.2, 0.1),
            (2.5, 1.9, -0.4),
            (0.3, 1.1, 0.2),
        ],
        [
            (0.0, 0.0, 0.0),
            (2.0, 1.0, 0.0),
            (4.0, 0.0, 0.0),
            (2.0, 3.0, 0.5),
        ],
        [
            (1.0, -2.0, 0.5),
            (1.2, 0.7, 0.4),
            (-0.8, 0.9, 0.1),
            (-0.8, 0.9, 0.1),
        ],
    ];

    #[test]
    fn quad_centroid_is_the_mean_of_its_two_triangulations() {
        // Irregular quads, non-planar and one concave (a dart), and a
        // triangle given as a quad with its last corner repeated.
        for q in QUADS {
            let p = q.map(|(x, y, z)| DVec3::new(x, y, z));
            let g = polygon(&p, &[0, 1, 2, 3]);
            let v = g.area_vector;
            let across_02 = weighted(&[[p[0], p[1], p[2]], [p[0], p[2], p[3]]], v);
            let across_13 = weighted(&[[p[1], p[2], p[3]], [p[1], p[3], p[0]]], v);
            let want = 0.5 * (across_02 + across_13);
            assert!((g.centroid - want).length() < 1e-14, "{q:?}");
        }
        let p = QUADS[2].map(|(x, y, z)| DVec3::new(x, y, z));
        let g = polygon(&p, &[0, 1, 2, 3]);
        assert!((g.centroid - (p[0] + p[1] + p[2]) / 3.0).length() < 1e-15);
        // A planar quad: its exact centroid.
        let sq = [
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::new(2.0, 0.0, 0.0),
            DVec3::new(1.0, 1.0, 0.0),
            DVec3::new(0.0, 1.0, 0.0),
        ];
        // Trapezoid: the unit square (centroid (0.5, 0.5), area 1) and the
        // triangle (1,0) (2,0) (1,1) (centroid (4/3, 1/3), area 1/2).
        let want = (DVec3::new(0.5, 0.5, 0.0) + 0.5 * DVec3::new(4.0 / 3.0, 1.0 / 3.0, 0.0)) / 1.5;
        assert!((polygon(&sq, &[0, 1, 2, 3]).centroid - want).length() < 1e-15);
    }

    /// Every rotation of `face`, and every rotation of it reversed.
    fn orders(face: &[u32]) -> Vec<Vec<u32>> {
        let n = face.len();
        let mut out = Vec::new();
        for r in 0..n {
            let rotated: Vec<u32> = (0..n).map(|j| face[(j + r) % n]).collect();
            let mut reversed = rotated.clone();
            reversed.reverse();
            out.push(rotated);
            out.push(reversed);
        }
        out
    }

    #[test]
    fn the_centroid_depends_neither_on_the_first_vertex_nor_on_the_winding() {
        // Non-planar quads, and non-planar pentagons and hexagons: the
        // centroid is the same for every order of the same loop; the area
        // vector turns over with the winding and is otherwise the same.
        let mut polys: Vec<Vec<DVec3>> = QUADS
            .iter()
            .map(|q| q.map(|(x, y, z)| DVec3::new(x, y, z)).to_vec())
            .collect();
        for n in [5usize, 6] {
            polys.push(
                (0..n)
                    .map(|j| {
                        let t = j as f64 / n as f64 * std::f64::consts::TAU;
                        DVec3::new(
                            2.0 * t.cos(),
                            t.sin(),
                            0.4 * (3.0 * t).sin() + 0.1 * j as f64,
                        )
                    })
                    .collect(),
            );
        }
        for p in &polys {
            let face: Vec<u32> = (0..p.len() as u32).collect();
            let g0 = polygon(p, &face);
            for order in orders(&face) {
                let g = polygon(p, &order);
                let moved = (g.centroid - g0.centroid).length();
                assert!(moved < 1e-14, "{order:?}: moved {moved:e}");
                let flip = if order[1] == (order[0] + 1) % face.len() as u32 {
                    1.0
                } else {
                    -1.0
                };
                assert!((g.area_vector - flip * g0.area_vector).length() < 1e-14);
            }
        }
        // Not a test that cannot fail: a fan from the first vertex moves a
        // non-planar quad's centroid when the diagonal changes.
        let p = QUADS[0].map(|(x, y, z)| DVec3::new(x, y, z));
        let v = polygon(&p, &[0, 1, 2, 3]).area_vector;
        let fan0 = weighted(&[[p[0], p[1], p[2]], [p[0], p[2], p[3]]], v);
        let fan1 = weighted(&[[p[1], p[2], p[3]], [p[1], p[3], p[0]]], v);
        assert!((fan0 - fan1).length() > 1e-3);
    }

    #[test]
    fn l_shaped_hexagon_centroid_is_area_weighted() {
        // L shape: 2x1 bar plus 1x1 square on top of its left half.
        let p = [
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::new(2.0, 0.0, 0.0),
            DVec3::new(2.0, 1.0, 0.0),
            DVec3::new(1.0, 1.0, 0.0),
            DVec3::new(1.0, 2.0, 0.0),
            DVec3::new(0.0, 2.0, 0.0),
        ];
        let g = polygon(&p, &[0, 1, 2, 3, 4, 5]);
        assert!((g.area() - 3.0).abs() < 1e-14);
        // Centroid: (2*(1,0.5) + 1*(0.5,1.5)) / 3.
        let want = DVec3::new(2.5 / 3.0, 2.5 / 3.0, 0.0);
        assert!((g.centroid - want).length() < 1e-14, "{:?}", g.centroid);
    }
}
