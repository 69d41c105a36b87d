//! The typed result of an analysis and its integration over the wingbeat
//! (thesis section 5.6, physics.md "Integration").
//!
//! All forces are of one (the analysed, right) wing in the analysis frame
//! (x forward, y up, z side) unless a name says `both_wings`; both wings are
//! the analysed wing and its mirror image in the sagittal (x-y) plane, so
//! forward and vertical components double and side components cancel.

use glam::DVec3;

use crate::mesh::Timing;
use crate::solver::FaceRecord;

/// One vector per force term (N, or N s for impulses; x forward, y up,
/// z side).
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct TermVectors {
    /// Translational lift (N or N s; x forward, y up, z side).
    pub lift: DVec3,
    /// Translational drag (N or N s; x forward, y up, z side).
    pub drag: DVec3,
    /// Added mass (N or N s; x forward, y up, z side).
    pub added_mass: DVec3,
    /// Rotational lift (N or N s; x forward, y up, z side).
    pub rotational: DVec3,
}

/// The four force terms, by name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Term {
    /// Translational lift.
    Lift,
    /// Translational drag.
    Drag,
    /// Added mass.
    AddedMass,
    /// Rotational lift.
    Rotational,
}

impl Term {
    /// All four, in the thesis's order.
    pub const ALL: [Term; 4] = [Term::Lift, Term::Drag, Term::AddedMass, Term::Rotational];

    /// The name used in files (`lift`, `drag`, `added_mass`, `rotational`).
    #[must_use]
    pub fn key(self) -> &'static str {
        match self {
            Term::Lift => "lift",
            Term::Drag => "drag",
            Term::AddedMass => "added_mass",
            Term::Rotational => "rotational",
        }
    }
}

impl TermVectors {
    /// Sum of the four terms (the terms' unit, N or N s).
    #[must_use]
    pub fn total(&self) -> DVec3 {
        self.lift + self.drag + self.added_mass + self.rotational
    }
    /// One term (N or N s; x forward, y up, z side).
    #[must_use]
    pub fn get(&self, t: Term) -> DVec3 {
        match t {
            Term::Lift => self.lift,
            Term::Drag => self.drag,
            Term::AddedMass => self.added_mass,
            Term::Rotational => self.rotational,
        }
    }
    fn scaled_sum<'a>(items: impl Iterator<Item = (&'a TermVectors, f64)>) -> TermVectors {
        let mut s = TermVectors::default();
        for (t, w) in items {
            s.lift += t.lift * w;
            s.drag += t.drag * w;
            s.added_mass += t.added_mass * w;
            s.rotational += t.rotational * w;
        }
        s
    }
    fn scale(&self, w: f64) -> TermVectors {
        TermVectors::scaled_sum(std::iter::once((self, w)))
    }
}

/// Totals over the wing at one frame.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct FrameTotals {
    /// Frame index.
    pub frame: usize,
    /// Time (s) from the first frame.
    pub time: f64,
    /// Counted area (m^2): faces not occluded and not degenerate.
    pub area: f64,
    /// Area-weighted mean angle of attack (rad) of the counted moving faces.
    pub mean_alpha: f64,
    /// Area-weighted mean speed relative to the air (m/s) of counted faces.
    pub mean_speed: f64,
    /// Force by term (N, one wing).
    pub forces: TermVectors,
    /// Aerodynamic power `-sum F . U` (W, one wing): what the wing does to the air.
    pub power: f64,
    /// Area-weighted mean vertical velocity of the faces relative to the
    /// body (m/s, flight velocity removed). Negative on the downstroke.
    pub vertical_velocity: f64,
    /// Whether this frame is part of the downstroke (`vertical_velocity < 0`).
    pub downstroke: bool,
    /// Number of faces counted.
    pub counted_faces: usize,
}

/// One face group at one frame.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct GroupFrame {
    /// Counted area of the group (m^2).
    pub area: f64,
    /// Area-weighted mean angle of attack (rad) of its counted moving faces.
    pub mean_alpha: f64,
}

/// Per-group totals over the frames, `frames[k * groups + g]`, in the
/// order of the topology's groups.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct GroupSeries {
    /// Number of groups.
    pub groups: usize,
    /// The values.
    pub frames: Vec<GroupFrame>,
}

impl GroupSeries {
    /// Group `g` at frame `k`.
    #[must_use]
    pub fn at(&self, k: usize, g: usize) -> GroupFrame {
        self.frames[k * self.groups + g]
    }
}

