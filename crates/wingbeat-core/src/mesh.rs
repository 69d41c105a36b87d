//! Animated meshes: a fixed topology of polygons, one position array per
//! frame, and a uniform frame interval.
//!
//! Positions are in metres, in the analysis frame (x forward, y up, z side;
//! see physics.md). A mesh is either in the lab frame (the bird's forward
//! motion is in the positions) or in the body frame (posed about the
//! shoulder); for the body frame the flight velocity is added to every face's
//! velocity by the model (see [`crate::Air`]).

use std::borrow::Cow;

use glam::DVec3;
use rayon::prelude::*;

use crate::error::CoreError;

/// A named set of faces: a feather, a panel, an OBJ group.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FaceGroup {
    /// The group's name (as in the source file, e.g. `primary_9`).
    pub name: String,
    /// Indices of the faces that belong to it, ascending.
    pub faces: Vec<u32>,
}

/// The fixed connectivity of a wing mesh: polygons of any size (three or more
/// vertices) over a vertex array, and named face groups.
///
/// Winding: the right-hand normal of each polygon points to the dorsal
/// (upper) side of the wing.
#[derive(Debug, Clone, PartialEq)]
pub struct Topology {
    vertex_count: usize,
    /// `offsets[i]..offsets[i+1]` indexes `indices` for face `i`.
    offsets: Vec<u32>,
    indices: Vec<u32>,
    face_group: Vec<u32>,
    groups: Vec<FaceGroup>,
    /// No edge is on the boundary (see [`Topology::is_closed`]).
    closed: bool,
    /// See [`Topology::closed_pieces`].
    closed_pieces: Option<(usize, Vec<String>)>,
}

impl Topology {
    /// Builds a topology from polygons (lists of 0-based vertex indices).
    ///
    /// Every face is put in one group named `wing`.
    pub fn new(vertex_count: usize, polygons: &[Vec<u32>]) -> Result<Self, CoreError> {
        let groups = vec![("wing".to_string(), (0..polygons.len() as u32).collect())];
        Self::with_groups(vertex_count, polygons, groups)
    }

    /// Builds a topology with named groups. A face not listed in any group is
    /// put in a group named `ungrouped`; a face listed twice stays in the first.
    pub fn with_groups(
        vertex_count: usize,
        polygons: &[Vec<u32>],
        groups: Vec<(String, Vec<u32>)>,
    ) -> Result<Self, CoreError> {
        if polygons.is_empty() {
            return Err(CoreError::NoFaces);
        }
        let mut offsets = Vec::with_capacity(polygons.len() + 1);
        let mut indices = Vec::new();
        offsets.push(0u32);
        for (face, poly) in polygons.iter().enumerate() {
            if poly.len() < 3 {
                return Err(CoreError::FaceTooSmall {
                    face,
                    count: poly.len(),
                });
            }
            for &v in poly {
                if v as usize >= vertex_count {
                    return Err(CoreError::VertexOutOfRange {
                        face,
                        vertex: v as usize,
                        vertex_count,
                    });
                }
            }
            indices.extend_from_slice(poly);
            offsets.push(indices.len() as u32);
        }
        let unassigned = u32::MAX;
        let mut face_group = vec![unassigned; polygons.len()];
        let mut out_groups: Vec<FaceGroup> = Vec::new();
        for (name, faces) in groups {
            let gi = out_groups.len() as u32;
            let mut kept = Vec::new();
            for f in faces {
                let fi = f as usize;
                if fi >= polygons.len() {
                    return Err(CoreError::param(
                        "groups",
                        format!(
                            "group `{name}` lists face {f}, but there are {} faces",
                            polygons.len()
                        ),
                    ));
                }
                if face_group[fi] == unassigned {
                    face_group[fi] = gi;
                    kept.push(f);
                }
            }
            kept.sort_unstable();
            out_groups.push(FaceGroup { name, faces: kept });
        }
        let rest: Vec<u32> = (0..polygons.len() as u32)
            .filter(|&f| face_group[f as usize] == unassigned)
            .collect();
        if !rest.is_empty() {
            let gi = out_groups.len() as u32;
            for &f in &rest {
                face_group[f as usize] = gi;
            }
            out_groups.push(FaceGroup {
                name: "ungrouped".into(),
                faces: rest,
            });
        }
        out_groups.retain(|g| !g.faces.is_empty());
        // Re-number after dropping empty groups.
        for (gi, g) in out_groups.iter().enumerate() {
            for &f in &g.faces {
                face_group[f as usize] = gi as u32;
            }
        }
        let (edges, boundary) = boundary_edges(&offsets, &indices, vertex_count);
        let closed = edges > 0 && boundary.is_empty();
        let closed_pieces = closed_pieces(
            &in_closed_pieces(&offsets, &indices, vertex_count, &boundary),
            &out_groups,
        );
        Ok(Topology {
            vertex_count,
            offsets,
            indices,
            face_group,
            groups: out_groups,
            closed,
            closed_pieces,
        })
    }

