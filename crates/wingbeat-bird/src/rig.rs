//! The wing rig: shoulder (3 rotational degrees of freedom), elbow (1) and
//! wrist (3), after the thesis's Figure 6.10, with forward kinematics.
//!
//! ## Frames and rotation order
//! Body frame: x forward, y up, z to the right (the analysed wing's side);
//! the shoulder joint sits at `shoulder` (m) in it.
//!
//! Every bone has a local frame: `z` along the bone, proximal to distal;
//! `x` toward the leading edge; `y` dorsal. With every angle at its neutral
//! value (shoulder angles 0, elbow and wrist extension 180 deg, wrist
//! elevation and pronation 0) the wing is straight along +z in the
//! horizontal plane, leading edge forward, dorsal side up.
//!
//! Rotations (`R_x`, `R_y`, `R_z` about the named axis, right-handed),
//! composed left to right from body to bone:
//! - humerus: `R_h = R_x(-elevation) R_y(protraction) R_z(-pronation)`:
//!   pronate about the bone's own axis first, then protract (sweep forward
//!   about the body's vertical), then elevate (raise about the body's
//!   forward axis). Positive elevation raises the wing, positive
//!   protraction sweeps it forward, positive pronation turns the leading
//!   edge down; their negatives are depression, retraction, supination.
//! - ulna (and radius): `R_u = R_h R_y(pi - elbow)`: the elbow is a hinge
//!   about the humerus's dorsal axis; 180 deg is straight, smaller angles
//!   fold the forearm forward (flexion).
//! - manus: `R_m = R_u R_y(-(pi - wrist_extension)) R_x(-wrist_elevation)
//!   R_z(-wrist_pronation)`: wrist flexion folds the hand backward (the
//!   zig-zag of a folded wing); positive elevation raises the hand, negative
//!   is depression; positive pronation turns its leading edge down.

use std::f64::consts::PI;

use glam::{DQuat, DVec3};

/// Bone lengths (m).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Bones {
    /// Humerus, shoulder to elbow (m).
    pub humerus_m: f64,
    /// Ulna, elbow to wrist (m).
    pub ulna_m: f64,
    /// Manus (carpometacarpus and digits), wrist to the hand's tip (m).
    pub manus_m: f64,
}

impl Bones {
    /// The thesis's blackbird (Table 6.2, after Holt 2009): 29, 45, 15 mm.
    #[must_use]
    pub fn blackbird() -> Bones {
        Bones {
            humerus_m: 0.029,
            ulna_m: 0.045,
            manus_m: 0.015,
        }
    }
}

/// The seven joint angles (rad) at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct JointAngles {
    /// Shoulder elevation (+) / depression (-).
    pub shoulder_elevation: f64,
    /// Shoulder protraction (+, forward) / retraction (-).
    pub shoulder_protraction: f64,
    /// Shoulder pronation (+, leading edge down) / supination (-).
    pub shoulder_pronation: f64,
    /// Elbow extension: pi straight, smaller is flexed.
    pub elbow: f64,
    /// Wrist extension: pi straight, smaller is flexed.
    pub wrist_extension: f64,
    /// Wrist elevation (+) / depression (-).
    pub wrist_elevation: f64,
    /// Wrist pronation (+, leading edge down) / supination (-).
    pub wrist_pronation: f64,
}

impl JointAngles {
    /// The neutral pose: a straight wing.
    #[must_use]
    pub fn straight() -> JointAngles {
        JointAngles {
            elbow: PI,
            wrist_extension: PI,
            ..JointAngles::default()
        }
    }
}

/// Position (m, body frame) and orientation (bone local to body) of a bone.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoneFrame {
    /// The bone's proximal joint (m, body frame).
    pub origin: DVec3,
    /// Rotation from the bone's local frame to the body frame.
    pub rotation: DQuat,
    /// Length (m).
    pub length: f64,
}

impl BoneFrame {
    /// The bone's distal end (m, body frame).
    #[must_use]
    pub fn end(&self) -> DVec3 {
        self.origin + self.rotation * DVec3::new(0.0, 0.0, self.length)
    }
    /// A point given in the bone's local frame, in the body frame.
    #[must_use]
    pub fn point(&self, local: DVec3) -> DVec3 {
        self.origin + self.rotation * local
    }
}

