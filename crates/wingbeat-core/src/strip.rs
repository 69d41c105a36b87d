//! The local chord of a connected surface through a point, along a
//! direction: the element size of [`crate::ElementRule::Strip`].
//!
//! From the face's centroid a line is followed, in the surface, forwards and
//! backwards along the flow direction `x_BE`, crossing from face to face over
//! shared edges (within the face's group) until it leaves the surface at a
//! boundary edge. The chord is the total length of the two walks. For a
//! planar wing this is exactly the wing's chord through the point, whatever
//! the mesh resolution. The rule is for open surfaces (a sheet, as a wing
//! of blade elements is): where the walk comes back to its starting face,
//! as around a thick wing's closed section, there is no chord and the
//! solver uses the square rule (and counts it in the warnings).

use std::collections::HashMap;

use glam::DVec3;

use crate::mesh::Topology;

const NONE: u32 = u32::MAX;

/// Edge adjacency within groups: `neighbour[offset(face) + j]` is the face
/// across edge `j` (from vertex `j` to vertex `j+1`) and that edge's index in
/// the neighbour.
#[derive(Debug, Clone)]
pub(crate) struct Adjacency {
    offsets: Vec<u32>,
    across: Vec<(u32, u32)>,
}

impl Adjacency {
    pub(crate) fn new(topology: &Topology) -> Adjacency {
        let nf = topology.face_count();
        let mut offsets = Vec::with_capacity(nf + 1);
        offsets.push(0u32);
        let mut edges: HashMap<(u32, u32, usize), Vec<(u32, u32)>> = HashMap::new();
        for f in 0..nf {
            let face = topology.face(f);
            let g = topology.group_of(f);
            for j in 0..face.len() {
                let (a, b) = (face[j], face[(j + 1) % face.len()]);
                edges
                    .entry((a.min(b), a.max(b), g))
                    .or_default()
                    .push((f as u32, j as u32));
            }
            offsets.push(offsets[f] + face.len() as u32);
        }
        let mut across = vec![(NONE, NONE); offsets[nf] as usize];
        for list in edges.values() {
            // Only manifold edges (exactly two faces) connect.
            if let [(f1, e1), (f2, e2)] = list[..] {
                across[(offsets[f1 as usize] + e1) as usize] = (f2, e2);
                across[(offsets[f2 as usize] + e2) as usize] = (f1, e1);
            }
        }
        Adjacency { offsets, across }
    }

    fn neighbour(&self, face: usize, edge: usize) -> Option<(usize, usize)> {
        let (f, e) = self.across[self.offsets[face] as usize + edge];
        (f != NONE).then_some((f as usize, e as usize))
    }
}

/// One walk from a point of a face along a direction through the surface,
/// a face at a time, until it leaves the surface at a boundary edge.
struct Walk {
    /// The face it started in.
    start: usize,
    face: usize,
    point: DVec3,
    dir: DVec3,
    /// The edge of `face` the walk came in over.
    entry: Option<usize>,
    /// Length walked so far (m).
    length: f64,
    /// Steps left before the walk is given up (a guard against cycles).
    steps: usize,
    /// The walk came back to its starting face, or ran out of steps: the
    /// surface closes on itself along the flow (a thick wing's section, a
    /// tube), and has no chord there.
    closed: bool,
    /// Still walking.
    active: bool,
}

impl Walk {
    fn new(face: usize, point: DVec3, dir: DVec3, steps: usize) -> Walk {
        Walk {
            start: face,
            face,
            point,
            dir,
            entry: None,
            length: 0.0,
            steps,
            closed: false,
            active: true,
        }
    }

