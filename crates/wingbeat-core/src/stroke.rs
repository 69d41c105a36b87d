//! A rigid wing driven by stroke, deviation and pitch angles, the way
//! insect-flight work describes a wingbeat.
//!
//! A point `p` of the planform (in the wing's frame of [`crate::planform`]:
//! span +z from the hinge, leading edge +x, dorsal +y, pitch axis the z
//! axis) is posed in the body frame (x forward, y up, z to the right wing) as
//!
//! ```text
//! p_body = hinge + Rz(-beta) Ry(phi) Rx(-theta) Rz(eta) p
//! ```
//!
//! applied right to left: first the pitch `eta` about the span axis
//! (positive leading edge up), then the deviation `theta` out of the stroke
//! plane (positive tip up, away from the plane on its dorsal side), then the
//! stroke `phi` in the stroke plane about its normal (positive sweeps the
//! tip forward), then the stroke plane's inclination `beta` about the side
//! axis (0: a horizontal stroke plane, as in hovering; positive tilts the
//! front of the stroke down, so the forward stroke is also a downstroke;
//! 90 degrees: a vertical stroke plane whose positive stroke points the tip
//! down). `Rk(a)` is the right-handed rotation by `a` about axis `k`. With
//! `eta = 0` the chord lies in the stroke plane; a hovering wing pitches
//! through 90 degrees (chord normal to the stroke plane) as it reverses.
//!
//! All angles are in radians here; scenario files give them in degrees.

use std::borrow::Cow;
use std::f64::consts::TAU;

use glam::{DQuat, DVec3};

use crate::curves::Curve;
use crate::error::CoreError;
use crate::mesh::{FrameSource, Timing, Topology};
use crate::planform::Planform;

/// One angle over a wingbeat, as a function of the phase `p = f t`.
#[derive(Debug, Clone, PartialEq)]
pub enum AngleSeries {
    /// `mean + 2 pi revolutions p + sum_n (cos[n-1] cos(2 pi n p) + sin[n-1]
    /// sin(2 pi n p))` (rad). `revolutions` whole turns per wingbeat make a
    /// revolving wing (a stroke at constant rate when the series is empty).
    Harmonic {
        /// Mean (rad).
        mean: f64,
        /// Whole turns per wingbeat (0 for a reciprocating stroke).
        revolutions: i32,
        /// Cosine amplitudes of harmonics 1, 2, ... (rad).
        cos: Vec<f64>,
        /// Sine amplitudes of harmonics 1, 2, ... (rad).
        sin: Vec<f64>,
    },
    /// Berman & Wang (2007) stroke: `mean + amplitude / asin(K) asin(K
    /// sin(2 pi p))`, `0 <= K <= 1`: a sinusoid as `K -> 0`, a triangle
    /// wave at `K = 1`.
    BermanWangStroke {
        /// Mean (rad); Berman & Wang's is 0.
        mean: f64,
        /// `phi_m` (rad).
        amplitude: f64,
        /// `K` (-).
        k: f64,
    },
    /// Berman & Wang (2007) pitch: `mean + amplitude / tanh(C) tanh(C
    /// sin(2 pi p + phase))`, `C >= 0`: a sinusoid as `C -> 0`, a square
    /// wave as `C -> infinity`.
    BermanWangPitch {
        /// `eta_0` (rad).
        mean: f64,
        /// `eta_m` (rad).
        amplitude: f64,
        /// `C` (-).
        c: f64,
        /// `Phi` (rad).
        phase: f64,
    },
    /// Berman & Wang (2007) deviation: `mean + amplitude cos(2 pi N p +
    /// phase)`.
    BermanWangDeviation {
        /// `theta_0` (rad).
        mean: f64,
        /// `theta_m` (rad).
        amplitude: f64,
        /// `N`, deviation cycles per wingbeat (1 or 2 for a figure of eight).
        n: u32,
        /// `Phi_theta` (rad).
        phase: f64,
    },
    /// A sampled time series through a periodic cubic Hermite curve (values
    /// in rad, keys at phases `t f` in `[0, 1)`).
    Samples(Curve),
}

impl AngleSeries {
    /// A constant angle (rad).
    #[must_use]
    pub fn constant(v: f64) -> AngleSeries {
        AngleSeries::Harmonic {
            mean: v,
            revolutions: 0,
            cos: Vec::new(),
            sin: Vec::new(),
        }
    }

