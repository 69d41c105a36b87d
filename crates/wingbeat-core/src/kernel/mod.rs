//! The inner loop: [`LANES`] faces at a time, frame after frame, as
//! structure-of-arrays so that the compiler vectorises it.
//!
//! A group's series live in a ring of [`RING`] frames, small enough to stay
//! in the first-level cache: the solver computes the geometry of frame `l`,
//! then the kinematics of frame `l - 2` (whose differences reach at most two
//! frames either way), then the forces of frame `l - 4`.
//!
//! The blade-element frame needs no normalisation for the thesis terms: for
//! unit `n` and `x_v` with `d = n . x_v = -sin(alpha)`, the vectors
//! `n - d x_v`, `x_v - d n` and `x_v x n` all have length `cos(alpha)`, so
//! - `C_L q y_v = (C_L / cos a) q (n + sin(a) x_v)`, and with the thesis curve
//!   `C_L / cos a = 2 A sin a`;
//! - `|dU/dt| cos(a) x_BE = |dU/dt| (x_v + sin(a) n)`;
//! - `omega_BE |U| cos(a) = |U| ((n(a) x n(b)) . (x_v x n)) / (span dt)`.
//!
//! At rest (`|U|` below [`REST_SPEED`]) `x_v` and `sin(a)` are zero, which
//! zeroes every term that needs a flow direction.
#![allow(unsafe_code)]
// Indexed loops over fixed-size lanes are what the compiler vectorises.
#![allow(clippy::needless_range_loop)]

use glam::DVec3;
use std::sync::atomic::{AtomicU8, Ordering};

use crate::coefficients::CoefficientModel;
use crate::kinematics::REST_SPEED;
use crate::model::{ElementRule, Preset};

mod asin;
mod corners;
mod faces;
mod flow;
mod forces;
mod sums;

pub(crate) use faces::{cache_lines, geometry, prefetch};
pub(crate) use flow::kinematics;
pub(crate) use forces::forces;

/// The instruction sets the solver's inner loops are compiled for; the
/// fastest the processor has is chosen at run time. The vector choices use
/// fused multiply-add and give the same bits as each other; the x86-64
/// baseline rounds each product separately, so it agrees with them to
/// rounding, not bit for bit (a test checks both).
///
/// Each vector choice carries its instruction set's token ([`isa`]), which
/// only run-time detection can make: holding one is the proof that the
/// processor has the instructions, so no other code can choose them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Simd {
    /// Whatever the target guarantees: SSE2 on x86-64, without fused
    /// multiply-add; on AArch64, whose baseline has it, with.
    Baseline,
    /// 256-bit vectors, with fused multiply-add.
    #[cfg(target_arch = "x86_64")]
    Avx2(isa::Avx2),
    /// 512-bit vectors, with fused multiply-add.
    #[cfg(target_arch = "x86_64")]
    Avx512(isa::Avx512),
}

/// The instruction sets the kernel's intrinsics need, as tokens: a value of
/// [`isa::Avx2`] or [`isa::Avx512`] exists only where detection found the
/// instructions (their fields are private to this module), and the kernel's
/// functions that reach the intrinsics take one, so calling them is safe.
pub(crate) mod isa {
    /// An instruction set the kernel can be given; `W` is the width of its
    /// lane-sum and gather intrinsics: 0 none, 1 AVX2 (256-bit), 2 AVX-512
    /// (512-bit).
    pub(crate) trait Isa: Copy {
        /// The intrinsics' width: 0, 1 or 2.
        const W: u8;
    }

    /// No intrinsics beyond the target's baseline.
    #[derive(Debug, Clone, Copy, PartialEq, Eq)]
    pub(crate) struct Baseline;

    /// Proof that the processor has AVX2 and FMA.
    #[cfg(target_arch = "x86_64")]
    #[derive(Debug, Clone, Copy, PartialEq, Eq)]
    pub(crate) struct Avx2 {
        _detected: (),
    }

