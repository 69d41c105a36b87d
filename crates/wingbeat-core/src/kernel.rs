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

// Indexed loops over fixed-size lanes are what the compiler vectorises.
#![allow(clippy::needless_range_loop)]

use std::f64::consts::{FRAC_PI_2, FRAC_PI_4};

use glam::DVec3;

use crate::coefficients::CoefficientModel;
use crate::geometry::{self, DEGENERATE_AREA};
use crate::kinematics::{Stencil, REST_SPEED};
use crate::model::{ElementRule, Preset};

/// The instruction sets the solver's inner loops are compiled for; the
/// fastest the processor has is chosen at run time. The vector choices use
/// fused multiply-add and give the same bits as each other; the x86-64
/// baseline rounds each product separately, so it agrees with them to
/// rounding, not bit for bit (a test checks both).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Simd {
    /// Whatever the target guarantees: SSE2 on x86-64, without fused
    /// multiply-add; on AArch64, whose baseline has it, with.
    Baseline,
    /// 256-bit vectors, with fused multiply-add.
    #[cfg(target_arch = "x86_64")]
    Avx2,
    /// 512-bit vectors, with fused multiply-add.
    #[cfg(target_arch = "x86_64")]
    Avx512,
}

impl Simd {
    /// Every choice this processor can run, slowest first.
    pub(crate) fn available() -> Vec<Simd> {
        let mut v = vec![Simd::Baseline];
        #[cfg(target_arch = "x86_64")]
        {
            if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
                v.push(Simd::Avx2);
                if std::is_x86_feature_detected!("avx512f") {
                    v.push(Simd::Avx512);
                }
            }
        }
        v
    }

    /// The fastest choice this processor can run.
    pub(crate) fn detect() -> Simd {
        *Simd::available()
            .last()
            .expect("the baseline is always there")
    }
}

/// Faces evaluated together (a multiple of 8, for [`sum`]).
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

/// Taylor coefficients of `asin(t)/t` in `z = t^2`: `(2n)! / (4^n (n!)^2 (2n+1))`.
const ASIN_TAYLOR: [f64; 27] = [
    1.0,
    0.16666666666666666,
    0.075,
    0.044642857142857144,
    0.030381944444444444,
    0.022372159090909092,
    0.017352764423076924,
    0.01396484375,
    0.011551800896139705,
    0.009761609529194078,
    0.008390335809616815,
    0.0073125258735988454,
    0.006447210311889649,
    0.005740037670841924,
    0.005153309682319905,
    0.004660143486915096,
    0.004240907093679363,
    0.003880964558837669,
    0.0035692053938259347,
    0.003297059503473485,
    0.0030578216492580306,
    0.002846178401108942,
    0.00265787063820729,
    0.0024894486782468836,
    0.002338091892111975,
    0.0022014739737101384,
    0.0020776610325181676,
];

/// `asin(s)` for `s` in `[-1, 1]`, one value at a time: the Taylor series
/// on `|s| <= 1/2`, and `pi/2 - 2 asin(sqrt((1-|s|)/2))` above, both with
/// `z <= 1/4`, where 27 terms leave an error below 1e-18. The solver uses
/// [`asin_lanes`], which the tests check equals this bit for bit.
#[cfg(test)]
pub(crate) fn asin<const FMA: bool>(s: f64) -> f64 {
    let a = s.abs();
    let big = a > 0.5;
    let z_big = 0.5 * (1.0 - a);
    let z = if big { z_big } else { a * a };
    let root = z_big.sqrt();
    let t = if big { root } else { a };
    let mut p = ASIN_TAYLOR[26];
    for &c in ASIN_TAYLOR[..26].iter().rev() {
        p = madd::<FMA>(p, z, c);
    }
    let r = t * p;
    let r = if big { FRAC_PI_2 - 2.0 * r } else { r };
    r.copysign(s)
}

