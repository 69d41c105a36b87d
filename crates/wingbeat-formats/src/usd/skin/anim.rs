//! A skeleton's `SkelAnimation`: its joints' local transforms and its blend
//! shapes' weights at a time code (interpolated by the library: linearly,
//! and spherically for rotations).

use std::collections::HashMap;
use std::path::Path;

use glam::{DMat4, DQuat, DVec3};
use openusd::schemas::skel::{SkelAnimation, Skeleton};
use openusd::sdf::{self, Value};
use openusd::usd::{Attribute, SchemaBase, Stage, TimeCode};

use super::super::bad;
use crate::error::FormatError;

/// A `SkelAnimation`: which skeleton joint each of its joints is, and which
/// of the mesh's blend shapes each of its blend shapes is.
pub(super) struct Animation {
    pub(super) prim: SkelAnimation,
    /// Per animation joint, the skeleton joint (none for a name the
    /// skeleton lacks, which UsdSkel ignores).
    pub(super) to_skeleton: Vec<Option<usize>>,
    /// Per animation blend shape, the mesh's (none for a name the mesh
    /// lacks).
    to_shape: Vec<Option<usize>>,
}

/// The skeleton's animation: its own `skel:animationSource`, else the
/// nearest ancestor's. `joints` are the skeleton's, `shapes` the names of
/// the mesh's blend shapes.
pub(super) fn find(
    stage: &Stage,
    skeleton: &Skeleton,
    joints: &[String],
    shapes: &[&str],
    path: &Path,
) -> Result<Option<Animation>, FormatError> {
    let skel_name = skeleton.prim().path().as_str();
    let mut at = Some(skeleton.prim().path().clone());
    let mut source = None;
    while let Some(p) = at.filter(|p| *p != sdf::Path::abs_root()) {
        let rel = p
            .append_property("skel:animationSource")
            .map_err(|e| bad(path, format!("{}: {e:#}", p.as_str())))?;
        let targets = stage
            .relationship(rel)
            .targets()
            .map_err(|e| bad(path, format!("{}: skel:animationSource: {e:#}", p.as_str())))?;
        if let Some(t) = targets.into_iter().next() {
            source = Some(t);
            break;
        }
        at = p.parent();
    }
    let Some(source) = source else {
        return Ok(None);
    };
    let Some(prim) = SkelAnimation::get(stage, source.clone())
        .map_err(|e| bad(path, format!("skeleton {skel_name}: its animation: {e:#}")))?
    else {
        return Err(bad(
            path,
            format!(
                "skeleton {skel_name}: its skel:animationSource {} is not a SkelAnimation prim",
                source.as_str()
            ),
        ));
    };
    let at = |what: &'static str| {
        let s = source.as_str().to_string();
        move |e: anyhow::Error| bad(path, format!("animation {s}: {what}: {e:#}"))
    };
    let names = prim.joints().map_err(at("joints"))?;
    let by_name: HashMap<&str, usize> = joints
        .iter()
        .enumerate()
        .map(|(i, j)| (j.as_str(), i))
        .collect();
    let to_skeleton = names
        .iter()
        .map(|n| by_name.get(n.as_str()).copied())
        .collect();
    let animated = prim.blend_shapes().map_err(at("blendShapes"))?;
    let to_shape = animated
        .iter()
        .map(|n| shapes.iter().position(|s| s == n))
        .collect();
    Ok(Some(Animation {
        prim,
        to_skeleton,
        to_shape,
    }))
}

impl Animation {
    fn name(&self) -> &str {
        self.prim.prim().path().as_str()
    }

    /// The attribute's value at `t`, or an error naming it.
    fn read(
        &self,
        attr: Attribute,
        what: &str,
        t: f64,
        path: &Path,
    ) -> Result<Option<Value>, FormatError> {
        attr.get_at::<Value>(TimeCode::new(t))
            .map_err(|e| bad(path, format!("animation {}: {what}: {e:#}", self.name())))
    }

    /// An array read at `t` has the wrong length.
    fn wrong(
        &self,
        what: &str,
        got: usize,
        want: usize,
        of: &str,
        t: f64,
        path: &Path,
    ) -> FormatError {
        bad(
            path,
            format!(
                "animation {}: {what} has {got} entries at time code {t}, for {want} {of}",
                self.name()
            ),
        )
    }

    /// The animation's time samples.
    pub(super) fn sample_times(&self, path: &Path) -> Result<Vec<f64>, FormatError> {
        let mut times = Vec::new();
        for attr in [
            self.prim.translations_attr(),
            self.prim.rotations_attr(),
            self.prim.scales_attr(),
            self.prim.blend_shape_weights_attr(),
        ] {
            times.extend(
                attr.time_sample_times()
                    .map_err(|e| bad(path, format!("animation {}: {e:#}", self.name())))?,
            );
        }
        Ok(times)
    }