    /// Checks the parameters; `name` is the field errors name.
    pub fn validate(&self, name: &str) -> Result<(), CoreError> {
        let finite = |what: &str, v: f64| {
            if v.is_finite() {
                Ok(())
            } else {
                Err(CoreError::field(
                    &format!("{name}.{what}"),
                    format!("must be a finite number, got {v:?}"),
                ))
            }
        };
        match self {
            AngleSeries::Harmonic { mean, cos, sin, .. } => {
                finite("mean_deg", *mean)?;
                for (i, v) in cos.iter().enumerate() {
                    finite(&format!("cos_deg[{i}]"), *v)?;
                }
                for (i, v) in sin.iter().enumerate() {
                    finite(&format!("sin_deg[{i}]"), *v)?;
                }
            }
            AngleSeries::BermanWangStroke { mean, amplitude, k } => {
                finite("mean_deg", *mean)?;
                finite("amplitude_deg", *amplitude)?;
                if !(0.0..=1.0).contains(k) {
                    return Err(CoreError::field(
                        &format!("{name}.k"),
                        format!("Berman & Wang's K must be in 0..1, got {k:?}"),
                    ));
                }
            }
            AngleSeries::BermanWangPitch {
                mean,
                amplitude,
                c,
                phase,
            } => {
                finite("mean_deg", *mean)?;
                finite("amplitude_deg", *amplitude)?;
                finite("phase_deg", *phase)?;
                if !(c.is_finite() && *c >= 0.0) {
                    return Err(CoreError::field(
                        &format!("{name}.c"),
                        format!("Berman & Wang's C must be zero or positive, got {c:?}"),
                    ));
                }
            }
            AngleSeries::BermanWangDeviation {
                mean,
                amplitude,
                n,
                phase,
            } => {
                finite("mean_deg", *mean)?;
                finite("amplitude_deg", *amplitude)?;
                finite("phase_deg", *phase)?;
                if *n == 0 {
                    return Err(CoreError::field(
                        &format!("{name}.n"),
                        "the deviation's cycles per wingbeat N must be 1 or more",
                    ));
                }
            }
            AngleSeries::Samples(_) => {}
        }
        Ok(())
    }

    /// The angle (rad) at phase `p` (any real; the series is periodic in p
    /// but for whole revolutions).
    #[must_use]
    pub fn at(&self, p: f64) -> f64 {
        let w = TAU * p;
        match self {
            AngleSeries::Harmonic {
                mean,
                revolutions,
                cos,
                sin,
            } => {
                let mut v = mean + f64::from(*revolutions) * w;
                for (n, a) in cos.iter().enumerate() {
                    v += a * ((n + 1) as f64 * w).cos();
                }
                for (n, b) in sin.iter().enumerate() {
                    v += b * ((n + 1) as f64 * w).sin();
                }
                v
            }
            AngleSeries::BermanWangStroke { mean, amplitude, k } => {
                let s = w.sin();
                // The K -> 0 limit is the sinusoid; below 1e-6 the
                // difference is under 1e-13 of the amplitude.
                let shape = if *k < 1e-6 {
                    s
                } else {
                    (k * s).clamp(-1.0, 1.0).asin() / k.asin()
                };
                mean + amplitude * shape
            }
            AngleSeries::BermanWangPitch {
                mean,
                amplitude,
                c,
                phase,
            } => {
                let s = (w + phase).sin();
                let shape = if *c < 1e-6 {
                    s
                } else {
                    (c * s).tanh() / c.tanh()
                };
                mean + amplitude * shape
            }
            AngleSeries::BermanWangDeviation {
                mean,
                amplitude,
                n,
                phase,
            } => mean + amplitude * (f64::from(*n) * w + phase).cos(),
            AngleSeries::Samples(c) => c.at(p),
        }
    }
}

/// Stroke, deviation and pitch at one instant (rad).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StrokeAngles {
    /// Stroke `phi` (rad).
    pub stroke: f64,
    /// Deviation `theta` (rad).
    pub deviation: f64,
    /// Pitch `eta` (rad).
    pub pitch: f64,
}

/// How the wing moves.
#[derive(Debug, Clone, PartialEq)]
pub struct StrokeKinematics {
    /// Wingbeat frequency `f` (Hz).
    pub frequency: f64,
    /// Frames over one wingbeat.
    pub frames: usize,
    /// Stroke-plane inclination `beta` (rad).
    pub stroke_plane: f64,
    /// The hinge (wing root joint) in the body frame (m).
    pub hinge: DVec3,
    /// Stroke `phi(p)`.
    pub stroke: AngleSeries,
    /// Deviation `theta(p)`.
    pub deviation: AngleSeries,
    /// Pitch `eta(p)`.
    pub pitch: AngleSeries,
}

