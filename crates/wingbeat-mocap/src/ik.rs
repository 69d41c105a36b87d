//! Inverse kinematics (thesis section 6.3): the rig's seven joint angles
//! fitted frame by frame to the markers, so that the feathered wing can be
//! driven by a user's motion capture.
//!
//! At every frame the fit minimises the squared distances between the rig's
//! virtual markers and the measured ones, both taken relative to the
//! shoulder (so the body-frame shoulder of the rig may differ from the
//! marker's), by Levenberg-Marquardt with a numerical Jacobian, starting
//! from the previous frame's angles (the first frame from a two-bone guess:
//! the humerus toward the wrist, the elbow from the law of cosines). With
//! markers on the shoulder, the wrist and the leading edge, this places the
//! wrist on its marker in the plane of the arm markers and aims the hand
//! along the leading edge, as the thesis's solver does.

use glam::DVec3;
use wingbeat_bird::rig::JointAngles;
use wingbeat_bird::virtual_markers::{MarkerModel, MARKER_NAMES};
use wingbeat_bird::BirdWing;

use crate::marker_set::MarkerSet;
use crate::MocapError;

/// Which rig marker (index into [`MARKER_NAMES`]) is which data marker.
pub type MarkerMap = Vec<(usize, usize)>;

/// Parses `shoulder=Right_Shoulder_Start,wrist=Right_Wrist_Leading_Edge,...`.
pub fn parse_map(spec: &str, set: &MarkerSet) -> Result<MarkerMap, MocapError> {
    let mut map = Vec::new();
    for pair in spec.split(',').map(str::trim).filter(|p| !p.is_empty()) {
        let Some((model, data)) = pair.split_once('=') else {
            return Err(MocapError::Parameter {
                name: "ik",
                message: format!("`{pair}`: write rig_marker=file_marker"),
            });
        };
        let m = MARKER_NAMES
            .iter()
            .position(|n| *n == model.trim())
            .ok_or_else(|| MocapError::Parameter {
                name: "ik",
                message: format!(
                    "`{model}` is not a rig marker; they are {}",
                    MARKER_NAMES.join(", ")
                ),
            })?;
        map.push((m, set.index(data.trim())?));
    }
    if !map.iter().any(|&(m, _)| m == 0) || map.len() < 3 {
        return Err(MocapError::Parameter {
            name: "ik",
            message:
                "map the shoulder and at least two more markers (the wrist and the wingtip, say)"
                    .into(),
        });
    }
    Ok(map)
}

/// The fit.
#[derive(Debug, Clone, PartialEq)]
pub struct IkFit {
    /// Joint angles per frame.
    pub angles: Vec<JointAngles>,
    /// Root-mean-square residual (m) of each mapped marker over the frames,
    /// by rig marker name.
    pub residual_rms_m: Vec<(String, f64)>,
    /// Root-mean-square residual (m) over the mapped markers at each frame.
    pub frame_rms_m: Vec<f64>,
}

fn to_vec(a: &JointAngles) -> [f64; 7] {
    [
        a.shoulder_elevation,
        a.shoulder_protraction,
        a.shoulder_pronation,
        a.elbow,
        a.wrist_extension,
        a.wrist_elevation,
        a.wrist_pronation,
    ]
}

fn from_vec(x: &[f64; 7]) -> JointAngles {
    JointAngles {
        shoulder_elevation: x[0],
        shoulder_protraction: x[1],
        shoulder_pronation: x[2],
        elbow: x[3],
        wrist_extension: x[4],
        wrist_elevation: x[5],
        wrist_pronation: x[6],
    }
}

/// Solves the 7x7 system `a x = b` by Gaussian elimination with pivoting.
#[allow(clippy::needless_range_loop)]
fn solve7(mut a: [[f64; 7]; 7], mut b: [f64; 7]) -> Option<[f64; 7]> {
    for c in 0..7 {
        let p = (c..7).max_by(|&i, &j| a[i][c].abs().total_cmp(&a[j][c].abs()))?;
        if a[p][c].abs() < 1e-300 {
            return None;
        }
        a.swap(c, p);
        b.swap(c, p);
        for r in c + 1..7 {
            let f = a[r][c] / a[c][c];
            for k in c..7 {
                a[r][k] -= f * a[c][k];
            }
            b[r] -= f * b[c];
        }
    }
    let mut x = [0.0; 7];
    for r in (0..7).rev() {
        let s: f64 = (r + 1..7).map(|k| a[r][k] * x[k]).sum();
        x[r] = (b[r] - s) / a[r][r];
    }
    Some(x)
}