    /// Whether the mesh is a closed surface: every edge is shared by two or
    /// more faces, so it has no boundary. Every face is a blade element, so
    /// a closed mesh of a thick wing counts both its upper and its lower
    /// surface, and its lift and drag come out about twice what they
    /// should (lift and drag do not depend on which way a face's normal
    /// points); the analysis warns of it.
    #[must_use]
    pub fn is_closed(&self) -> bool {
        self.closed
    }

    /// When some but not all of the faces form closed pieces (connected
    /// parts with no boundary edge, such as a body beside a wing): how many
    /// faces, and the face groups made of such faces alone. Every face is a
    /// blade element, so a body's faces add its lift and drag to the
    /// wing's; the analysis warns of it.
    #[must_use]
    pub fn closed_pieces(&self) -> Option<(usize, Vec<String>)> {
        self.closed_pieces.clone()
    }

    /// The boundary: the edges used by one polygon only, as (lower,
    /// higher) vertex pairs in ascending order. Empty for a closed surface.
    #[must_use]
    pub fn boundary_edges(&self) -> Vec<(u32, u32)> {
        boundary_edges(&self.offsets, &self.indices, self.vertex_count).1
    }

    /// Number of vertices every frame must have.
    #[must_use]
    pub fn vertex_count(&self) -> usize {
        self.vertex_count
    }

    /// Number of polygons.
    #[must_use]
    pub fn face_count(&self) -> usize {
        self.offsets.len() - 1
    }

    /// The vertex indices of face `i`.
    #[must_use]
    pub fn face(&self, i: usize) -> &[u32] {
        &self.indices[self.offsets[i] as usize..self.offsets[i + 1] as usize]
    }

    /// Iterator over all faces' vertex index lists.
    pub fn faces(&self) -> impl Iterator<Item = &[u32]> + '_ {
        (0..self.face_count()).map(move |i| self.face(i))
    }

    /// The named face groups.
    #[must_use]
    pub fn groups(&self) -> &[FaceGroup] {
        &self.groups
    }

    /// The index (into [`Topology::groups`]) of the group face `i` belongs to.
    #[must_use]
    pub fn group_of(&self, face: usize) -> usize {
        self.face_group[face] as usize
    }

    /// The faces of the groups named `names` (in any order), renumbered in
    /// their order in this topology, with their groups; the vertices stay
    /// (those no face uses are not read). For a mesh that holds more than
    /// a wing, say both wings as two groups.
    pub fn only_groups(&self, names: &[String]) -> Result<Topology, CoreError> {
        let mut chosen = vec![false; self.groups.len()];
        for name in names {
            let Some(g) = self.groups.iter().position(|g| &g.name == name) else {
                let have: Vec<&str> = self.groups.iter().map(|g| g.name.as_str()).collect();
                return Err(CoreError::param(
                    "groups",
                    format!(
                        "the mesh has no face group `{name}`; it has: {}",
                        have.join(", ")
                    ),
                ));
            };
            chosen[g] = true;
        }
        let kept: Vec<usize> = (0..self.face_count())
            .filter(|&f| chosen[self.group_of(f)])
            .collect();
        let polygons: Vec<Vec<u32>> = kept.iter().map(|&f| self.face(f).to_vec()).collect();
        // Each chosen group's place among the chosen, and its new faces.
        let mut place = vec![usize::MAX; self.groups.len()];
        let mut groups: Vec<(String, Vec<u32>)> = Vec::new();
        for (g, group) in self.groups.iter().enumerate().filter(|&(g, _)| chosen[g]) {
            place[g] = groups.len();
            groups.push((group.name.clone(), Vec::new()));
        }
        for (i, &f) in kept.iter().enumerate() {
            groups[place[self.group_of(f)]].1.push(i as u32);
        }
        Topology::with_groups(self.vertex_count, &polygons, groups)
    }

    /// The same topology with every polygon's winding reversed, which flips
    /// every normal (dorsal becomes ventral).
    #[must_use]
    pub fn flipped(&self) -> Topology {
        let mut t = self.clone();
        for i in 0..self.face_count() {
            let (a, b) = (self.offsets[i] as usize, self.offsets[i + 1] as usize);
            t.indices[a..b].reverse();
        }
        t
    }
}