/// [`asin`] of every lane, with the polynomial evaluated coefficient by
/// coefficient across the lanes: independent chains side by side instead
/// of one long chain per vector. Each lane's operations, and so its bits,
/// are those of [`asin`].
#[inline(always)]
fn asin_lanes<const FMA: bool>(s: &Lane, out: &mut Lane) {
    let mut z = [0.0; LANES];
    let mut t = [0.0; LANES];
    let mut big = [false; LANES];
    for i in 0..LANES {
        let a = s[i].abs();
        big[i] = a > 0.5;
        let z_big = 0.5 * (1.0 - a);
        z[i] = if big[i] { z_big } else { a * a };
        let root = z_big.sqrt();
        t[i] = if big[i] { root } else { a };
    }
    let mut p = [ASIN_TAYLOR[26]; LANES];
    for &c in ASIN_TAYLOR[..26].iter().rev() {
        for i in 0..LANES {
            p[i] = madd::<FMA>(p[i], z[i], c);
        }
    }
    for i in 0..LANES {
        let r = t[i] * p[i];
        let r = if big[i] { FRAC_PI_2 - 2.0 * r } else { r };
        out[i] = r.copysign(s[i]);
    }
}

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
    /// The lanes' sums (fixed order, see [`sum`]): the 12 force components,
    /// then area, alpha_area, speed_area, moving_area, power, all_area,
    /// vertical_area, ventral_area.
    pub sums: [f64; 20],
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

/// The smallest and largest of `ids`, found once per group for
/// [`prefetch`], which uses them in every frame.
pub(crate) fn id_span(ids: &[u32]) -> Option<(usize, usize)> {
    let &first = ids.first()?;
    let (lo, hi) = ids
        .iter()
        .fold((first, first), |(lo, hi), &v| (lo.min(v), hi.max(v)));
    Some((lo as usize, hi as usize))
}

