//! Whether a mesh seems to hold both wings.
//!
//! The analysis takes the mesh to be one wing and mirrors it in the
//! sagittal (x-y) plane, `z = 0`, for the both-wings totals and the lift
//! ratio. A mesh that already holds both wings is then counted twice. Its
//! sign: separate pieces of it (faces joined by shared vertices) lie wholly
//! on either side of that plane, each side with a sizeable share of the
//! area, at every frame looked at. One wing does not do that, whatever it
//! does: a plate centred on the plane is one piece, and a wing that
//! revolves about the vertical axis has its pieces on one side at a time.

use glam::DVec3;

use crate::geometry;
use crate::mesh::Topology;

/// Frames looked at, spread evenly over the clip.
const LOOKS: usize = 8;
/// The least share of the area each side must hold, at every frame looked
/// at.
const LEAST_SHARE: f64 = 0.25;

/// The check, fed the frames the solver loads.
pub(crate) struct Sides {
    /// The frames to look at, ascending.
    looks: Vec<usize>,
    /// Each face's piece and how many there are, found at the first look
    /// that needs them.
    piece: Option<(Vec<u32>, usize)>,
    /// The smallest shares of the area in pieces wholly at `z < 0` and
    /// wholly at `z > 0` so far.
    shares: (f64, f64),
    /// Every frame looked at so far had separate pieces holding both sides.
    holds: bool,
    /// The smallest shares of the area of faces whose centroid is at
    /// `z < 0` and at `z > 0` so far.
    across_shares: (f64, f64),
    /// Every frame looked at so far had both sides' faces so held.
    across: bool,
    /// Some frame was looked at.
    looked: bool,
}

impl Sides {
    /// A check over a clip of `frames` frames.
    pub(crate) fn new(frames: usize) -> Sides {
        let looks = (0..LOOKS.min(frames))
            .map(|i| i * frames / LOOKS.min(frames))
            .collect();
        Sides {
            looks,
            piece: None,
            shares: (1.0, 1.0),
            holds: true,
            across_shares: (1.0, 1.0),
            across: true,
            looked: false,
        }
    }

    /// Whether frame `k` is one to look at (while either check still holds).
    pub(crate) fn wants(&self, k: usize) -> bool {
        (self.holds || self.across) && self.looks.binary_search(&k).is_ok()
    }

    /// Looks at one frame's positions (m, analysis frame).
    pub(crate) fn look(&mut self, topology: &Topology, positions: &[DVec3]) {
        if !(self.holds || self.across) {
            return;
        }
        self.looked = true;
        // The cheap test first: some vertex on either side.
        let used = topology.faces().flatten().map(|&v| positions[v as usize].z);
        let (lo, hi) = used.fold((0.0f64, 0.0f64), |(lo, hi), z| (lo.min(z), hi.max(z)));
        if !(lo < 0.0 && hi > 0.0) {
            self.holds = false;
            self.across = false;
            return;
        }
        // Per face: area (m^2) and centroid height z (m).
        let faces: Vec<(f64, f64)> = topology
            .faces()
            .map(|f| {
                let g = geometry::polygon(positions, f);
                (g.area(), g.centroid.z)
            })
            .collect();
        let total: f64 = faces.iter().map(|f| f.0).sum();
        if !(total > 0.0) {
            self.holds = false;
            self.across = false;
            return;
        }
        if self.across {
            let side = |on: fn(f64) -> bool| -> f64 {
                faces.iter().filter(|f| on(f.1)).map(|f| f.0).sum::<f64>() / total
            };
            let (neg, pos) = (side(|z| z < 0.0), side(|z| z > 0.0));
            if neg >= LEAST_SHARE && pos >= LEAST_SHARE {
                self.across_shares = (self.across_shares.0.min(neg), self.across_shares.1.min(pos));
            } else {
                self.across = false;
            }
        }
        if self.holds {
            self.look_pieces(topology, positions, &faces, total);
        }
    }