/// [`Topology::closed_pieces`] from each face's `in_closed_piece` flag.
fn closed_pieces(in_closed_piece: &[bool], groups: &[FaceGroup]) -> Option<(usize, Vec<String>)> {
    let n = in_closed_piece.iter().filter(|&&c| c).count();
    if n == 0 || n == in_closed_piece.len() {
        return None;
    }
    let names = groups
        .iter()
        .filter(|g| g.faces.iter().all(|&f| in_closed_piece[f as usize]))
        .map(|g| g.name.clone())
        .collect();
    Some((n, names))
}

/// For each face, whether its connected piece (faces joined by shared
/// vertices) has none of the `boundary` edges and at least one edge.
fn in_closed_pieces(
    offsets: &[u32],
    indices: &[u32],
    vertex_count: usize,
    boundary: &[(u32, u32)],
) -> Vec<bool> {
    // Union-find over the vertices, by halving.
    let mut up: Vec<u32> = (0..vertex_count as u32).collect();
    fn root(up: &mut [u32], mut v: u32) -> u32 {
        while up[v as usize] != v {
            up[v as usize] = up[up[v as usize] as usize];
            v = up[v as usize];
        }
        v
    }
    for w in offsets.windows(2) {
        let f = &indices[w[0] as usize..w[1] as usize];
        let r = root(&mut up, f[0]);
        for &v in &f[1..] {
            let q = root(&mut up, v);
            up[q as usize] = r;
        }
    }
    let mut open = vec![false; vertex_count];
    for &(a, _) in boundary {
        let r = root(&mut up, a);
        open[r as usize] = true;
    }
    offsets
        .windows(2)
        .map(|w| {
            let f = &indices[w[0] as usize..w[1] as usize];
            // A face whose corners all coincide has no edge, and closes
            // nothing.
            let has_edge = f.iter().any(|&v| v != f[0]);
            has_edge && !open[root(&mut up, f[0]) as usize]
        })
        .collect()
}