/// Things the user should know about the input or the result.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize)]
pub struct Warnings {
    /// Face-frames with (near) zero area: they make no force.
    pub zero_area_face_frames: u64,
    /// Face-frames at rest relative to the air: no translational or rotational force.
    pub rest_face_frames: u64,
    /// Face-frames not counted because a mask (occlusion) excluded them.
    pub occluded_face_frames: u64,
    /// Face-frames where the strip chord could not be found and the square rule was used.
    pub strip_fallback_face_frames: u64,
    /// `(frame, fraction)`: at mid-downstroke this fraction of the counted
    /// area had its dorsal normal pointing down; the winding may be reversed.
    pub ventral_mid_downstroke: Option<(usize, f64)>,
    /// The mesh is a closed surface ([`crate::Topology::is_closed`]): a
    /// thick wing's two surfaces both count.
    pub closed_surface: bool,
    /// `(faces, groups)`: some of the faces form closed pieces, a body say
    /// ([`crate::Topology::closed_pieces`]), whose lift and drag are added
    /// to the wing's; the groups are those made of such faces alone.
    pub closed_pieces: Option<(usize, Vec<String>)>,
    /// `(share at z < 0, share at z > 0)`: the mesh seems to hold both
    /// wings. Separate pieces of it lie wholly on either side of the
    /// sagittal plane `z = 0`, with at least these shares of the area, at
    /// every one of up to eight frames spread over the clip; the both-wings
    /// totals, which mirror the mesh, then count each wing twice.
    pub both_sides: Option<(f64, f64)>,
    /// `(share at z < 0, share at z > 0)` of the area of faces centred on
    /// either side of the sagittal plane, each at least a quarter at every
    /// frame looked at, in one connected mesh (else [`Warnings::both_sides`]
    /// says it): both wings joined by a body, or one wing placed across the
    /// plane. The both-wings totals mirror the mesh and count the far part
    /// twice.
    pub across_plane: Option<(f64, f64)>,
    /// A periodic clip's step from its last frame back to its first is out
    /// of keeping with the steps beside it ([`crate::seam`]): the last frame
    /// repeats the first, or the frames are not one whole period.
    pub periodic_seam: Option<crate::seam::SeamCheck>,
}

impl Warnings {
    /// Human-readable warnings, one string each.
    #[must_use]
    pub fn messages(&self) -> Vec<String> {
        let mut m = Vec::new();
        if self.zero_area_face_frames > 0 {
            m.push(format!(
                "{} face-frames have zero area (degenerate polygons) and make no force",
                self.zero_area_face_frames
            ));
        }
        if self.rest_face_frames > 0 {
            m.push(format!(
                "{} face-frames are at rest relative to the air and make no translational or rotational force",
                self.rest_face_frames
            ));
        }
        if self.strip_fallback_face_frames > 0 {
            m.push(format!(
                "{} face-frames had no strip chord (no flow direction in the face, no surface along it, or a surface that closes on itself along the flow, as a thick wing's section does); the square element was used there",
                self.strip_fallback_face_frames
            ));
        }
        if self.closed_surface {
            m.push(
                "the mesh is a closed surface (no boundary edge): every face is a blade element, so a thick wing's upper and lower surfaces both count and its lift and drag come out about twice what they should; give the wing as a sheet (its mid-surface, or one side)"
                    .into(),
            );
        }
        if let Some((n, groups)) = &self.closed_pieces {
            m.push(format!(
                "{n} of the faces{} form closed pieces with no boundary edge, such as a body or a thick part beside the wing: every face is a blade element, so their lift and drag are added to the wing's; analyse the wing's face groups alone (--groups, or --mesh-name for glTF and USD)",
                if groups.is_empty() {
                    String::new()
                } else {
                    format!(" (the face groups {})", groups.join(", "))
                }
            ));
        }
        if let Some((neg, pos)) = self.both_sides {
            m.push(format!(
                "the mesh seems to hold both wings: separate pieces of it lie on either side of the sagittal plane z = 0 ({:.0}% of the area at z < 0, {:.0}% at z > 0) at every frame looked at; the both-wings figures and the lift ratio take the mesh as one wing and mirror it, so they count each wing twice: analyse one wing, as a mesh of its own or as its face groups alone",
                neg * 100.0,
                pos * 100.0
            ));
        }
        if let Some((neg, pos)) = self.across_plane {
            m.push(format!(
                "the mesh lies across the sagittal plane z = 0 ({:.0}% of its area at z < 0, {:.0}% at z > 0) at every frame looked at: the both-wings figures and the lift ratio mirror the mesh in that plane and count the part across it twice; if it holds both wings (joined by a body, say), analyse one wing's faces alone; if it is one wing, place its root at z = 0 with the wing at z > 0",
                neg * 100.0,
                pos * 100.0
            ));
        }
        match self.periodic_seam {
            Some(crate::seam::SeamCheck::Repeated) => m.push(
                "the last frame repeats the first: the frames of a periodic clip are one period without the repeat (frame N would be frame 0 again), so the period was taken one frame too long and the velocities beside the seam are halved; leave the last frame out"
                    .into(),
            ),
            Some(crate::seam::SeamCheck::Jump(r)) => m.push(format!(
                "the step from the last frame back to the first is {r:.1} times the larger of the steps beside it: the frames may not be one whole period, and the velocities beside the seam are then spurious; give exactly one period, or analyse the frames as an open clip"
            )),
            None => {}
        }
        if let Some((k, frac)) = self.ventral_mid_downstroke {
            m.push(format!(
                "at mid-downstroke (frame {k}) {:.0}% of the wing's area has its normal pointing down: the winding may be reversed (normals should point to the dorsal side); try flipping the normals",
                frac * 100.0
            ));
        }
        m
    }
}