    /// Crosses the current face; false once the walk has ended.
    fn step(&mut self, positions: &[DVec3], topology: &Topology, adjacency: &Adjacency) -> bool {
        if self.steps == 0 {
            self.closed = true;
            return false;
        }
        self.steps -= 1;
        let verts = topology.face(self.face);
        // The face's area vector `v`, not normalised: `d` is projected on
        // its plane as `|v|^2 d - (d . v) v` before it is normalised, and
        // the side of the line an edge's ends fall on needs only the sign of
        // `(v x d) . (a - p)`; this spares the normal's square root and two
        // divisions.
        let v = crate::geometry::area_vector(positions, verts);
        let vv = v.length_squared();
        if !(vv > 0.0 && vv.is_finite()) {
            return false;
        }
        let p = self.point;
        // The direction projected on the face's plane, not normalised: the
        // tests below need only its sense, and the length walked is scaled
        // by its norm afterwards, off the chain of steps.
        let d = self.dir - (self.dir.dot(v) / vv) * v;
        let dd = d.length_squared();
        if !(dd > 1e-200 && dd.is_finite()) {
            return false;
        }
        let e2 = v.cross(d);
        let m = verts.len();
        let mut best: Option<(f64, usize, DVec3)> = None;
        for j in 0..m {
            if Some(j) == self.entry {
                continue;
            }
            let a = positions[verts[j] as usize];
            let b = positions[verts[(j + 1) % m] as usize];
            let (a2, b2) = ((a - p).dot(e2), (b - p).dot(e2));
            if (a2 > 0.0 && b2 > 0.0) || (a2 < 0.0 && b2 < 0.0) || a2 == b2 {
                continue;
            }
            let ab = b - a;
            let s = (a2 / (a2 - b2)).clamp(0.0, 1.0);
            let hit = a + s * ab;
            // `t` is the distance ahead times |d|.
            let t = (hit - p).dot(d);
            // Forward by more than 1e-12 of the edge's length (squared, to
            // spare a square root).
            let ahead = t > 0.0 && t * t > 1e-24 * ab.length_squared().max(1e-24) * dd;
            if ahead && best.is_none_or(|(bt, _, _)| t < bt) {
                best = Some((t, j, hit));
            }
        }
        let Some((t, j, hit)) = best else {
            return false;
        };
        self.length += t / dd.sqrt();
        self.point = hit;
        // Kept near unit length: each projection can only shorten it.
        self.dir = if dd < 1e-8 { d / dd.sqrt() } else { d };
        match adjacency.neighbour(self.face, j) {
            Some((nf, _)) if nf == self.start => {
                self.closed = true;
                false
            }
            Some((nf, ne)) => {
                self.face = nf;
                self.entry = Some(ne);
                true
            }
            None => false,
        }
    }
}

/// Where a local chord is wanted: a face, a point of it (its centroid) and
/// a unit direction in its plane.
#[derive(Debug, Clone, Copy)]
pub(crate) struct ChordStart {
    pub face: usize,
    pub point: DVec3,
    pub dir: DVec3,
}

/// The local chord (m) through each start's point along its direction, or
/// `None` where the walks find no extent or the surface closes on itself
/// along the flow, into `out` (cleared first).
///
/// A chord is a walk forwards plus one backwards; each walk is a chain of
/// dependent steps, so all of them are advanced a step at a time, in turn,
/// which lets the processor overlap the chains.
pub(crate) fn local_chords(
    positions: &[DVec3],
    topology: &Topology,
    adjacency: &Adjacency,
    starts: &[ChordStart],
    out: &mut Vec<Option<f64>>,
) {
    let steps = topology.face_count() + 8;
    let mut walks: Vec<Walk> = starts
        .iter()
        .flat_map(|s| {
            [
                Walk::new(s.face, s.point, s.dir, steps),
                Walk::new(s.face, s.point, -s.dir, steps),
            ]
        })
        .collect();
    let mut active = walks.len();
    while active > 0 {
        active = 0;
        for w in walks.iter_mut().filter(|w| w.active) {
            w.active = w.step(positions, topology, adjacency);
            active += usize::from(w.active);
        }
    }
    out.clear();
    out.extend(walks.chunks_exact(2).map(|pair| {
        let c = pair[0].length + pair[1].length;
        let open = !(pair[0].closed || pair[1].closed);
        (open && c.is_finite() && c > 0.0).then_some(c)
    }));
}