    /// Proof that the processor has AVX-512F, AVX2 and FMA.
    #[cfg(target_arch = "x86_64")]
    #[derive(Debug, Clone, Copy, PartialEq, Eq)]
    pub(crate) struct Avx512 {
        _detected: (),
    }

    #[cfg(target_arch = "x86_64")]
    impl Avx2 {
        /// The token, if this processor has AVX2 and FMA.
        pub(crate) fn detect() -> Option<Avx2> {
            (std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma"))
                .then_some(Avx2 { _detected: () })
        }
    }

    #[cfg(target_arch = "x86_64")]
    impl Avx512 {
        /// The token, if this processor has AVX-512F, AVX2 and FMA.
        pub(crate) fn detect() -> Option<Avx512> {
            (Avx2::detect().is_some() && std::is_x86_feature_detected!("avx512f"))
                .then_some(Avx512 { _detected: () })
        }
    }

    impl Isa for Baseline {
        const W: u8 = 0;
    }
    #[cfg(target_arch = "x86_64")]
    impl Isa for Avx2 {
        const W: u8 = 1;
    }
    #[cfg(target_arch = "x86_64")]
    impl Isa for Avx512 {
        const W: u8 = 2;
    }
}

/// The vector instruction sets the solver can use, in order of width.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum InstructionSet {
    /// The target's baseline (SSE2 on x86-64; NEON on AArch64).
    Baseline,
    /// AVX2 with FMA (256-bit vectors).
    Avx2,
    /// AVX-512F (512-bit vectors).
    Avx512,
}

impl InstructionSet {
    /// Its name as a benchmark or the `WINGBEAT_SIMD` variable spells it
    /// (`baseline`, `avx2`, `avx512`).
    #[must_use]
    pub fn key(self) -> &'static str {
        match self {
            InstructionSet::Baseline => "baseline",
            InstructionSet::Avx2 => "avx2",
            InstructionSet::Avx512 => "avx512",
        }
    }

    /// From [`InstructionSet::key`]'s spelling.
    #[must_use]
    pub fn from_key(key: &str) -> Option<InstructionSet> {
        [
            InstructionSet::Baseline,
            InstructionSet::Avx2,
            InstructionSet::Avx512,
        ]
        .into_iter()
        .find(|s| s.key() == key)
    }
}

/// The widest instruction set the solver may use (`u8::MAX`: any).
static LIMIT: AtomicU8 = AtomicU8::new(u8::MAX);

/// Keeps the solver to `max` and narrower instruction sets from now on
/// (`None`: the widest the processor has), process-wide; for benchmarks
/// that measure a narrower processor's path on a wider one. Results do not
/// change (every path gives the same sums to rounding, and the vector
/// paths the same bits).
pub fn limit_instruction_set(max: Option<InstructionSet>) {
    LIMIT.store(max.map_or(u8::MAX, |s| s as u8), Ordering::Relaxed);
}

/// The environment variable that limits the solver's instruction set for
/// a whole process: `baseline`, `avx2` or `avx512` (for benchmarks; the
/// command line, the Python package, the benchmarks and the profiling
/// example read it at start).
pub const INSTRUCTION_SET_VARIABLE: &str = "WINGBEAT_SIMD";

/// Applies [`INSTRUCTION_SET_VARIABLE`] if it is set: the limit applied,
/// or an error naming the variable and its wrong value.
pub fn limit_instruction_set_from_env() -> Result<Option<InstructionSet>, String> {
    match std::env::var(INSTRUCTION_SET_VARIABLE) {
        Err(_) => Ok(None),
        Ok(key) => match InstructionSet::from_key(&key) {
            Some(set) => {
                limit_instruction_set(Some(set));
                Ok(Some(set))
            }
            None => Err(format!(
                "{INSTRUCTION_SET_VARIABLE}={key}: not one of baseline, avx2, avx512"
            )),
        },
    }
}