/// Asks the processor to bring the vertices `ids` of `pos` into cache: the
/// whole run between the smallest and largest (`span`) when it covers at
/// most 64 cache lines (a compact group of faces), else each vertex.
#[inline(always)]
pub(crate) fn prefetch(pos: &[DVec3], ids: &[u32], span: Option<(usize, usize)>) {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::{_mm_prefetch, _MM_HINT_T0};
        let Some((lo, hi)) = span else { return };
        if hi >= pos.len() {
            return;
        }
        let run = &pos[lo..=hi];
        let bytes = std::mem::size_of_val(run);
        if bytes <= 64 * 64 {
            let base = run.as_ptr().cast::<i8>();
            for off in (0..bytes).step_by(64) {
                // SAFETY: `off < bytes`, so the address is inside `run`; a
                // prefetch only hints the cache and reads nothing.
                unsafe { _mm_prefetch::<_MM_HINT_T0>(base.add(off)) };
            }
        } else {
            for &v in ids {
                let p: *const DVec3 = &pos[v as usize];
                // SAFETY: as above, for one vertex in `pos`.
                unsafe { _mm_prefetch::<_MM_HINT_T0>(p.cast::<i8>()) };
            }
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = (pos, ids, span);
}

/// Area, unit normal and centroid of the group's faces (as given to
/// [`Lanes::begin`]) at local frame `l`, whose positions are `pos`.
#[inline(always)]
// `x - x` is the point: it is zero exactly when `x` is finite.
#[allow(clippy::eq_op)]
pub(crate) fn geometry<const FMA: bool>(s: &mut Lanes, faces: &[&[u32]], l: usize, pos: &[DVec3]) {
    let k = slot(l);
    let m = s.m;
    if s.small {
        quads::<FMA>(s, k, m, pos);
    } else {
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
    }
    // Every corner enters its face's centroid, so a non-finite position
    // makes a centroid lane non-finite: `x - x` is then NaN, else zero.
    let (cx, cy, cz, check) = (&s.cx[k], &s.cy[k], &s.cz[k], &mut s.check);
    for i in 0..LANES {
        check[i] += (cx[i] - cx[i]) + (cy[i] - cy[i]) + (cz[i] - cz[i]);
    }
    let (nx, ny, nz, area) = (&mut s.nx[k], &mut s.ny[k], &mut s.nz[k], &mut s.area[k]);
    for i in 0..LANES {
        let a = madd::<FMA>(nx[i], nx[i], madd::<FMA>(ny[i], ny[i], nz[i] * nz[i])).sqrt();
        let ok = a > DEGENERATE_AREA;
        let inv = if ok { 1.0 / a } else { 0.0 };
        nx[i] *= inv;
        ny[i] *= inv;
        nz[i] *= inv;
        area[i] = if ok { a } else { 0.0 };
    }
}

/// Velocity, speed and angle of attack at local frame `l` from the
/// geometry of the frames its stencil `st` reaches.
#[inline(always)]
pub(crate) fn kinematics<const FMA: bool>(
    s: &mut Lanes,
    l: usize,
    st: Stencil,
    p: &KernelParams<'_>,
) {
    let k = slot(l);
    let inv_dt = 1.0 / p.dt;
    let v = p.flight_velocity;
    let o = st.offsets.map(|o| slot((l as isize + o) as usize));
    let w = st.weights.map(|w| w * inv_dt);
    diff_into::<FMA>(&s.cx, o, w, v.x, &mut s.ux[k]);
    diff_into::<FMA>(&s.cy, o, w, v.y, &mut s.uy[k]);
    diff_into::<FMA>(&s.cz, o, w, v.z, &mut s.uz[k]);
    let (nx, ny, nz) = (&s.nx[k], &s.ny[k], &s.nz[k]);
    let (ux, uy, uz) = (&s.ux[k], &s.uy[k], &s.uz[k]);
    let (speed, inv_speed, un, sin_a) = (
        &mut s.speed[k],
        &mut s.inv_speed[k],
        &mut s.un[k],
        &mut s.sin_a[k],
    );
    for i in 0..LANES {
        let sp = madd::<FMA>(ux[i], ux[i], madd::<FMA>(uy[i], uy[i], uz[i] * uz[i])).sqrt();
        let inv_s = if sp > REST_SPEED { 1.0 / sp } else { 0.0 };
        let d = madd::<FMA>(nx[i], ux[i], madd::<FMA>(ny[i], uy[i], nz[i] * uz[i]));
        let sa = (-d * inv_s).clamp(-1.0, 1.0);
        speed[i] = sp;
        inv_speed[i] = inv_s;
        un[i] = d;
        sin_a[i] = sa;
    }
    asin_lanes::<FMA>(&s.sin_a[k], &mut s.alpha[k]);
}

/// Area vectors (into the normal lanes of slot `l`) and centroids of
/// triangles and quads, vectorised: a triangle is a quad whose last two corners coincide,
/// for which the quad formulas reduce to the triangle's. Empty lanes get zero.
#[inline(always)]
fn quads<const FMA: bool>(s: &mut Lanes, l: usize, m: usize, pos: &[DVec3]) {
    // Every lane below `m` (the faces) is written and the rest are zeroed,
    // so the scratch needs no clearing between calls.
    let p = &mut *s.corners;
    assert!(s.max_id < pos.len(), "a face's vertex is not in the frame");
    for (corner, ids) in p.iter_mut().zip(s.corner_ids.iter()) {
        for (i, &id) in ids[..m].iter().enumerate() {
            // SAFETY: `id <= max_id < pos.len()`, checked just above.
            let v = unsafe { *pos.get_unchecked(id as usize) };
            corner[0][i] = v.x;
            corner[1][i] = v.y;
            corner[2][i] = v.z;
        }
        for axis in corner.iter_mut() {
            axis[m..].fill(0.0);
        }
    }
    let [p0, p1, p2, p3] = &*s.corners;
    // One loop over the lanes with plain arithmetic (no closures called
    // through a pointer, which would be compiled apart from the vector
    // paths), so that it vectorises. These are the quad formulas of
    // `geometry::polygon`.
    let (cx, cy, cz) = (&mut s.cx[l], &mut s.cy[l], &mut s.cz[l]);
    let (ax, ay, az) = (&mut s.nx[l], &mut s.ny[l], &mut s.nz[l]);
    for i in 0..LANES {
        let (x0, y0, z0) = (p0[0][i], p0[1][i], p0[2][i]);
        let (x1, y1, z1) = (p1[0][i], p1[1][i], p1[2][i]);
        let (x2, y2, z2) = (p2[0][i], p2[1][i], p2[2][i]);
        let (x3, y3, z3) = (p3[0][i], p3[1][i], p3[2][i]);
        // e20 = p2 - p0, e31 = p3 - p1, e10 = p1 - p0, e30 = p3 - p0.
        let (ex, ey, ez) = (x2 - x0, y2 - y0, z2 - z0);
        let (fx, fy, fz) = (x3 - x1, y3 - y1, z3 - z1);
        let (gx, gy, gz) = (x1 - x0, y1 - y0, z1 - z0);
        let (hx, hy, hz) = (x3 - x0, y3 - y0, z3 - z0);
        // Area vector: half of e20 x e31.
        let vx = 0.5 * (ey * fz - ez * fy);
        let vy = 0.5 * (ez * fx - ex * fz);
        let vz = 0.5 * (ex * fy - ey * fx);
        // Weights of the two triangles (p0 p1 p2) and (p0 p2 p3). The cross
        // products are not fused, so that parallel edges give exactly zero.
        let (k1x, k1y, k1z) = (gy * ez - gz * ey, gz * ex - gx * ez, gx * ey - gy * ex);
        let w1 = madd::<FMA>(k1x, vx, madd::<FMA>(k1y, vy, k1z * vz));
        let (k2x, k2y, k2z) = (ey * hz - ez * hy, ez * hx - ex * hz, ex * hy - ey * hx);
        let w2 = madd::<FMA>(k2x, vx, madd::<FMA>(k2y, vy, k2z * vz));
        let w = w1 + w2;
        let ok = w.abs() > 0.0;
        // One division for the three coordinates: the triangles' centroids
        // are their corner sums over 3, so the weighted mean is
        // `(s1 w1 + s2 w2) / (3 w)`.
        let inv = if ok { 1.0 / (3.0 * w) } else { 0.0 };
        let centroid = |a: f64, b: f64, e: f64, f: f64| {
            if ok {
                madd::<FMA>(a + b + e, w1, (a + e + f) * w2) * inv
            } else {
                (a + b + e + f) * 0.25
            }
        };
        cx[i] = centroid(x0, x1, x2, x3);
        cy[i] = centroid(y0, y1, y2, y3);
        cz[i] = centroid(z0, z1, z2, z3);
        ax[i] = vx;
        ay[i] = vy;
        az[i] = vz;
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
/// counted flags are set by the caller).
#[inline(always)]
pub(crate) fn coefficients(s: &Lanes, l: usize, p: &KernelParams<'_>, out: &mut LaneInputs) {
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
                let ca = (1.0 - sa * sa).max(0.0).sqrt();
                let (cl, cd) = model.eval_sc(s.alpha[l][i], sa, ca);
                out.cl_over_cos[i] = if ca > 1e-300 { cl / ca } else { 0.0 };
                out.cd[i] = cd;
            }
        }
    }
}