/// Levenberg-Marquardt from `x0` on the residuals `residual` gives (a
/// numerical Jacobian, at most 60 steps, each trying up to 8 dampings):
/// the joint angles found, their residuals and the sum of their squares.
fn least_squares(
    x0: [f64; 7],
    residual: impl Fn(&[f64; 7]) -> Vec<f64>,
) -> ([f64; 7], Vec<f64>, f64) {
    let mut cur = x0;
    let mut r = residual(&cur);
    let mut cost: f64 = r.iter().map(|v| v * v).sum();
    let mut lambda = 1e-3;
    for _ in 0..60 {
        // Numerical Jacobian.
        let h = 1e-7;
        let mut jac = vec![[0.0; 7]; r.len()];
        for p in 0..7 {
            let mut xp = cur;
            xp[p] += h;
            let rp = residual(&xp);
            for (row, (a, b)) in jac.iter_mut().zip(rp.iter().zip(&r)) {
                row[p] = (a - b) / h;
            }
        }
        let mut jtj = [[0.0; 7]; 7];
        let mut jtr = [0.0; 7];
        for (row, rv) in jac.iter().zip(&r) {
            for a in 0..7 {
                jtr[a] -= row[a] * rv;
                for b in 0..7 {
                    jtj[a][b] += row[a] * row[b];
                }
            }
        }
        let mut improved = false;
        for _ in 0..8 {
            let mut m = jtj;
            for (d, row) in m.iter_mut().enumerate() {
                row[d] += lambda * (jtj[d][d] + 1e-12);
            }
            let Some(step) = solve7(m, jtr) else { break };
            let mut next = cur;
            for (v, s) in next.iter_mut().zip(step) {
                *v += s;
            }
            let rn = residual(&next);
            let cn: f64 = rn.iter().map(|v| v * v).sum();
            if cn.is_finite() && cn < cost {
                cur = next;
                r = rn;
                let gain = cost - cn;
                cost = cn;
                lambda = (lambda * 0.3).max(1e-12);
                improved = gain > 1e-18;
                break;
            }
            lambda *= 10.0;
        }
        if !improved {
            break;
        }
    }
    (cur, r, cost)
}

/// Fits every frame of `set` (all mapped markers must be present).
pub fn fit(wing: &BirdWing, set: &MarkerSet, map: &MarkerMap) -> Result<IkFit, MocapError> {
    let model = MarkerModel::new(wing)?;
    let shoulder_data = map
        .iter()
        .find(|&&(m, _)| m == 0)
        .expect("parse_map requires the shoulder")
        .1;
    let frames = set.frames();
    let mut angles = Vec::with_capacity(frames);
    let mut frame_rms = Vec::with_capacity(frames);
    let mut sums = vec![0.0; map.len()];
    let residual = |x: &[f64; 7], target: &[DVec3]| -> Vec<f64> {
        let p = model.at(wing, &from_vec(x), 0.0, 0.0);
        let mut r = Vec::with_capacity(3 * map.len());
        for (i, &(m, _)) in map.iter().enumerate() {
            let d = (p[m] - p[0]) - target[i];
            r.extend_from_slice(&[d.x, d.y, d.z]);
        }
        r
    };
    let mut x: Option<[f64; 7]> = None;
    for k in 0..frames {
        let s = set.get(k, shoulder_data).ok_or_else(|| MocapError::Gap {
            marker: set.names[shoulder_data].clone(),
            frame: k,
        })?;
        let target: Vec<DVec3> = map
            .iter()
            .map(|&(_, d)| {
                set.get(k, d).map(|p| p - s).ok_or_else(|| MocapError::Gap {
                    marker: set.names[d].clone(),
                    frame: k,
                })
            })
            .collect::<Result<_, _>>()?;
        let start = x.unwrap_or_else(|| initial_guess(wing, map, &target));
        let (cur, r, cost) = least_squares(start, |x| residual(x, &target));
        for (i, sum) in sums.iter_mut().enumerate() {
            *sum += r[3 * i].powi(2) + r[3 * i + 1].powi(2) + r[3 * i + 2].powi(2);
        }
        frame_rms.push((cost / map.len() as f64).sqrt());
        angles.push(from_vec(&cur));
        x = Some(cur);
    }
    Ok(IkFit {
        angles,
        residual_rms_m: map
            .iter()
            .zip(&sums)
            .map(|(&(m, _), s)| {
                (
                    MARKER_NAMES[m].to_string(),
                    (s / frames.max(1) as f64).sqrt(),
                )
            })
            .collect(),
        frame_rms_m: frame_rms,
    })
}

/// A starting point: the humerus toward the wrist (or elbow) marker, the
/// elbow from the shoulder-wrist distance.
fn initial_guess(wing: &BirdWing, map: &MarkerMap, target: &[DVec3]) -> [f64; 7] {
    let mut a = to_vec(&JointAngles::straight());
    let find = |m: usize| map.iter().position(|&(x, _)| x == m).map(|i| target[i]);
    let b = &wing.model.bones;
    if let Some(w) = find(2).or_else(|| find(3)) {
        let d = w.normalize_or_zero();
        if d != DVec3::ZERO {
            a[0] = d.y.atan2(d.z);
            a[1] = d.x.clamp(-1.0, 1.0).asin();
        }
        if find(2).is_some() {
            let l = w.length();
            let c =
                (b.humerus_m.powi(2) + b.ulna_m.powi(2) - l * l) / (2.0 * b.humerus_m * b.ulna_m);
            a[3] = c.clamp(-1.0, 1.0).acos();
        }
    }
    a
}

/// Angles in degrees, for reports: shoulder elevation, protraction,
/// pronation, elbow, wrist extension, elevation, pronation.
#[must_use]
pub fn degrees(a: &JointAngles) -> [f64; 7] {
    to_vec(a).map(f64::to_degrees)
}