impl StrokeKinematics {
    /// Checks every parameter, naming it as a scenario field under `motion`.
    pub fn validate(&self) -> Result<(), CoreError> {
        if !(self.frequency.is_finite() && self.frequency > 0.0) {
            return Err(CoreError::field(
                "motion.frequency_hz",
                format!("must be a positive number, got {:?}", self.frequency),
            ));
        }
        if !(3..=100_000).contains(&self.frames) {
            return Err(CoreError::field(
                "motion.frames",
                format!("must be 3..100000, got {}", self.frames),
            ));
        }
        if !self.stroke_plane.is_finite() {
            return Err(CoreError::field(
                "motion.stroke_plane_deg",
                "must be a finite number",
            ));
        }
        if !self.hinge.is_finite() {
            return Err(CoreError::field("motion.hinge_m", "must be finite"));
        }
        self.stroke.validate("motion.stroke")?;
        self.deviation.validate("motion.deviation")?;
        self.pitch.validate("motion.pitch")
    }

    /// The angles at time `t` (s).
    #[must_use]
    pub fn angles(&self, t: f64) -> StrokeAngles {
        let p = t * self.frequency;
        StrokeAngles {
            stroke: self.stroke.at(p),
            deviation: self.deviation.at(p),
            pitch: self.pitch.at(p),
        }
    }

    /// The rotation from the wing's frame to the body frame at time `t` (s).
    #[must_use]
    pub fn rotation(&self, t: f64) -> DQuat {
        let a = self.angles(t);
        DQuat::from_rotation_z(-self.stroke_plane)
            * DQuat::from_rotation_y(a.stroke)
            * DQuat::from_rotation_x(-a.deviation)
            * DQuat::from_rotation_z(a.pitch)
    }

    /// The periodic time base: `dt = 1 / (f frames)`.
    #[must_use]
    pub fn timing(&self) -> Timing {
        Timing {
            dt: 1.0 / (self.frequency * self.frames as f64),
            periodic: true,
        }
    }

    /// Time of frame `k` (s).
    #[must_use]
    pub fn time(&self, k: usize) -> f64 {
        k as f64 / (self.frequency * self.frames as f64)
    }
}

/// A rigid planform moved by [`StrokeKinematics`], posed on demand.
#[derive(Debug, Clone)]
pub struct AngleDrivenWing {
    /// The planform.
    pub planform: Planform,
    /// The flat mesh's topology (one face group, `wing`).
    pub topology: Topology,
    rest: Vec<DVec3>,
    /// The motion.
    pub kinematics: StrokeKinematics,
}

impl AngleDrivenWing {
    /// Tessellates `planform` into `chordwise x spanwise` panels and checks
    /// the kinematics.
    pub fn new(
        planform: Planform,
        chordwise: usize,
        spanwise: usize,
        kinematics: StrokeKinematics,
    ) -> Result<AngleDrivenWing, CoreError> {
        kinematics.validate()?;
        let (topology, rest) = planform.tessellate(chordwise, spanwise)?;
        Ok(AngleDrivenWing {
            planform,
            topology,
            rest,
            kinematics,
        })
    }

    /// The flat planform in the wing's frame (m).
    #[must_use]
    pub fn rest(&self) -> &[DVec3] {
        &self.rest
    }

    /// The body-frame position of wing-frame point `p` at time `t` (s).
    #[must_use]
    pub fn pose(&self, p: DVec3, t: f64) -> DVec3 {
        self.kinematics.hinge + self.kinematics.rotation(t) * p
    }

    /// Analyses the wingbeat, posing each frame as the solver needs it.
    pub fn analyze(
        &self,
        options: &crate::solver::SolveOptions,
    ) -> Result<crate::analysis::Analysis, CoreError> {
        crate::solver::analyze_with(
            &self.topology,
            self,
            self.kinematics.timing(),
            options,
            None,
        )
    }

    /// Every frame in memory.
    pub fn to_mesh(&self) -> Result<crate::mesh::AnimatedMesh, CoreError> {
        let frames = (0..self.frame_count())
            .map(|k| self.frame(k).into_owned())
            .collect();
        crate::mesh::AnimatedMesh::new(self.topology.clone(), frames, self.kinematics.timing())
    }

    /// Mean speed (m/s) over the wingbeat of the pitch axis at the radius of
    /// the second moment of area, from the exact angular velocity sampled at
    /// the frames: the usual reference speed of a hovering wing.
    #[must_use]
    pub fn mean_speed_at_r2(&self) -> f64 {
        let r2 = self.planform.moments().r2;
        let k = &self.kinematics;
        let n = k.frames;
        let h = 1e-6 / k.frequency;
        let at = |t: f64| k.rotation(t) * DVec3::new(0.0, 0.0, r2);
        (0..n)
            .map(|i| {
                let t = k.time(i);
                ((at(t + h) - at(t - h)) / (2.0 * h)).length()
            })
            .sum::<f64>()
            / n as f64
    }
}