/// The four terms for every lane at local frame `l` with stencil `st`,
/// and their sums over the lanes.
#[inline(always)]
pub(crate) fn forces<const FMA: bool, const W: u8>(
    s: &Lanes,
    l: usize,
    st: Stencil,
    inp: &LaneInputs,
    p: &KernelParams<'_>,
    out: &mut FrameOut,
) {
    let inv_dt = 1.0 / p.dt;
    let o = st.offsets.map(|o| slot((l as isize + o) as usize));
    let w = st.weights.map(|w| w * inv_dt);
    let (na, nb, span) = match st.offsets {
        [-1, 1, _] => (l - 1, l + 1, 2.0),
        [0, 1, 2] => (l, l + 1, 1.0),
        _ => (l - 1, l, 1.0),
    };
    let (na, nb, l) = (slot(na), slot(nb), slot(l));
    let inv_span_dt = 1.0 / (span * p.dt);
    let alpha_dot_l = diff::<FMA>(&s.alpha, o, w, 0.0);
    let thesis_pre = p.preset == Preset::Thesis;
    let (gx_l, gy_l, gz_l) = if thesis_pre {
        (
            diff::<FMA>(&s.ux, o, w, 0.0),
            diff::<FMA>(&s.uy, o, w, 0.0),
            diff::<FMA>(&s.uz, o, w, 0.0),
        )
    } else {
        ([0.0; LANES], [0.0; LANES], [0.0; LANES])
    };
    let dun_l = if thesis_pre {
        [0.0; LANES]
    } else {
        diff::<FMA>(&s.un, o, w, 0.0)
    };
    let (nax, nay, naz) = (&s.nx[na], &s.ny[na], &s.nz[na]);
    let (nbx, nby, nbz) = (&s.nx[nb], &s.ny[nb], &s.nz[nb]);
    let (ar, uxl, uyl, uzl) = (&s.area[l], &s.ux[l], &s.uy[l], &s.uz[l]);
    let (nxl, nyl, nzl, spl, isl, sal, all) = (
        &s.nx[l],
        &s.ny[l],
        &s.nz[l],
        &s.speed[l],
        &s.inv_speed[l],
        &s.sin_a[l],
        &s.alpha[l],
    );
    let thesis = p.preset == Preset::Thesis;
    let t = p.terms;
    let (on_l, on_d, on_a, on_r) = (
        f64::from(u8::from(t.lift)),
        f64::from(u8::from(t.drag)),
        f64::from(u8::from(t.added_mass)),
        f64::from(u8::from(t.rotational)),
    );
    let vy = p.flight_velocity.y;
    for i in 0..LANES {
        let area = ar[i];
        // A face that does not count has no force: its area and element
        // size are zeroed (which, times 1, changes no bit of the others).
        let cm = inp.counted[i];
        let am = area * cm;
        let (ux, uy, uz) = (uxl[i], uyl[i], uzl[i]);
        let (nx, ny, nz) = (nxl[i], nyl[i], nzl[i]);
        let speed = spl[i];
        let moving = speed > REST_SPEED;
        let mv = if moving { 1.0 } else { 0.0 };
        let inv_s = isl[i];
        let (xx, xy, xz) = (ux * inv_s, uy * inv_s, uz * inv_s);
        let sa = sal[i];
        let ca = madd::<FMA>(-sa, sa, 1.0).max(0.0).sqrt();
        let inv_c = if ca > 1e-300 { 1.0 / ca } else { 0.0 };
        // n + sin(a) x_v: relative up times cos(a).
        let (yx, yy, yz) = (
            madd::<FMA>(sa, xx, nx),
            madd::<FMA>(sa, xy, ny),
            madd::<FMA>(sa, xz, nz),
        );
        let q = 0.5 * p.rho * speed * speed * am;
        let lift = on_l * mv * inp.cl_over_cos[i] * q;
        let drag = -on_d * inp.cd[i] * q;
        let c2l = inp.c2l[i] * cm;
        let alpha_dot = alpha_dot_l[i];
        let rot = on_r * p.c_rot * p.rho * speed * alpha_dot * c2l;
        let (rx, ry, rz) = if thesis {
            let r = rot * inv_c;
            (r * yx, r * yy, r * yz)
        } else {
            (rot * nx, rot * ny, rot * nz)
        };
        let (ax, ay, az) = if thesis {
            let (gx, gy, gz) = (gx_l[i], gy_l[i], gz_l[i]);
            let acc = madd::<FMA>(gx, gx, madd::<FMA>(gy, gy, gz * gz)).sqrt();
            // (n(a) x n(b)) . (x_v x n)
            let (pax, pay, paz) = (nax[i], nay[i], naz[i]);
            let (pbx, pby, pbz) = (nbx[i], nby[i], nbz[i]);
            let (kx, ky, kz) = (
                pay * pbz - paz * pby,
                paz * pbx - pax * pbz,
                pax * pby - pay * pbx,
            );
            let (zx, zy, zz) = (xy * nz - xz * ny, xz * nx - xx * nz, xx * ny - xy * nx);
            let dot = madd::<FMA>(kx, zx, madd::<FMA>(ky, zy, kz * zz));
            let omega_term = speed * dot * inv_span_dt;
            let k = -FRAC_PI_4 * p.rho * c2l * on_a;
            (
                k * madd::<FMA>(acc, madd::<FMA>(sa, nx, xx), -(omega_term * nx)),
                k * madd::<FMA>(acc, madd::<FMA>(sa, ny, xy), -(omega_term * ny)),
                k * madd::<FMA>(acc, madd::<FMA>(sa, nz, xz), -(omega_term * nz)),
            )
        } else {
            let k = -FRAC_PI_4 * p.rho * c2l * on_a * dun_l[i];
            (k * nx, k * ny, k * nz)
        };
        let f = [
            lift * yx,
            lift * yy,
            lift * yz,
            drag * xx,
            drag * xy,
            drag * xz,
            ax,
            ay,
            az,
            rx,
            ry,
            rz,
        ];
        for (j, v) in f.iter().enumerate() {
            out.f[j][i] = *v;
        }
        let fx = f[0] + f[3] + f[6] + f[9];
        let fy = f[1] + f[4] + f[7] + f[10];
        let fz = f[2] + f[5] + f[8] + f[11];
        out.area[i] = am;
        out.alpha_area[i] = am * mv * all[i];
        out.speed_area[i] = am * speed;
        out.moving_area[i] = am * mv;
        out.power[i] = -madd::<FMA>(fx, ux, madd::<FMA>(fy, uy, fz * uz));
        out.all_area[i] = area;
        out.vertical_area[i] = area * (uy - vy);
        out.ventral_area[i] = if ny < 0.0 { am } else { 0.0 };
    }
    lane_sums::<W>(out);
}