/// The posed arm: humerus, ulna and manus.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArmPose {
    /// Shoulder to elbow.
    pub humerus: BoneFrame,
    /// Elbow to wrist.
    pub ulna: BoneFrame,
    /// Wrist to the hand's tip.
    pub manus: BoneFrame,
}

impl ArmPose {
    /// Forward kinematics.
    #[must_use]
    pub fn new(shoulder: DVec3, bones: &Bones, a: &JointAngles) -> ArmPose {
        let rh = DQuat::from_rotation_x(-a.shoulder_elevation)
            * DQuat::from_rotation_y(a.shoulder_protraction)
            * DQuat::from_rotation_z(-a.shoulder_pronation);
        let humerus = BoneFrame {
            origin: shoulder,
            rotation: rh,
            length: bones.humerus_m,
        };
        let ru = rh * DQuat::from_rotation_y(PI - a.elbow);
        let ulna = BoneFrame {
            origin: humerus.end(),
            rotation: ru,
            length: bones.ulna_m,
        };
        let rm = ru
            * DQuat::from_rotation_y(-(PI - a.wrist_extension))
            * DQuat::from_rotation_x(-a.wrist_elevation)
            * DQuat::from_rotation_z(-a.wrist_pronation);
        let manus = BoneFrame {
            origin: ulna.end(),
            rotation: rm,
            length: bones.manus_m,
        };
        ArmPose {
            humerus,
            ulna,
            manus,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn straight_wing_lies_along_z() {
        let p = ArmPose::new(DVec3::ZERO, &Bones::blackbird(), &JointAngles::straight());
        assert!((p.manus.end() - DVec3::new(0.0, 0.0, 0.089)).length() < 1e-15);
        assert!((p.manus.rotation * DVec3::Y - DVec3::Y).length() < 1e-15);
    }

    #[test]
    fn joints_go_where_hand_computation_puts_them() {
        let b = Bones::blackbird();
        // Elevation 30 deg: the elbow rises to (0, L sin 30, L cos 30).
        let a = JointAngles {
            shoulder_elevation: 30f64.to_radians(),
            ..JointAngles::straight()
        };
        let p = ArmPose::new(DVec3::ZERO, &b, &a);
        let want = DVec3::new(0.0, 0.029 * 0.5, 0.029 * 3f64.sqrt() / 2.0);
        assert!((p.ulna.origin - want).length() < 1e-15);
        // Elbow at 90 deg: the forearm points forward (+x).
        let a = JointAngles {
            elbow: 90f64.to_radians(),
            ..JointAngles::straight()
        };
        let p = ArmPose::new(DVec3::ZERO, &b, &a);
        assert!((p.manus.origin - DVec3::new(0.045, 0.0, 0.029)).length() < 1e-15);
        // Protraction 90 deg: the humerus points forward.
        let a = JointAngles {
            shoulder_protraction: 90f64.to_radians(),
            ..JointAngles::straight()
        };
        let p = ArmPose::new(DVec3::ZERO, &b, &a);
        assert!((p.ulna.origin - DVec3::new(0.029, 0.0, 0.0)).length() < 1e-15);
        // Pronation turns the leading edge down.
        let a = JointAngles {
            wrist_pronation: 20f64.to_radians(),
            ..JointAngles::straight()
        };
        let p = ArmPose::new(DVec3::ZERO, &b, &a);
        assert!((p.manus.rotation * DVec3::X).y < -0.3);
    }

    #[test]
    fn bone_lengths_are_kept_in_any_pose() {
        let b = Bones::blackbird();
        for k in 0..50 {
            let t = k as f64 * 0.37;
            let a = JointAngles {
                shoulder_elevation: t.sin(),
                shoulder_protraction: (1.3 * t).cos() * 0.5,
                shoulder_pronation: (0.7 * t).sin(),
                elbow: 1.0 + t.cos().abs() * 2.0,
                wrist_extension: 0.5 + (1.1 * t).sin().abs() * 2.5,
                wrist_elevation: (0.3 * t).sin() * 0.4,
                wrist_pronation: (2.1 * t).cos() * 0.8,
            };
            let p = ArmPose::new(DVec3::new(0.0, 0.0, 0.015), &b, &a);
            assert!(((p.ulna.origin - p.humerus.origin).length() - b.humerus_m).abs() < 1e-15);
            assert!(((p.manus.origin - p.ulna.origin).length() - b.ulna_m).abs() < 1e-15);
            assert!(((p.manus.end() - p.manus.origin).length() - b.manus_m).abs() < 1e-15);
        }
    }
}