/// Per-face, per-frame fields, stored `[frame * faces + face]`.
#[derive(Debug, Clone, PartialEq)]
pub struct PerFaceFields {
    /// Number of frames.
    pub frames: usize,
    /// Number of faces.
    pub faces: usize,
    /// Area (m^2).
    pub area: Vec<f64>,
    /// Angle of attack (rad); 0 for faces at rest or not counted.
    pub alpha: Vec<f64>,
    /// Speed relative to the air (m/s); 0 for faces not counted.
    pub speed: Vec<f64>,
    /// Whether the face was counted (not occluded, not degenerate).
    pub counted: Vec<bool>,
    /// Force by term (N), zero for faces not counted.
    pub forces: Vec<TermVectors>,
}

impl PerFaceFields {
    pub(crate) fn zeroed(frames: usize, faces: usize) -> Self {
        let n = frames * faces;
        PerFaceFields {
            frames,
            faces,
            area: vec![0.0; n],
            alpha: vec![0.0; n],
            speed: vec![0.0; n],
            counted: vec![false; n],
            forces: vec![TermVectors::default(); n],
        }
    }
    pub(crate) fn store(&mut self, k: usize, f: usize, r: &FaceRecord) {
        let i = k * self.faces + f;
        self.area[i] = r.area;
        self.alpha[i] = r.alpha;
        self.speed[i] = r.speed;
        self.counted[i] = r.counted;
        self.forces[i] = r.forces;
    }
    /// Index of face `f` at frame `k` into the arrays.
    #[must_use]
    pub fn index(&self, k: usize, f: usize) -> usize {
        k * self.faces + f
    }
}

/// The result of analysing one animated wing.
#[derive(Debug, Clone, PartialEq)]
pub struct Analysis {
    /// The time base.
    pub timing: Timing,
    /// Number of faces in the mesh.
    pub faces: usize,
    /// Flight velocity added to every face (m/s).
    pub flight_velocity: DVec3,
    /// Per-frame totals.
    pub frames: Vec<FrameTotals>,
    /// Impulse by term (N s, one wing) over the clip: `sum F dt` for a
    /// periodic clip, the trapezoid rule for an open one.
    pub impulse: TermVectors,
    /// Mean aerodynamic power (W, one wing).
    pub mean_power: f64,
    /// Warnings.
    pub warnings: Warnings,
    /// Per-face fields, if they were asked for.
    pub per_face: Option<PerFaceFields>,
    /// Per-group area and angle of attack at every frame.
    pub groups: GroupSeries,
}

/// Standard gravitational acceleration (m/s^2), the default `g`.
pub const STANDARD_GRAVITY: f64 = 9.81;

/// The bird's weight, for the required impulse and the lift ratio.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Weight {
    /// Body mass (kg).
    pub mass: f64,
    /// Gravitational acceleration (m/s^2), [`STANDARD_GRAVITY`] by default.
    pub g: f64,
}