/// The lanes that [`FrameOut::sums`] sums, in its order.
fn summed(out: &FrameOut) -> [&Lane; 20] {
    let f = &out.f;
    [
        &f[0],
        &f[1],
        &f[2],
        &f[3],
        &f[4],
        &f[5],
        &f[6],
        &f[7],
        &f[8],
        &f[9],
        &f[10],
        &f[11],
        &out.area,
        &out.alpha_area,
        &out.speed_area,
        &out.moving_area,
        &out.power,
        &out.all_area,
        &out.vertical_area,
        &out.ventral_area,
    ]
}

/// [`FrameOut::sums`], one lane array at a time.
#[inline(always)]
fn lane_sums<const W: u8>(out: &mut FrameOut) {
    // One array at a time, written out: as a loop over the arrays the
    // compiler vectorises across them, with a gather per element.
    let [a0, a1, a2, a3, a4, a5, a6, a7, a8, a9, a10, a11, a12, a13, a14, a15, a16, a17, a18, a19] =
        summed(out);
    out.sums = [
        sum_wide::<W>(a0),
        sum_wide::<W>(a1),
        sum_wide::<W>(a2),
        sum_wide::<W>(a3),
        sum_wide::<W>(a4),
        sum_wide::<W>(a5),
        sum_wide::<W>(a6),
        sum_wide::<W>(a7),
        sum_wide::<W>(a8),
        sum_wide::<W>(a9),
        sum_wide::<W>(a10),
        sum_wide::<W>(a11),
        sum_wide::<W>(a12),
        sum_wide::<W>(a13),
        sum_wide::<W>(a14),
        sum_wide::<W>(a15),
        sum_wide::<W>(a16),
        sum_wide::<W>(a17),
        sum_wide::<W>(a18),
        sum_wide::<W>(a19),
    ];
}

