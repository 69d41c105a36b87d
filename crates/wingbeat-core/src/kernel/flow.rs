//! The kinematics stage: each face's velocity relative to the air, speed
//! and angle of attack at one frame, from the geometry of its neighbours.

use super::asin::asin_lanes;
use super::{diff_into, madd, slot, KernelParams, Lanes, LANES};
use crate::kinematics::{Stencil, REST_SPEED};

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
