//! Feathers that overlap are counted once (thesis section 6.4, physics.md):
//! a face is covered when a ray from its centroid along its dorsal normal
//! meets the surface of another group (another feather, or the arm) within
//! `distance`. Only uncovered faces are counted.
//!
//! Each group's surface is a triangle mesh with a bounding volume hierarchy
//! (parry3d); a ray is tested only against groups whose bounding box its
//! segment's box touches. Frames are independent and run in parallel.

use glam::DVec3;
use parry3d_f64::bounding_volume::{Aabb, BoundingVolume};
use parry3d_f64::query::{Ray, RayCast};
use parry3d_f64::shape::TriMesh;
use rayon::prelude::*;
use wingbeat_core::geometry::polygon;
use wingbeat_core::{FaceMask, FrameSource, Topology};

/// Whether each face is uncovered at one frame, given that frame's positions.
#[must_use]
pub fn uncovered(topology: &Topology, positions: &[DVec3], distance: f64) -> Vec<bool> {
    let groups = topology.groups();
    let meshes: Vec<Option<(TriMesh, Aabb)>> = groups
        .iter()
        .map(|g| {
            let mut verts = Vec::new();
            let mut tris = Vec::new();
            for &f in &g.faces {
                let face = topology.face(f as usize);
                let base = verts.len() as u32;
                verts.extend(face.iter().map(|&i| positions[i as usize]));
                for j in 1..face.len() as u32 - 1 {
                    tris.push([base, base + j, base + j + 1]);
                }
            }
            let mesh = TriMesh::new(verts, tris).ok()?;
            let aabb = mesh.local_aabb();
            Some((mesh, aabb))
        })
        .collect();
    (0..topology.face_count())
        .map(|f| {
            let g = polygon(positions, topology.face(f));
            let n = g.normal();
            if n == DVec3::ZERO {
                return true;
            }
            let own = topology.group_of(f);
            let end = g.centroid + n * distance;
            let seg = Aabb::new(g.centroid.min(end), g.centroid.max(end));
            let ray = Ray::new(g.centroid, n);
            !meshes.iter().enumerate().any(|(gi, m)| {
                gi != own
                    && m.as_ref().is_some_and(|(mesh, aabb)| {
                        aabb.intersects(&seg) && mesh.cast_local_ray(&ray, distance, true).is_some()
                    })
            })
        })
        .collect()
}

/// The occlusion mask of every frame: `true` where a face is counted.
#[must_use]
pub fn mask(topology: &Topology, source: &dyn FrameSource, distance: f64) -> FaceMask {
    let n = source.frame_count();
    let frames: Vec<Vec<bool>> = (0..n)
        .into_par_iter()
        .map(|k| uncovered(topology, &source.frame(k), distance))
        .collect();
    let mut m = FaceMask::new(n, topology.face_count(), true);
    for (k, row) in frames.iter().enumerate() {
        for (f, &c) in row.iter().enumerate() {
            if !c {
                m.set(k, f, false);
            }
        }
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lower_of_two_overlapping_plates_is_covered_where_they_overlap() {
        // Two unit squares split into 2 quads each; the upper one (y = 1 mm)
        // overlaps the right half of the lower one.
        let p = vec![
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::new(0.0, 0.0, 1.0),
            DVec3::new(0.5, 0.0, 1.0),
            DVec3::new(0.5, 0.0, 0.0),
            DVec3::new(1.0, 0.0, 1.0),
            DVec3::new(1.0, 0.0, 0.0),
            DVec3::new(0.5, 0.001, 0.0),
            DVec3::new(0.5, 0.001, 1.0),
            DVec3::new(1.5, 0.001, 1.0),
            DVec3::new(1.5, 0.001, 0.0),
        ];
        let faces = vec![vec![0, 1, 2, 3], vec![3, 2, 4, 5], vec![6, 7, 8, 9]];
        let t = Topology::with_groups(
            10,
            &faces,
            vec![("low".into(), vec![0, 1]), ("high".into(), vec![2])],
        )
        .unwrap();
        assert_eq!(uncovered(&t, &p, 0.004), vec![true, false, true]);
        // Beyond the distance, nothing is covered.
        assert_eq!(uncovered(&t, &p, 0.0005), vec![true, true, true]);
    }
}