/// How many edges the polygons have (edges between two corners that
/// coincide are not edges), and those used by one polygon only, as
/// (lower, higher) vertex pairs in ascending order. The edges are
/// bucketed by their lower vertex (a counting sort, linear in the edges),
/// then each vertex's few higher ends sorted: a mesh's topology is built
/// on every call, so this is part of a call's fixed cost.
fn boundary_edges(
    offsets: &[u32],
    indices: &[u32],
    vertex_count: usize,
) -> (usize, Vec<(u32, u32)>) {
    let each_edge = |f: &mut dyn FnMut(u32, u32)| {
        for w in offsets.windows(2) {
            let p = &indices[w[0] as usize..w[1] as usize];
            for j in 0..p.len() {
                let (a, b) = (p[j], p[(j + 1) % p.len()]);
                if a != b {
                    f(a.min(b), a.max(b));
                }
            }
        }
    };
    // start[v]..start[v + 1]: where vertex v's higher ends go.
    let mut start = vec![0u32; vertex_count + 1];
    each_edge(&mut |a, _| start[a as usize + 1] += 1);
    for v in 0..vertex_count {
        start[v + 1] += start[v];
    }
    let edges = start[vertex_count] as usize;
    let mut fill = start.clone();
    let mut higher = vec![0u32; edges];
    each_edge(&mut |a, b| {
        higher[fill[a as usize] as usize] = b;
        fill[a as usize] += 1;
    });
    let mut once = Vec::new();
    for a in 0..vertex_count {
        let ends = &mut higher[start[a] as usize..start[a + 1] as usize];
        ends.sort_unstable();
        once.extend(
            ends.chunk_by(|x, y| x == y)
                .filter(|run| run.len() == 1)
                .map(|run| (a as u32, run[0])),
        );
    }
    (edges, once)
}

/// The time base of an animation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Timing {
    /// Interval between frames (s). Must be positive and finite.
    pub dt: f64,
    /// `true`: the N frames span exactly one period `T = N dt` (frame N would
    /// equal frame 0) and differences wrap around. `false`: an open clip,
    /// differentiated one-sidedly at its ends, spanning `(N-1) dt`.
    pub periodic: bool,
}

impl Timing {
    /// Checks that `dt` is a positive finite number.
    pub fn validate(&self) -> Result<(), CoreError> {
        if self.dt.is_finite() && self.dt > 0.0 {
            Ok(())
        } else {
            Err(CoreError::BadInterval(self.dt))
        }
    }

    /// The duration (s) the clip represents: `N dt` if periodic, else `(N-1) dt`.
    #[must_use]
    pub fn duration(&self, frames: usize) -> f64 {
        if self.periodic {
            frames as f64 * self.dt
        } else {
            frames.saturating_sub(1) as f64 * self.dt
        }
    }
}

/// Anything that can give the vertex positions (m, analysis frame) of frame
/// `k` on demand: an in-memory [`AnimatedMesh`], or a rig posed as a function
/// of time.
pub trait FrameSource: Sync {
    /// Number of frames.
    fn frame_count(&self) -> usize;
    /// Vertex positions (m) of frame `k` (`k < frame_count()`); the slice has
    /// the topology's vertex count.
    fn frame(&self, k: usize) -> Cow<'_, [DVec3]>;
    /// For a source that poses its frames: writes frame `k` into `out`
    /// (replacing what it held) and returns true, so that the solver can
    /// reuse its buffers from one block of frames to the next instead of
    /// allocating every frame. A source that holds its frames (whose
    /// [`FrameSource::frame`] borrows) returns false, the default, and
    /// leaves `out` alone.
    fn frame_into(&self, k: usize, out: &mut Vec<DVec3>) -> bool {
        let _ = (k, out);
        false
    }
    /// Whether the source holds every frame in memory already (its
    /// [`FrameSource::frame`] borrows), so that the solver may take many
    /// frames at a time without holding copies of them. False, the
    /// default, for a source that poses or reads its frames on demand.
    fn holds_frames(&self) -> bool {
        false
    }
}

/// An animated mesh's polygons, time base and frames, wherever the frames
/// are: held by an [`AnimatedMesh`] (`(&mesh).into()`), or posed or read
/// from a file on demand by another [`FrameSource`].
#[derive(Clone, Copy)]
pub struct MeshFrames<'a> {
    /// The polygons and groups.
    pub topology: &'a Topology,
    /// The frames' vertex positions (m, analysis frame).
    pub source: &'a dyn FrameSource,
    /// The time base.
    pub timing: Timing,
}