impl FrameSource for AngleDrivenWing {
    fn frame_count(&self) -> usize {
        self.kinematics.frames
    }
    fn frame(&self, k: usize) -> Cow<'_, [DVec3]> {
        let mut out = Vec::new();
        self.frame_into(k, &mut out);
        Cow::Owned(out)
    }
    fn frame_into(&self, k: usize, out: &mut Vec<DVec3>) -> bool {
        let t = self.kinematics.time(k);
        let q = self.kinematics.rotation(t);
        let h = self.kinematics.hinge;
        out.clear();
        out.extend(self.rest.iter().map(|&p| h + q * p));
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn berman_wang_shapes_have_their_limits() {
        let s = |k: f64| AngleSeries::BermanWangStroke {
            mean: 0.0,
            amplitude: 1.0,
            k,
        };
        for p in [0.0, 0.1, 0.25, 0.4, 0.8] {
            let sin = (TAU * p).sin();
            assert!((s(0.0).at(p) - sin).abs() < 1e-15);
            assert!((s(1e-4).at(p) - sin).abs() < 1e-8);
            // K = 1: a triangle wave, 4p on the first quarter.
            let tri = (2.0 / std::f64::consts::PI) * sin.asin();
            assert!((s(1.0).at(p) - tri).abs() < 1e-12);
        }
        assert!((s(1.0).at(0.125) - 0.5).abs() < 1e-12);
        // Peaks are the amplitude whatever K.
        for k in [0.0, 0.3, 0.99] {
            assert!((s(k).at(0.25) - 1.0).abs() < 1e-12);
        }
        let pitch = |c: f64| AngleSeries::BermanWangPitch {
            mean: 1.5,
            amplitude: 0.5,
            c,
            phase: 0.3,
        };
        let p = 0.17;
        assert!((pitch(0.0).at(p) - (1.5 + 0.5 * (TAU * p + 0.3).sin())).abs() < 1e-15);
        // Large C: a square wave of height mean +- amplitude.
        assert!((pitch(50.0).at(p) - 2.0).abs() < 1e-9);
        let d = AngleSeries::BermanWangDeviation {
            mean: 0.1,
            amplitude: 0.2,
            n: 2,
            phase: 0.0,
        };
        assert!((d.at(0.5) - 0.3).abs() < 1e-15 && (d.at(0.25) + 0.1).abs() < 1e-15);
    }

    #[test]
    fn the_rotation_order_is_as_documented() {
        let kin = |phi: f64, theta: f64, eta: f64, beta: f64| StrokeKinematics {
            frequency: 1.0,
            frames: 10,
            stroke_plane: beta,
            hinge: DVec3::ZERO,
            stroke: AngleSeries::constant(phi),
            deviation: AngleSeries::constant(theta),
            pitch: AngleSeries::constant(eta),
        };
        let q = std::f64::consts::FRAC_PI_2;
        let tip = DVec3::Z;
        let le = DVec3::X;
        let near = |a: DVec3, b: DVec3| assert!((a - b).length() < 1e-12, "{a} vs {b}");
        // Stroke forward sweeps the tip to +x.
        near(kin(q, 0.0, 0.0, 0.0).rotation(0.0) * tip, DVec3::X);
        // Deviation raises the tip.
        near(kin(0.0, q, 0.0, 0.0).rotation(0.0) * tip, DVec3::Y);
        // Pitch lifts the leading edge.
        near(kin(0.0, 0.0, q, 0.0).rotation(0.0) * le, DVec3::Y);
        // A vertical stroke plane: positive stroke points the tip down.
        near(kin(q, 0.0, 0.0, q).rotation(0.0) * tip, -DVec3::Y);
        // Pitch is about the span after deviation and stroke: at phi = 90 deg
        // the span points forward and the pitched leading edge still goes up.
        near(kin(q, 0.0, q, 0.0).rotation(0.0) * le, DVec3::Y);
        let bad = kin(0.0, 0.0, 0.0, 0.0);
        let mut b = bad.clone();
        b.frequency = 0.0;
        assert!(b
            .validate()
            .unwrap_err()
            .to_string()
            .starts_with("motion.frequency_hz"));
        let mut b = bad;
        b.pitch = AngleSeries::BermanWangPitch {
            mean: 0.0,
            amplitude: 0.0,
            c: -1.0,
            phase: 0.0,
        };
        assert!(b
            .validate()
            .unwrap_err()
            .to_string()
            .starts_with("motion.pitch.c"));
    }
}