    /// The separate-pieces check of one frame.
    fn look_pieces(
        &mut self,
        topology: &Topology,
        positions: &[DVec3],
        faces: &[(f64, f64)],
        total: f64,
    ) {
        let (piece, pieces) = self.piece.get_or_insert_with(|| self::pieces(topology));
        let pieces = *pieces;
        if pieces < 2 {
            self.holds = false;
            return;
        }
        // Per piece: area (m^2), lowest and highest z (m).
        let mut area = vec![0.0; pieces];
        let mut z = vec![(f64::INFINITY, f64::NEG_INFINITY); pieces];
        for (f, face) in topology.faces().enumerate() {
            let p = piece[f] as usize;
            area[p] += faces[f].0;
            for &v in face {
                let zv = positions[v as usize].z;
                z[p] = (z[p].0.min(zv), z[p].1.max(zv));
            }
        }
        let side = |on: &dyn Fn((f64, f64)) -> bool| -> f64 {
            let a: f64 = (0..pieces).filter(|&p| on(z[p])).map(|p| area[p]).sum();
            a / total
        };
        let shares = (side(&|(_, hi)| hi < 0.0), side(&|(lo, _)| lo > 0.0));
        if !(shares.0 >= LEAST_SHARE && shares.1 >= LEAST_SHARE) {
            self.holds = false;
            return;
        }
        self.shares = (self.shares.0.min(shares.0), self.shares.1.min(shares.1));
    }

    /// The smallest shares of the area wholly at `z < 0` and wholly at
    /// `z > 0` over the frames looked at, if every one of them had both
    /// sides held by separate pieces (and at least one was looked at).
    pub(crate) fn both(&self) -> Option<(f64, f64)> {
        (self.holds && self.looked).then_some(self.shares)
    }

    /// The smallest shares of the area of faces centred at `z < 0` and at
    /// `z > 0`, if every frame looked at had at least a quarter on each
    /// side but [`Sides::both`] did not find them in separate pieces: one
    /// connected mesh across the sagittal plane.
    pub(crate) fn across(&self) -> Option<(f64, f64)> {
        (self.across && self.looked && self.both().is_none()).then_some(self.across_shares)
    }
}