impl MeshFrames<'_> {
    /// Number of frames.
    #[must_use]
    pub fn frame_count(&self) -> usize {
        self.source.frame_count()
    }

    /// Vertex positions (m) of frame `k`, borrowed from a mesh that holds
    /// them.
    #[must_use]
    pub fn positions(&self, k: usize) -> Cow<'_, [DVec3]> {
        self.source.frame(k)
    }
}

impl<'a> From<&'a AnimatedMesh> for MeshFrames<'a> {
    fn from(mesh: &'a AnimatedMesh) -> Self {
        MeshFrames {
            topology: &mesh.topology,
            source: mesh,
            timing: mesh.timing,
        }
    }
}

/// A mesh with fixed topology and one position array per frame, all in
/// memory.
#[derive(Debug, Clone)]
pub struct AnimatedMesh {
    /// The polygons and groups.
    pub topology: Topology,
    /// `positions[k * V + v]`: position (m) of vertex `v` at frame `k`.
    positions: Vec<DVec3>,
    frames: usize,
    /// The time base.
    pub timing: Timing,
}

impl AnimatedMesh {
    /// Builds an animated mesh, checking every frame's vertex count and that
    /// every coordinate is finite, that there are at least three frames and
    /// that the frame interval is positive.
    pub fn new(
        topology: Topology,
        frames: Vec<Vec<DVec3>>,
        timing: Timing,
    ) -> Result<Self, CoreError> {
        let v = topology.vertex_count();
        for (k, f) in frames.iter().enumerate() {
            if f.len() != v {
                return Err(CoreError::FrameVertexCount {
                    frame: k,
                    got: f.len(),
                    expected: v,
                });
            }
        }
        let n = frames.len();
        let positions: Vec<DVec3> = frames.into_iter().flatten().collect();
        Self::from_flat(topology, positions, n, timing)
    }

    /// Builds an animated mesh from a flat array `positions[k * V + v]`.
    pub fn from_flat(
        topology: Topology,
        positions: Vec<DVec3>,
        frames: usize,
        timing: Timing,
    ) -> Result<Self, CoreError> {
        timing.validate()?;
        let v = topology.vertex_count();
        if positions.len() != frames * v {
            return Err(CoreError::FrameVertexCount {
                frame: positions.len() / v.max(1),
                got: positions.len() % v.max(1),
                expected: v,
            });
        }
        if frames < 3 {
            return Err(CoreError::TooFewFrames(frames));
        }
        // The first non-finite position, in order, found in parallel.
        const CHUNK: usize = 1 << 16;
        let bad = positions
            .par_chunks(CHUNK)
            .enumerate()
            .find_map_first(|(c, chunk)| {
                chunk
                    .iter()
                    .position(|p| !p.is_finite())
                    .map(|j| CHUNK * c + j)
            });
        if let Some(i) = bad {
            let value = positions[i]
                .to_array()
                .into_iter()
                .find(|x| !x.is_finite())
                .expect("a non-finite coordinate");
            return Err(CoreError::NonFinite {
                frame: i / v,
                vertex: i % v,
                value,
            });
        }
        Ok(AnimatedMesh {
            topology,
            positions,
            frames,
            timing,
        })
    }

    /// Number of frames.
    #[must_use]
    pub fn frame_count(&self) -> usize {
        self.frames
    }

    /// Positions (m) of frame `k`.
    #[must_use]
    pub fn positions(&self, k: usize) -> &[DVec3] {
        let v = self.topology.vertex_count();
        &self.positions[k * v..(k + 1) * v]
    }

    /// Every frame's positions, flat: `[k * V + v]`.
    #[must_use]
    pub fn flat_positions(&self) -> &[DVec3] {
        &self.positions
    }

    /// The same mesh with every vertex mapped by `f` (e.g. a rigid motion).
    #[must_use]
    pub fn map_positions(&self, f: impl Fn(DVec3) -> DVec3) -> AnimatedMesh {
        AnimatedMesh {
            topology: self.topology.clone(),
            positions: self.positions.iter().map(|&p| f(p)).collect(),
            frames: self.frames,
            timing: self.timing,
        }
    }

