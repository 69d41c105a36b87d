//! Synthetic wings for examples, tests and benchmarks: a flat rectangular
//! plate, and the same plate flapping about the body's forward axis while
//! pitching about its quarter-chord line, posed on demand.

use std::borrow::Cow;
use std::f64::consts::TAU;

use glam::DVec3;

use crate::error::CoreError;
use crate::mesh::{AnimatedMesh, FrameSource, Timing, Topology};

/// A flat rectangular plate in the x-z plane: `nc` quads along the chord (x,
/// leading edge at `x = +chord/4`, trailing edge at `x = -3 chord/4`) and
/// `ns` along the span (z from `root` to `root + span`). The normals point
/// to +y (dorsal up). Returns the topology and the rest positions (m).
pub fn plate(
    chord: f64,
    span: f64,
    root: f64,
    nc: usize,
    ns: usize,
) -> Result<(Topology, Vec<DVec3>), CoreError> {
    if nc == 0 || ns == 0 {
        return Err(CoreError::param(
            "resolution",
            "need at least one panel each way",
        ));
    }
    let mut pos = Vec::with_capacity((nc + 1) * (ns + 1));
    for j in 0..=ns {
        for i in 0..=nc {
            pos.push(DVec3::new(
                chord * (-0.75 + i as f64 / nc as f64),
                0.0,
                root + span * j as f64 / ns as f64,
            ));
        }
    }
    let id = |i: usize, j: usize| (j * (nc + 1) + i) as u32;
    let mut faces = Vec::with_capacity(nc * ns);
    for j in 0..ns {
        for i in 0..nc {
            faces.push(vec![id(i, j), id(i, j + 1), id(i + 1, j + 1), id(i + 1, j)]);
        }
    }
    Ok((Topology::new(pos.len(), &faces)?, pos))
}

/// A rectangular wing flapping sinusoidally: stroke (elevation) angle
/// `phi(t) = phi_amp cos(2 pi t / T)` about the forward (x) axis, and pitch
/// `eta(t) = eta_mean - eta_amp sin(2 pi t / T)` about the spanwise
/// quarter-chord line (positive nose-up). At `t = 0` the wing is at the top
/// of the upstroke; the downstroke takes the first half period.
#[derive(Debug, Clone)]
pub struct FlappingWing {
    /// Rest topology (normals up).
    pub topology: Topology,
    rest: Vec<DVec3>,
    /// Number of frames over one period.
    pub frames: usize,
    /// Period `T` (s).
    pub period: f64,
    /// Stroke amplitude `phi_amp` (rad).
    pub stroke_amplitude: f64,
    /// Mean pitch `eta_mean` (rad).
    pub pitch_mean: f64,
    /// Pitch amplitude `eta_amp` (rad).
    pub pitch_amplitude: f64,
}

impl FlappingWing {
    /// A blackbird-sized wing (chord 6 cm, span 14 cm from a root 2 cm off
    /// the axis, so 16 cm shoulder to tip), `nc x ns` panels, `frames` frames
    /// over an 83 ms wingbeat, stroke amplitude 60 deg, pitch 10 +- 20 deg.
    pub fn blackbird_like(nc: usize, ns: usize, frames: usize) -> Result<FlappingWing, CoreError> {
        let (topology, rest) = plate(0.06, 0.14, 0.02, nc, ns)?;
        Ok(FlappingWing {
            topology,
            rest,
            frames,
            period: 0.083,
            stroke_amplitude: 60f64.to_radians(),
            pitch_mean: 10f64.to_radians(),
            pitch_amplitude: 20f64.to_radians(),
        })
    }

    /// The time base: periodic, `dt = T / frames`.
    #[must_use]
    pub fn timing(&self) -> Timing {
        Timing {
            dt: self.period / self.frames as f64,
            periodic: true,
        }
    }

    /// Pose of a rest point at time `t` (s).
    #[must_use]
    pub fn pose(&self, p: DVec3, t: f64) -> DVec3 {
        self.pose_at(t)(p)
    }

    /// The pose at time `t` (s), as a map from rest points: the angles'
    /// sines and cosines are found once for all the points of a frame.
    fn pose_at(&self, t: f64) -> impl Fn(DVec3) -> DVec3 {
        let w = TAU * t / self.period;
        let phi = self.stroke_amplitude * w.cos();
        let eta = self.pitch_mean - self.pitch_amplitude * w.sin();
        let (se, ce) = eta.sin_cos();
        let (sp, cp) = phi.sin_cos();
        move |p: DVec3| {
            // Pitch about the z axis through the quarter chord (x = 0): nose
            // up.
            let (x, y) = (p.x * ce - p.y * se, p.x * se + p.y * ce);
            // Elevation about the x axis: positive phi lifts the tip
            // (+z -> +y).
            DVec3::new(x, y * cp + p.z * sp, -y * sp + p.z * cp)
        }
    }

    /// Every frame in memory.
    pub fn to_mesh(&self) -> Result<AnimatedMesh, CoreError> {
        let frames = (0..self.frames)
            .map(|k| self.frame(k).into_owned())
            .collect();
        AnimatedMesh::new(self.topology.clone(), frames, self.timing())
    }
}

impl FrameSource for FlappingWing {
    fn frame_count(&self) -> usize {
        self.frames
    }
    fn frame(&self, k: usize) -> Cow<'_, [DVec3]> {
        let mut out = Vec::new();
        self.frame_into(k, &mut out);
        Cow::Owned(out)
    }
    fn frame_into(&self, k: usize, out: &mut Vec<DVec3>) -> bool {
        let t = k as f64 * self.period / self.frames as f64;
        let pose = self.pose_at(t);
        out.clear();
        out.extend(self.rest.iter().map(|&p| pose(p)));
        true
    }
}