/// [`sum`] in registers of `W`: 0 for 128 bits (SSE2), 1 for 256 (AVX),
/// 2 for 512 (AVX-512). The same running sums in the same order, so the
/// same bits. `W` above 0 only in the copies of the loops compiled for
/// those instruction sets.
#[inline(always)]
fn sum_wide<const W: u8>(v: &Lane) -> f64 {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::{
            _mm256_add_pd, _mm256_loadu_pd, _mm256_setzero_pd, _mm256_storeu_pd, _mm512_add_pd,
            _mm512_loadu_pd, _mm512_setzero_pd, _mm512_storeu_pd,
        };
        let p = v.as_ptr();
        let mut a = [0.0; 8];
        if W == 2 {
            // SAFETY: W = 2 only where AVX-512F is enabled (see `Simd`); each
            // load reads eight f64s at `8c <= LANES - 8`, inside `v`.
            unsafe {
                let mut acc = _mm512_setzero_pd();
                for c in 0..LANES / 8 {
                    acc = _mm512_add_pd(acc, _mm512_loadu_pd(p.add(8 * c)));
                }
                _mm512_storeu_pd(a.as_mut_ptr(), acc);
            }
            return ((a[0] + a[4]) + (a[2] + a[6])) + ((a[1] + a[5]) + (a[3] + a[7]));
        }
        if W == 1 {
            // SAFETY: W = 1 only where AVX2 is enabled; each load reads four
            // f64s at `8c + 4 <= LANES - 4`, inside `v`.
            unsafe {
                let (mut lo, mut hi) = (_mm256_setzero_pd(), _mm256_setzero_pd());
                for c in 0..LANES / 8 {
                    lo = _mm256_add_pd(lo, _mm256_loadu_pd(p.add(8 * c)));
                    hi = _mm256_add_pd(hi, _mm256_loadu_pd(p.add(8 * c + 4)));
                }
                _mm256_storeu_pd(a.as_mut_ptr(), lo);
                _mm256_storeu_pd(a.as_mut_ptr().add(4), hi);
            }
            return ((a[0] + a[4]) + (a[2] + a[6])) + ((a[1] + a[5]) + (a[3] + a[7]));
        }
    }
    sum(v)
}