    /// The weight at time code `t` of each of the mesh's `shapes` blend
    /// shapes (zero for one the animation does not drive).
    pub(super) fn shape_weights(
        &self,
        shapes: usize,
        t: f64,
        path: &Path,
    ) -> Result<Vec<f64>, FormatError> {
        let mut out = vec![0.0; shapes];
        if self.to_shape.is_empty() {
            return Ok(out);
        }
        let weights: Vec<f64> = match self.read(
            self.prim.blend_shape_weights_attr(),
            "blendShapeWeights",
            t,
            path,
        )? {
            None => return Ok(out),
            Some(Value::FloatVec(w)) => w.into_iter().map(f64::from).collect(),
            Some(Value::DoubleVec(w)) => w,
            Some(Value::HalfVec(w)) => w.into_iter().map(|h| h.to_f64()).collect(),
            Some(_) => {
                return Err(bad(
                    path,
                    format!(
                        "animation {}: blendShapeWeights is not an array of numbers",
                        self.name()
                    ),
                ))
            }
        };
        if weights.len() != self.to_shape.len() {
            return Err(self.wrong(
                "blendShapeWeights",
                weights.len(),
                self.to_shape.len(),
                "blend shapes",
                t,
                path,
            ));
        }
        for (k, (w, to)) in weights.into_iter().zip(&self.to_shape).enumerate() {
            if !w.is_finite() {
                return Err(bad(
                    path,
                    format!(
                        "animation {}: blend shape weight {k} at time code {t} is not finite",
                        self.name()
                    ),
                ));
            }
            if let Some(s) = *to {
                out[s] = w;
            }
        }
        Ok(out)
    }

    /// The local transform (`T R S`) of each of the animation's joints at
    /// time code `t`; a component it does not author is the identity.
    pub(super) fn local_transforms(&self, t: f64, path: &Path) -> Result<Vec<DMat4>, FormatError> {
        let n = self.to_skeleton.len();
        let vectors = |what: &str,
                       attr: Attribute,
                       default: DVec3|
         -> Result<Vec<DVec3>, FormatError> {
            let out: Vec<DVec3> = match self.read(attr, what, t, path)? {
                None => return Ok(vec![default; n]),
                Some(Value::Vec3fVec(a)) => a
                    .iter()
                    .map(|q| DVec3::new(q.x.into(), q.y.into(), q.z.into()))
                    .collect(),
                Some(Value::Vec3dVec(a)) => a.iter().map(|q| DVec3::new(q.x, q.y, q.z)).collect(),
                Some(Value::Vec3hVec(a)) => a
                    .iter()
                    .map(|q| DVec3::new(q.x.to_f64(), q.y.to_f64(), q.z.to_f64()))
                    .collect(),
                Some(_) => {
                    return Err(bad(
                        path,
                        format!(
                            "animation {}: {what} is not an array of 3-vectors",
                            self.name()
                        ),
                    ))
                }
            };
            if out.len() != n {
                return Err(self.wrong(what, out.len(), n, "joints", t, path));
            }
            Ok(out)
        };
        let translations = vectors("translations", self.prim.translations_attr(), DVec3::ZERO)?;
        let scales = vectors("scales", self.prim.scales_attr(), DVec3::ONE)?;
        // USD's quaternions are (w, x, y, z).
        let rotations: Vec<[f64; 4]> =
            match self.read(self.prim.rotations_attr(), "rotations", t, path)? {
                None => vec![[1.0, 0.0, 0.0, 0.0]; n],
                Some(Value::QuatfVec(a)) => a
                    .iter()
                    .map(|q| [q.w, q.x, q.y, q.z].map(f64::from))
                    .collect(),
                Some(Value::QuatdVec(a)) => a.iter().map(|q| [q.w, q.x, q.y, q.z]).collect(),
                Some(Value::QuathVec(a)) => a
                    .iter()
                    .map(|q| [q.w, q.x, q.y, q.z].map(|c| c.to_f64()))
                    .collect(),
                Some(_) => {
                    return Err(bad(
                        path,
                        format!(
                            "animation {}: rotations is not an array of quaternions",
                            self.name()
                        ),
                    ))
                }
            };
        if rotations.len() != n {
            return Err(self.wrong("rotations", rotations.len(), n, "joints", t, path));
        }
        let mut out = Vec::with_capacity(n);
        for (k, ((t3, s), [w, x, y, z])) in
            translations.iter().zip(&scales).zip(rotations).enumerate()
        {
            let q = DQuat::from_xyzw(x, y, z, w);
            let len = q.length();
            if !(len.is_finite() && len > 0.0 && t3.is_finite() && s.is_finite()) {
                return Err(bad(
                    path,
                    format!(
                        "animation {}: joint {k} at time code {t} has a zero or non-finite rotation, translation or scale",
                        self.name()
                    ),
                ));
            }
            out.push(DMat4::from_scale_rotation_translation(*s, q / len, *t3));
        }
        Ok(out)
    }
}