/// The instruction set the solver uses on this processor, within
/// [`limit_instruction_set`]'s limit.
#[must_use]
pub fn instruction_set() -> InstructionSet {
    Simd::detect().set()
}

impl Simd {
    fn set(self) -> InstructionSet {
        match self {
            Simd::Baseline => InstructionSet::Baseline,
            #[cfg(target_arch = "x86_64")]
            Simd::Avx2(_) => InstructionSet::Avx2,
            #[cfg(target_arch = "x86_64")]
            Simd::Avx512(_) => InstructionSet::Avx512,
        }
    }

    /// Every choice this processor can run, slowest first.
    pub(crate) fn available() -> Vec<Simd> {
        let mut v = vec![Simd::Baseline];
        #[cfg(target_arch = "x86_64")]
        {
            v.extend(isa::Avx2::detect().map(Simd::Avx2));
            v.extend(isa::Avx512::detect().map(Simd::Avx512));
        }
        v
    }

    /// The fastest choice this processor can run, within the limit.
    pub(crate) fn detect() -> Simd {
        let limit = LIMIT.load(Ordering::Relaxed);
        *Simd::available()
            .iter()
            .rfind(|s| s.set() as u8 <= limit)
            .expect("the baseline is always there")
    }
}

/// Faces evaluated together (a multiple of 8, for the lane sums' eight
/// running sums).
pub(crate) const LANES: usize = 32;
const _: () = assert!(LANES.is_multiple_of(8));

/// `a b + c`: with `FMA` fused (one rounding), else two roundings. The
/// vector copies of the loops are compiled with fused multiply-add, the
/// baseline without (where it is not an instruction, it is a slow library
/// call).
#[inline(always)]
fn madd<const FMA: bool>(a: f64, b: f64, c: f64) -> f64 {
    if FMA {
        a.mul_add(b, c)
    } else {
        a * b + c
    }
}

type Lane = [f64; LANES];

/// Frames kept per group: the geometry of frames `l-7..=l` and the
/// kinematics of `l-9..=l-2` while frame `l` is computed (a power of two).
pub(crate) const RING: usize = 8;

/// The ring slot of local frame `l`.
#[inline(always)]
pub(crate) fn slot(l: usize) -> usize {
    l % RING
}

/// The series of one group of faces over the last [`RING`] frames,
/// `[slot(local frame)][lane]`.
pub(crate) struct Lanes {
    cx: Vec<Lane>,
    cy: Vec<Lane>,
    cz: Vec<Lane>,
    area: Vec<Lane>,
    nx: Vec<Lane>,
    ny: Vec<Lane>,
    nz: Vec<Lane>,
    ux: Vec<Lane>,
    uy: Vec<Lane>,
    uz: Vec<Lane>,
    speed: Vec<Lane>,
    /// `1/|U|` (s/m), or zero at rest.
    inv_speed: Vec<Lane>,
    sin_a: Vec<Lane>,
    alpha: Vec<Lane>,
    un: Vec<Lane>,
    /// Scratch: the corners of the faces at one frame, `[corner][axis][lane]`.
    corners: Box<[[Lane; 3]; 4]>,
    /// The corners' vertex numbers, `[corner][lane]`.
    corner_ids: [[u32; LANES]; 4],
    /// The corners' first coordinates as offsets into the positions seen
    /// as `f64`s (three times the vertex number), every lane filled (the
    /// lanes past `m` repeat lane 0), for the vector gathers; valid only
    /// when `offsets_fit`.
    corner_offsets: [[i32; LANES]; 4],
    /// Every offset, plus 2 for the last coordinate, fits in an `i32`.
    offsets_fit: bool,
    /// `[corner][block]`: the block's eight lanes (`8 block..`, all below
    /// `m`) have consecutive vertices, which are fetched by plain loads.
    runs: [[bool; LANES / 8]; 4],
    /// `[corner][block]`: the same for blocks of four lanes (`4 block..`),
    /// for AVX2.
    runs4: [[bool; LANES / 4]; 4],
    /// The largest of `corner_ids` in the first `m` lanes.
    max_id: usize,
    /// Faces in the group (the first `m` lanes).
    m: usize,
    /// Every face of the group is a triangle or a quad.
    small: bool,
    /// `x - x` summed over every centroid coordinate computed: zero exactly
    /// when all were finite.
    check: Lane,
}