/// Sum of a lane in a fixed order: eight running sums (sum `j` takes
/// elements `j`, `j + 8`, ...), then pairs.
#[inline(always)]
pub(crate) fn sum(v: &Lane) -> f64 {
    // Written with SSE2 (every x86-64 has it) because, left to itself, the
    // compiler vectorises the twenty sums of a frame across one another,
    // with a shuffle for every element. Same order, so same bits.
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::{_mm_add_pd, _mm_loadu_pd, _mm_setzero_pd, _mm_storeu_pd};
        let p = v.as_ptr();
        // SAFETY: SSE2 is part of x86-64; each load reads two f64s at
        // `8c + 2j <= LANES - 2`, inside `v`.
        unsafe {
            let mut a = [_mm_setzero_pd(); 4];
            for c in 0..LANES / 8 {
                for (j, a) in a.iter_mut().enumerate() {
                    *a = _mm_add_pd(*a, _mm_loadu_pd(p.add(8 * c + 2 * j)));
                }
            }
            // Lanes of `t`: s0 + s4, s1 + s5; of `u`: s2 + s6, s3 + s7.
            let t = _mm_add_pd(a[0], a[2]);
            let u = _mm_add_pd(a[1], a[3]);
            let mut r = [0.0; 2];
            _mm_storeu_pd(r.as_mut_ptr(), _mm_add_pd(t, u));
            r[0] + r[1]
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        let mut a = [0.0; 8];
        for c in v.chunks_exact(8) {
            for j in 0..8 {
                a[j] += c[j];
            }
        }
        ((a[0] + a[4]) + (a[2] + a[6])) + ((a[1] + a[5]) + (a[3] + a[7]))
    }
}

#[cfg(all(test, target_arch = "x86_64"))]
#[target_feature(enable = "avx2")]
unsafe fn sum_avx2(v: &Lane) -> f64 {
    sum_wide::<1>(v)
}