/// Each face's piece (faces sharing a vertex are in one piece), and how
/// many pieces there are.
fn pieces(topology: &Topology) -> (Vec<u32>, usize) {
    let mut parent: Vec<u32> = (0..topology.vertex_count() as u32).collect();
    fn root(parent: &mut [u32], mut v: u32) -> u32 {
        while parent[v as usize] != v {
            let up = parent[parent[v as usize] as usize];
            parent[v as usize] = up;
            v = up;
        }
        v
    }
    for face in topology.faces() {
        let a = root(&mut parent, face[0]);
        for &v in &face[1..] {
            let b = root(&mut parent, v);
            if a != b {
                parent[b as usize] = a;
            }
        }
    }
    let mut label = vec![u32::MAX; parent.len()];
    let mut pieces = 0;
    let piece = topology
        .faces()
        .map(|face| {
            let r = root(&mut parent, face[0]) as usize;
            if label[r] == u32::MAX {
                label[r] = pieces as u32;
                pieces += 1;
            }
            label[r]
        })
        .collect();
    (piece, pieces)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A square plate (one piece of two triangles) spanning `z0..z1`, in the
    /// x-z plane; its vertices start at `base`.
    fn plate(z0: f64, z1: f64, base: u32) -> (Vec<DVec3>, Vec<Vec<u32>>) {
        let p = vec![
            DVec3::new(0.0, 0.0, z0),
            DVec3::new(0.1, 0.0, z0),
            DVec3::new(0.1, 0.0, z1),
            DVec3::new(0.0, 0.0, z1),
        ];
        let f = vec![
            vec![base, base + 1, base + 2],
            vec![base, base + 2, base + 3],
        ];
        (p, f)
    }

    /// The check over three frames of plates spanning the given z ranges,
    /// moved by `shift(k)` (m, along z) at frame `k`.
    fn moving(plates: &[(f64, f64)], shift: impl Fn(usize) -> f64) -> Option<(f64, f64)> {
        let mut s = Sides::new(3);
        for k in 0..3 {
            let (mut pos, mut faces) = (Vec::new(), Vec::new());
            for &(z0, z1) in plates {
                let (p, f) = plate(z0 + shift(k), z1 + shift(k), pos.len() as u32);
                pos.extend(p);
                faces.extend(f);
            }
            let t = Topology::new(pos.len(), &faces).unwrap();
            if s.wants(k) {
                s.look(&t, &pos);
            }
        }
        s.both()
    }

    fn check(plates: &[(f64, f64)]) -> Option<(f64, f64)> {
        moving(plates, |_| 0.0)
    }

    #[test]
    fn two_wings_either_side_are_seen() {
        let (neg, pos) = check(&[(-0.3, -0.02), (0.02, 0.3)]).expect("both wings");
        assert!((neg - 0.5).abs() < 1e-12 && (pos - 0.5).abs() < 1e-12);
        // A smaller second wing, still over a quarter of the area.
        let (neg, pos) = check(&[(-0.2, -0.02), (0.02, 0.3)]).expect("both wings");
        assert!((neg - 0.18 / 0.46).abs() < 1e-12 && (pos - 0.28 / 0.46).abs() < 1e-12);
    }

    /// The joined check over three frames of the plates.
    fn across(plates: &[(f64, f64)]) -> Option<(f64, f64)> {
        let mut s = Sides::new(3);
        for _ in 0..3 {
            let (mut pos, mut faces) = (Vec::new(), Vec::new());
            for &(z0, z1) in plates {
                let (p, f) = plate(z0, z1, pos.len() as u32);
                pos.extend(p);
                faces.extend(f);
            }
            s.look(&Topology::new(pos.len(), &faces).unwrap(), &pos);
        }
        s.across()
    }

    #[test]
    fn one_piece_across_the_plane_is_seen_apart_from_two_wings() {
        // A plate from z = -0.3 to 0.3 in one piece (a wing joined to its
        // mirror by a body, say): its two triangles' centroids lie at
        // z = -0.1 and z = 0.1, each with half the area.
        let (neg, pos) = across(&[(-0.3, 0.3)]).expect("across");
        assert!((neg - 0.5).abs() < 1e-12 && (pos - 0.5).abs() < 1e-12);
        // Two separate wings are the other warning's, not this one's.
        assert_eq!(across(&[(-0.3, -0.02), (0.02, 0.3)]), None);
        assert!(check(&[(-0.3, -0.02), (0.02, 0.3)]).is_some());
        // A wing whose root crosses a little: its faces' centroids, and so
        // its area, all at z > 0.
        assert_eq!(across(&[(-0.01, 0.3)]), None);
        // Half of a plate across (0.03 m^2) beside a larger plate on the
        // near side (0.088 m^2): 20 % of the area at z < 0, under a quarter.
        assert_eq!(across(&[(-0.3, 0.3), (0.02, 0.9)]), None);
        // With a smaller one beside it (0.048 m^2), 28 %: seen.
        let (neg, _) = across(&[(-0.3, 0.3), (0.02, 0.5)]).expect("across");
        assert!((neg - 0.03 / 0.108).abs() < 1e-12, "{neg}");
        // All on one side.
        assert_eq!(across(&[(0.02, 0.3)]), None);
    }

    #[test]
    fn one_wing_is_not() {
        // One piece across the plane.
        assert_eq!(check(&[(-0.1, 0.1)]), None);
        // Pieces all on one side (feathers of one wing).
        assert_eq!(check(&[(0.02, 0.3), (0.05, 0.2)]), None);
        // A piece across the plane and one beside it.
        assert_eq!(check(&[(-0.1, 0.1), (0.02, 0.3)]), None);
        // A small piece on the far side (under a quarter of the area).
        assert_eq!(check(&[(-0.05, -0.02), (0.02, 0.3)]), None);
        // Both sides held at two frames but not at the third.
        let two = [(-0.3, -0.02), (0.02, 0.3)];
        assert!(moving(&two, |k| if k == 2 { 0.01 } else { 0.0 }).is_some());
        assert_eq!(moving(&two, |k| if k == 2 { 0.5 } else { 0.0 }), None);
    }

    #[test]
    fn every_look_is_spread_over_the_clip() {
        assert_eq!(Sides::new(3).looks, vec![0, 1, 2]);
        assert_eq!(
            Sides::new(80).looks,
            (0..8).map(|i| 10 * i).collect::<Vec<_>>()
        );
        assert_eq!(Sides::new(12).looks, vec![0, 1, 3, 4, 6, 7, 9, 10]);
    }
}