impl Lanes {
    pub(crate) fn new() -> Lanes {
        let z = || vec![[0.0; LANES]; RING];
        Lanes {
            cx: z(),
            cy: z(),
            cz: z(),
            area: z(),
            nx: z(),
            ny: z(),
            nz: z(),
            ux: z(),
            uy: z(),
            uz: z(),
            speed: z(),
            inv_speed: z(),
            sin_a: z(),
            alpha: z(),
            un: z(),
            corners: Box::new([[[0.0; LANES]; 3]; 4]),
            corner_ids: [[0; LANES]; 4],
            corner_offsets: [[0; LANES]; 4],
            offsets_fit: false,
            runs: [[false; LANES / 8]; 4],
            runs4: [[false; LANES / 4]; 4],
            max_id: 0,
            m: 0,
            small: true,
            check: [0.0; LANES],
        }
    }

    /// Starts a group of `faces` (at most [`LANES`]; the other lanes stay
    /// empty, with zero area).
    pub(crate) fn begin(&mut self, faces: &[&[u32]]) {
        self.m = faces.len();
        self.small = faces.iter().all(|f| f.len() <= 4);
        if self.small {
            // The corners' vertex numbers, once for every frame (a triangle
            // repeats its last corner).
            self.max_id = 0;
            for (i, f) in faces.iter().enumerate() {
                for j in 0..4 {
                    let id = f[j.min(f.len() - 1)];
                    self.corner_ids[j][i] = id;
                    self.max_id = self.max_id.max(id as usize);
                }
            }
            self.offsets_fit = self.max_id < (i32::MAX as usize - 2) / 3;
            if self.offsets_fit {
                for (off, ids) in self.corner_offsets.iter_mut().zip(&self.corner_ids) {
                    for i in 0..LANES {
                        // Checked just above: `3 id + 2` fits in an i32.
                        off[i] = 3 * ids[if i < self.m { i } else { 0 }] as i32;
                    }
                }
            }
            let m = self.m;
            let run = |ids: &[u32; LANES], start: usize, len: usize| {
                let block = &ids[start..start + len];
                start + len <= m && block.iter().zip(block[0]..).all(|(&id, want)| id == want)
            };
            for (j, ids) in self.corner_ids.iter().enumerate() {
                for c in 0..LANES / 8 {
                    self.runs[j][c] = run(ids, 8 * c, 8);
                }
                for c in 0..LANES / 4 {
                    self.runs4[j][c] = run(ids, 4 * c, 4);
                }
            }
        }
        self.check = [0.0; LANES];
    }

    /// Whether every position the group's faces used since [`Lanes::begin`]
    /// was finite.
    pub(crate) fn finite(&self) -> bool {
        self.check.iter().all(|&c| c == 0.0)
    }
}

/// What the force loop needs to know of the model and the run.
pub(crate) struct KernelParams<'a> {
    pub rho: f64,
    pub c_rot: f64,
    pub preset: Preset,
    pub element: ElementRule,
    pub coefficients: &'a CoefficientModel,
    pub terms: crate::model::Terms,
    pub flight_velocity: DVec3,
    pub dt: f64,
}