#[cfg(all(test, target_arch = "x86_64"))]
#[target_feature(enable = "avx2,avx512f")]
unsafe fn sum_avx512(v: &Lane) -> f64 {
    sum_wide::<2>(v)
}

/// [`sum`] one element at a time, for the tests.
#[cfg(test)]
fn sum_scalar(v: &Lane) -> f64 {
    let mut a = [0.0; 8];
    for c in v.chunks_exact(8) {
        for j in 0..8 {
            a[j] += c[j];
        }
    }
    ((a[0] + a[4]) + (a[2] + a[6])) + ((a[1] + a[5]) + (a[3] + a[7]))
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

/// Area, speed, angle of attack and unit normal of lane `i` at frame `l`.
/// Faces counted at local frame `l` when nothing is masked and the elements
/// are square: `counted[i]` is 1 for the first `m` lanes with an area (the
/// others must be zero already). Returns (faces with no area, counted faces
/// at rest).
#[inline(always)]
pub(crate) fn count_plain(s: &Lanes, l: usize, m: usize, counted: &mut Lane) -> (u32, u32) {
    let l = slot(l);
    let (area, speed) = (&s.area[l], &s.speed[l]);
    let (mut zero, mut rest) = (0u32, 0u32);
    for i in 0..m {
        let has = area[i] != 0.0;
        counted[i] = if has { 1.0 } else { 0.0 };
        zero += u32::from(!has);
        rest += u32::from(has && !(speed[i] > REST_SPEED));
    }
    (zero, rest)
}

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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lane_sum_is_the_same_bits_as_one_element_at_a_time() {
        let mut x = 0.3f64;
        for _ in 0..100 {
            let v: Lane = std::array::from_fn(|_| {
                x = (x * 3.9 * (1.0 - x)).clamp(1e-9, 1.0 - 1e-9);
                (x - 0.5) * 10f64.powi((x * 20.0) as i32 - 10)
            });
            assert_eq!(sum(&v).to_bits(), sum_scalar(&v).to_bits());
            #[cfg(target_arch = "x86_64")]
            {
                let levels = Simd::available();
                if levels.contains(&Simd::Avx2) {
                    // SAFETY: AVX2 is present (checked just above).
                    let wide = unsafe { sum_avx2(&v) };
                    assert_eq!(wide.to_bits(), sum_scalar(&v).to_bits());
                }
                if levels.contains(&Simd::Avx512) {
                    // SAFETY: AVX-512F is present (checked just above).
                    let wide = unsafe { sum_avx512(&v) };
                    assert_eq!(wide.to_bits(), sum_scalar(&v).to_bits());
                }
            }
        }
        let ones = [1.0; LANES];
        assert_eq!(sum(&ones), LANES as f64);
    }

    #[test]
    fn polynomial_asin_matches_the_library_to_a_few_ulp() {
        fn check<const FMA: bool>() {
            let mut worst: f64 = 0.0;
            let n = 200_001;
            for k in 0..n {
                let s = -1.0 + 2.0 * k as f64 / (n - 1) as f64;
                let (a, b) = (asin::<FMA>(s), s.asin());
                worst = worst.max((a - b).abs() / b.abs().max(1e-300));
            }
            assert!(worst < 1e-15, "FMA {FMA}: worst relative error {worst:e}");
            let lanes: Lane = std::array::from_fn(|i| -1.0 + 2.0 * i as f64 / (LANES - 1) as f64);
            let mut v = [0.0; LANES];
            asin_lanes::<FMA>(&lanes, &mut v);
            for i in 0..LANES {
                let want = asin::<FMA>(lanes[i]);
                assert_eq!(v[i].to_bits(), want.to_bits(), "FMA {FMA}: lane {i}");
            }
            assert_eq!(asin::<FMA>(0.0), 0.0);
            assert_eq!(asin::<FMA>(1.0), FRAC_PI_2);
            assert_eq!(asin::<FMA>(-1.0), -FRAC_PI_2);
            assert!(asin::<FMA>(1e-300) > 0.0);
        }
        check::<false>();
        check::<true>();
    }
}