impl Analysis {
    pub(crate) fn new(
        timing: Timing,
        faces: usize,
        flight_velocity: DVec3,
        frames: Vec<FrameTotals>,
        warnings: Warnings,
        per_face: Option<PerFaceFields>,
    ) -> Analysis {
        let weights = quadrature_weights(frames.len(), timing);
        let impulse = TermVectors::scaled_sum(
            frames
                .iter()
                .map(|f| &f.forces)
                .zip(weights.iter().copied()),
        );
        let duration = timing.duration(frames.len());
        let energy: f64 = frames.iter().zip(&weights).map(|(f, w)| f.power * w).sum();
        Analysis {
            timing,
            faces,
            flight_velocity,
            impulse,
            mean_power: if duration > 0.0 {
                energy / duration
            } else {
                0.0
            },
            frames,
            warnings,
            per_face,
            groups: GroupSeries::default(),
        }
    }

    /// The clip's duration `T` (s): `N dt` if periodic, `(N-1) dt` if not.
    #[must_use]
    pub fn period(&self) -> f64 {
        self.timing.duration(self.frames.len())
    }

    /// Whether the wing beats up and down, so that "downstroke" means
    /// something: the vertical excursion of its area centroid (the mean
    /// vertical velocity integrated over the frames) is at least a quarter
    /// of the wing's size (the square root of its largest counted area).
    /// False for a wing beating in a horizontal stroke plane, whose centroid
    /// moves up and down only a little as it pitches.
    #[must_use]
    pub fn beats_up_and_down(&self) -> bool {
        let (mut y, mut lo, mut hi) = (0.0f64, 0.0f64, 0.0f64);
        for w in self.frames.windows(2) {
            y += 0.5 * (w[0].vertical_velocity + w[1].vertical_velocity) * (w[1].time - w[0].time);
            lo = lo.min(y);
            hi = hi.max(y);
        }
        let size = self
            .frames
            .iter()
            .map(|f| f.area)
            .fold(0.0, f64::max)
            .sqrt();
        hi - lo >= 0.25 * size
    }

    /// Total impulse (N s, one wing).
    #[must_use]
    pub fn total_impulse(&self) -> DVec3 {
        self.impulse.total()
    }

    /// Total impulse of both wings (N s): x and y doubled, z cancelled.
    #[must_use]
    pub fn impulse_both_wings(&self) -> DVec3 {
        both_wings(self.total_impulse())
    }

    /// Mean force by term over the clip (N, one wing).
    #[must_use]
    pub fn mean_force(&self) -> TermVectors {
        self.impulse.scale(1.0 / self.period())
    }

    /// Share of the total vertical impulse made by each term (Figure 6.8),
    /// in the order of [`Term::ALL`]; `None` if the total vertical impulse is zero.
    #[must_use]
    pub fn vertical_shares(&self) -> Option<[f64; 4]> {
        let total = self.total_impulse().y;
        (total != 0.0).then(|| Term::ALL.map(|t| self.impulse.get(t).y / total))
    }

    /// The impulse the weight requires over the clip, `I* = m g T` (N s).
    #[must_use]
    pub fn required_impulse(&self, w: Weight) -> f64 {
        w.mass * w.g * self.period()
    }

    /// Lift ratio `r = 2 I_y / I*` (Eq. 5.33; dimensionless): 1 means the two wings carry
    /// the weight.
    #[must_use]
    pub fn lift_ratio(&self, w: Weight) -> f64 {
        2.0 * self.total_impulse().y / self.required_impulse(w)
    }

    /// Mean aerodynamic power of both wings (W).
    #[must_use]
    pub fn mean_power_both_wings(&self) -> f64 {
        2.0 * self.mean_power
    }
}

/// Mirror a one-wing vector into a both-wing total (same unit, N or N s;
/// the side components cancel).
#[must_use]
pub fn both_wings(v: DVec3) -> DVec3 {
    DVec3::new(2.0 * v.x, 2.0 * v.y, 0.0)
}

/// Weights `w_k` (s) such that `sum f_k w_k` integrates over the clip.
#[must_use]
pub fn quadrature_weights(n: usize, timing: Timing) -> Vec<f64> {
    let mut w = vec![timing.dt; n];
    if !timing.periodic && n > 1 {
        w[0] *= 0.5;
        w[n - 1] *= 0.5;
    }
    w
}