/// [`local_chords`] of one start.
#[cfg(test)]
fn local_chord(
    positions: &[DVec3],
    topology: &Topology,
    adjacency: &Adjacency,
    face: usize,
    point: DVec3,
    dir: DVec3,
) -> Option<f64> {
    let mut out = Vec::new();
    let start = ChordStart { face, point, dir };
    local_chords(positions, topology, adjacency, &[start], &mut out);
    out[0]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A planar rectangle `chord x span` in the x-z plane split into `nc x ns` quads.
    fn plate(chord: f64, span: f64, nc: usize, ns: usize) -> (Topology, Vec<DVec3>) {
        let mut pos = Vec::new();
        for j in 0..=ns {
            for i in 0..=nc {
                pos.push(DVec3::new(
                    chord * i as f64 / nc as f64,
                    0.0,
                    span * j as f64 / ns as f64,
                ));
            }
        }
        let id = |i: usize, j: usize| (j * (nc + 1) + i) as u32;
        let mut faces = Vec::new();
        for j in 0..ns {
            for i in 0..nc {
                // Counter-clockwise seen from +y: normal +y.
                faces.push(vec![id(i, j), id(i, j + 1), id(i + 1, j + 1), id(i + 1, j)]);
            }
        }
        (Topology::new(pos.len(), &faces).unwrap(), pos)
    }

    #[test]
    fn a_surface_closed_along_the_flow_has_no_chord() {
        // A tube about the z axis, `n` quads around and 3 along: every walk
        // along x (in the tube's surface) goes round and comes back.
        let (n, ns, r) = (16, 3, 0.01);
        let mut pos = Vec::new();
        for j in 0..=ns {
            for i in 0..n {
                let a = std::f64::consts::TAU * i as f64 / n as f64;
                pos.push(DVec3::new(r * a.cos(), r * a.sin(), 0.05 * j as f64));
            }
        }
        let id = |i: usize, j: usize| (j * n + i % n) as u32;
        let faces: Vec<Vec<u32>> = (0..ns)
            .flat_map(|j| {
                (0..n).map(move |i| vec![id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)])
            })
            .collect();
        let t = Topology::new(pos.len(), &faces).unwrap();
        let adj = Adjacency::new(&t);
        for f in 0..t.face_count() {
            let g = crate::geometry::polygon(&pos, t.face(f));
            let n = g.normal();
            let dir = (DVec3::X - DVec3::X.dot(n) * n).normalize_or_zero();
            if dir == DVec3::ZERO {
                continue;
            }
            assert_eq!(
                local_chord(&pos, &t, &adj, f, g.centroid, dir),
                None,
                "face {f}"
            );
        }
        // The same strip cut open (one column of quads removed) has chords.
        let open: Vec<Vec<u32>> = faces
            .iter()
            .enumerate()
            .filter(|(f, _)| f % n != n - 1)
            .map(|(_, v)| v.clone())
            .collect();
        let t = Topology::new(pos.len(), &open).unwrap();
        let adj = Adjacency::new(&t);
        let g = crate::geometry::polygon(&pos, t.face(3));
        let n3 = g.normal();
        let dir = (DVec3::X - DVec3::X.dot(n3) * n3).normalize_or_zero();
        let c = local_chord(&pos, &t, &adj, 3, g.centroid, dir).unwrap();
        assert!(c > 0.0 && c < std::f64::consts::TAU * r, "{c}");
    }

    #[test]
    fn chord_of_a_rectangle_does_not_depend_on_resolution() {
        for (nc, ns) in [(1, 1), (4, 3), (10, 7)] {
            let (t, p) = plate(0.06, 0.16, nc, ns);
            let adj = Adjacency::new(&t);
            for f in [0, t.face_count() / 2, t.face_count() - 1] {
                let c = crate::geometry::polygon(&p, t.face(f)).centroid;
                let chord = local_chord(&p, &t, &adj, f, c, DVec3::X).unwrap();
                assert!((chord - 0.06).abs() < 1e-12, "{nc}x{ns} face {f}: {chord}");
                // Oblique direction: chord / cos(angle) while inside the span.
                let dir = DVec3::new(1.0, 0.0, 0.1).normalize();
                let oblique = local_chord(&p, &t, &adj, f, c, dir).unwrap();
                assert!(oblique >= 0.06 - 1e-12);
            }
        }
    }
}