    /// The same mesh with its topology replaced (same vertex count). It
    /// takes the mesh, so that its positions are moved, not copied.
    pub fn with_topology(self, topology: Topology) -> Result<AnimatedMesh, CoreError> {
        if topology.vertex_count() != self.topology.vertex_count() {
            return Err(CoreError::FrameVertexCount {
                frame: 0,
                got: self.topology.vertex_count(),
                expected: topology.vertex_count(),
            });
        }
        Ok(AnimatedMesh { topology, ..self })
    }

    /// The same periodic mesh started at frame `start` (frames rotated).
    #[must_use]
    pub fn rotated_start(&self, start: usize) -> AnimatedMesh {
        let v = self.topology.vertex_count();
        let mut positions = Vec::with_capacity(self.positions.len());
        for k in 0..self.frames {
            let src = (k + start) % self.frames;
            positions.extend_from_slice(&self.positions[src * v..(src + 1) * v]);
        }
        AnimatedMesh {
            topology: self.topology.clone(),
            positions,
            frames: self.frames,
            timing: self.timing,
        }
    }
}

impl FrameSource for AnimatedMesh {
    fn frame_count(&self) -> usize {
        self.frames
    }
    fn frame(&self, k: usize) -> Cow<'_, [DVec3]> {
        Cow::Borrowed(self.positions(k))
    }
    fn holds_frames(&self) -> bool {
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn boundary_edges_are_those_of_a_plain_sort() {
        // Quads, triangles, a pentagon, a repeated face, a face with two
        // coinciding corners, in no particular order.
        let polys: Vec<Vec<u32>> = vec![
            vec![0, 1, 5, 4],
            vec![1, 2, 6, 5],
            vec![9, 8, 4, 5],
            vec![2, 3, 7],
            vec![2, 7, 6],
            vec![3, 11, 10, 7, 7],
            vec![6, 7, 10, 9, 5],
            vec![0, 1, 5, 4],
        ];
        let offsets: Vec<u32> = std::iter::once(0)
            .chain(polys.iter().scan(0, |s, p| {
                *s += p.len() as u32;
                Some(*s)
            }))
            .collect();
        let indices: Vec<u32> = polys.concat();
        let mut all = Vec::new();
        for p in &polys {
            for j in 0..p.len() {
                let (a, b) = (p[j], p[(j + 1) % p.len()]);
                if a != b {
                    all.push((a.min(b), a.max(b)));
                }
            }
        }
        all.sort_unstable();
        let once: Vec<(u32, u32)> = all
            .chunk_by(|a, b| a == b)
            .filter(|r| r.len() == 1)
            .map(|r| r[0])
            .collect();
        assert_eq!(boundary_edges(&offsets, &indices, 12), (all.len(), once));
    }

    #[test]
    fn the_first_non_finite_position_in_order_is_named() {
        // Three frames of 50,000 vertices: the search goes in chunks of
        // 65,536 in parallel, and two bad positions lie in different ones.
        let topology = Topology::new(50_000, &[vec![0, 1, 2]]).unwrap();
        let mut p = vec![DVec3::ONE; 150_000];
        p[2 * 50_000 + 7].y = f64::NAN;
        p[50_000 + 40_000].z = f64::INFINITY;
        let timing = Timing {
            dt: 0.01,
            periodic: true,
        };
        match AnimatedMesh::from_flat(topology.clone(), p.clone(), 3, timing) {
            Err(CoreError::NonFinite {
                frame: 1,
                vertex: 40_000,
                value,
            }) => assert_eq!(value, f64::INFINITY),
            other => panic!("{other:?}"),
        }
        p[50_000 + 40_000].z = 1.0;
        assert!(matches!(
            AnimatedMesh::from_flat(topology.clone(), p.clone(), 3, timing),
            Err(CoreError::NonFinite {
                frame: 2,
                vertex: 7,
                ..
            })
        ));
        p[2 * 50_000 + 7].y = 1.0;
        assert!(AnimatedMesh::from_flat(topology, p, 3, timing).is_ok());
    }
}