/// Where each quantity is in [`FrameOut::sums`] (and the solver's per-frame
/// totals, which add them up in the same order).
pub(crate) mod sum {
    /// Lift (N), x y z.
    pub const LIFT: usize = 0;
    /// Drag (N), x y z.
    pub const DRAG: usize = 3;
    /// Added mass (N), x y z.
    pub const ADDED_MASS: usize = 6;
    /// Rotational lift (N), x y z.
    pub const ROTATIONAL: usize = 9;
    /// Area of the counted faces (m^2).
    pub const AREA: usize = 12;
    /// Angle of attack times area, moving counted faces (rad m^2).
    pub const ALPHA_AREA: usize = 13;
    /// Speed times area, counted faces (m^3/s).
    pub const SPEED_AREA: usize = 14;
    /// Area of the moving counted faces (m^2).
    pub const MOVING_AREA: usize = 15;
    /// Aerodynamic power (W).
    pub const POWER: usize = 16;
    /// Area of every face, counted or not (m^2).
    pub const ALL_AREA: usize = 17;
    /// Vertical velocity times area, every face (m^3/s).
    pub const VERTICAL_AREA: usize = 18;
    /// Area of counted faces whose dorsal side faces down (m^2).
    pub const VENTRAL_AREA: usize = 19;
    /// How many.
    pub const COUNT: usize = 20;
}

/// Per-face, per-frame outputs of the force loop for one frame.
#[derive(Default)]
pub(crate) struct FrameOut {
    pub f: [Lane; 12],
    pub area: Lane,
    pub alpha_area: Lane,
    pub speed_area: Lane,
    pub moving_area: Lane,
    pub power: Lane,
    pub all_area: Lane,
    pub vertical_area: Lane,
    pub ventral_area: Lane,
    /// The lanes' sums (fixed order, see `sums::sum`), at the positions of
    /// [`sum`].
    pub sums: [f64; sum::COUNT],
}

/// The finite difference `sum_j w_j c[o_j]` of every lane, plus `shift`
/// (summed from the last term to the first).
/// A function, not a closure, so that it is inlined (and vectorised) in
/// each instruction set's copy of the loop; the sum's order is fixed, so
/// every copy gives the same bits.
#[inline(always)]
fn diff<const FMA: bool>(c: &[Lane], o: [usize; 3], w: [f64; 3], shift: f64) -> Lane {
    let mut out = [0.0; LANES];
    diff_into::<FMA>(c, o, w, shift, &mut out);
    out
}

/// [`diff`] into `out`.
#[inline(always)]
fn diff_into<const FMA: bool>(c: &[Lane], o: [usize; 3], w: [f64; 3], shift: f64, out: &mut Lane) {
    let (a, b, e) = (&c[o[0]], &c[o[1]], &c[o[2]]);
    if w[2] == 0.0 {
        // The central difference: its third term is `0 e`, which adds
        // nothing (finiteness is checked on the centroids).
        for i in 0..LANES {
            out[i] = madd::<FMA>(w[0], a[i], madd::<FMA>(w[1], b[i], shift));
        }
    } else {
        for i in 0..LANES {
            let t = madd::<FMA>(w[2], e[i], shift);
            out[i] = madd::<FMA>(w[0], a[i], madd::<FMA>(w[1], b[i], t));
        }
    }
}

/// Scalar inputs that need more than arithmetic, per lane: `C_L / cos a`,
/// `C_D` and the element size `c^2 l`.
pub(crate) struct LaneInputs {
    pub cl_over_cos: Lane,
    pub cd: Lane,
    pub c2l: Lane,
    /// 1 where the face counts (in the group, not masked, not degenerate).
    pub counted: Lane,
}

impl LaneInputs {
    pub(crate) fn new() -> Self {
        LaneInputs {
            cl_over_cos: [0.0; LANES],
            cd: [0.0; LANES],
            c2l: [0.0; LANES],
            counted: [0.0; LANES],
        }
    }
}

