//! The force stage: the four terms of every lane at one frame, and their
//! sums over the lanes.

use std::f64::consts::FRAC_PI_4;

use super::sums::lane_sums;
use super::{diff, madd, slot, FrameOut, KernelParams, LaneInputs, Lanes, LANES};
use crate::kinematics::{Stencil, REST_SPEED};
use crate::model::Preset;

/// The four terms for every lane at local frame `l` with stencil `st`,
/// and their sums over the lanes.
// About 140 lines, kept whole on purpose: it is the innermost loop body,
// inlined into each instruction-set variant, and its steps (velocity,
// angle of attack, the four terms, the lane sums) share a dozen per-lane
// arrays; as separate functions those would be passed back and forth
// inside the loop the solver spends its time in.
#[inline(always)]
pub(crate) fn forces<const FMA: bool, I: super::isa::Isa>(
    isa: I,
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
    let thesis = p.preset == Preset::Thesis;
    let (gx_l, gy_l, gz_l) = if thesis {
        (
            diff::<FMA>(&s.ux, o, w, 0.0),
            diff::<FMA>(&s.uy, o, w, 0.0),
            diff::<FMA>(&s.uz, o, w, 0.0),
        )
    } else {
        ([0.0; LANES], [0.0; LANES], [0.0; LANES])
    };
    let dun_l = if thesis {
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
    lane_sums(isa, out);
}