/// Coefficients for frame `l` of every lane (the element size and the
/// counted flags are set by the caller). The curves other than the
/// thesis's need `cos a`, which the force loop computes again: handing it
/// over through a lane array was measured slower for the thesis curve.
#[inline(always)]
pub(crate) fn coefficients<const FMA: bool>(
    s: &Lanes,
    l: usize,
    p: &KernelParams<'_>,
    out: &mut LaneInputs,
) {
    let l = slot(l);
    let sin_a = &s.sin_a[l];
    match p.coefficients {
        CoefficientModel::Thesis {
            lift_max,
            drag_half_max,
        } => {
            for i in 0..LANES {
                out.cl_over_cos[i] = 2.0 * lift_max * sin_a[i];
                out.cd[i] = 2.0 * drag_half_max * sin_a[i] * sin_a[i];
            }
        }
        model => {
            for i in 0..LANES {
                let sa = sin_a[i];
                let ca = madd::<FMA>(-sa, sa, 1.0).max(0.0).sqrt();
                let (cl, cd) = model.eval_sc(s.alpha[l][i], sa, ca);
                out.cl_over_cos[i] = if ca > 1e-300 { cl / ca } else { 0.0 };
                out.cd[i] = cd;
            }
        }
    }
}

/// The element size `c^2 l` (m^3) of every lane at frame `l`: `A^(3/2)` for
/// square elements. Strip chords are filled by the caller; this returns the
/// square value as the fallback.
#[inline(always)]
pub(crate) fn square_c2l(s: &Lanes, l: usize, out: &mut Lane) {
    let l = slot(l);
    for i in 0..LANES {
        let a = s.area[l][i];
        out[i] = a * a.sqrt();
    }
}

/// The chord direction `x_BE` of lane `i` at frame `l`, or zero.
#[inline(always)]
pub(crate) fn chord_direction(s: &Lanes, l: usize, i: usize) -> DVec3 {
    let l = slot(l);
    let speed = s.speed[l][i];
    if !(speed > REST_SPEED) {
        return DVec3::ZERO;
    }
    let x_v = DVec3::new(s.ux[l][i], s.uy[l][i], s.uz[l][i]) / speed;
    let n = DVec3::new(s.nx[l][i], s.ny[l][i], s.nz[l][i]);
    (x_v + s.sin_a[l][i] * n).normalize_or_zero()
}

/// The centroid of lane `i` at frame `l`.
#[inline(always)]
pub(crate) fn centroid(s: &Lanes, l: usize, i: usize) -> DVec3 {
    let l = slot(l);
    DVec3::new(s.cx[l][i], s.cy[l][i], s.cz[l][i])
}

/// Faces counted at local frame `l` when nothing is masked and the elements
/// are square: `counted[i]` is 1 for the lanes with an area, else 0 (the
/// lanes past the group's faces have none). Returns (the group's faces with
/// no area, counted faces at rest).
#[inline(always)]
pub(crate) fn count_plain(s: &Lanes, l: usize, counted: &mut Lane) -> (u32, u32) {
    let l = slot(l);
    let (area, speed) = (&s.area[l], &s.speed[l]);
    // Over every lane, so that the loop vectorises: the lanes past `m` have
    // no area, and are taken off the count of faces without area after.
    let (mut zero, mut rest) = (0u32, 0u32);
    for i in 0..LANES {
        let has = area[i] != 0.0;
        counted[i] = if has { 1.0 } else { 0.0 };
        zero += u32::from(!has);
        rest += u32::from(has && !(speed[i] > REST_SPEED));
    }
    (zero - (LANES - s.m) as u32, rest)
}

/// Area, speed, angle of attack and unit normal of lane `i` at frame `l`.
#[inline(always)]
pub(crate) fn state(s: &Lanes, l: usize, i: usize) -> (f64, f64, f64, DVec3) {
    let l = slot(l);
    (
        s.area[l][i],
        s.speed[l][i],
        s.alpha[l][i],
        DVec3::new(s.nx[l][i], s.ny[l][i], s.nz[l][i]),
    )
}
