//! Meshes deformed by a skeleton (UsdSkel), as Blender writes an
//! armature-driven mesh when its USD export's Armatures option is on: the
//! mesh keeps its bind-pose points, and a `Skeleton` with a `SkelAnimation`
//! moves them.
//!
//! The `openusd` crate finds the binding (the inherited `skel:skeleton`, the
//! joint influences, `skel:joints`, `geomBindTransform`), the skeleton's
//! joints and poses and the animation's interpolated translations, rotations
//! (spherically) and scales. The pose and the skinning are composed here in
//! 64-bit arithmetic, because the points are differenced twice in time
//! afterwards and the library's skinning rounds each point to 32 bits:
//!
//! - a joint's local transform is the animation's `T R S` where it animates
//!   the joint, else the skeleton's rest transform;
//! - skeleton space: a joint's local transform after its parent's;
//! - skinning transform: the joint's skeleton-space transform after the
//!   inverse of its bind transform;
//! - a point: the weighted sum of its joints' skinning transforms applied to
//!   the point placed by `geomBindTransform` (weights normalised to sum to
//!   one; a point with no weight stays at its bind position).
//!
//! The result is in the skeleton's space, which its own and its ancestors'
//! transforms place in the stage (the mesh's own transform does not apply,
//! as UsdSkel defines it).

use std::collections::HashMap;
use std::path::Path;

use glam::{DMat4, DQuat, DVec3};
use openusd::schemas::skel::{
    self, InfluenceInterpolation, SkelAnimation, SkelBindingAPI, Skeleton, SkinningMethod,
};
use openusd::sdf::{self, Value};
use openusd::usd::{SchemaBase, Stage, TimeCode};

use super::bad;
use crate::error::FormatError;

/// How a skinned mesh's points follow its skeleton.
pub(super) struct Skin {
    /// The skeleton prim (its transforms place the skinned points).
    pub(super) skeleton: Skeleton,
    /// The skeleton's joint paths, for messages.
    joints: Vec<String>,
    /// Each joint's parent (an earlier joint), or `None` for a root.
    parents: Vec<Option<usize>>,
    /// Each joint's rest transform (local, column-vector convention), when
    /// the skeleton authors them.
    rest: Option<Vec<DMat4>>,
    /// The inverse of each joint's bind transform.
    inverse_bind: Vec<DMat4>,
    /// The animation, if the skeleton has one.
    animation: Option<Animation>,
    /// `geomBindTransform`.
    geom_bind: DMat4,
    /// Influences per point (`stride` of them), or one set for the whole
    /// mesh: (skeleton joint, weight), the weights summing to one, or all
    /// zero for a point no joint moves.
    influences: Vec<(usize, f64)>,
    stride: usize,
    rigid: bool,
}

/// A `SkelAnimation`: which skeleton joint each of its joints is.
struct Animation {
    prim: SkelAnimation,
    /// Per animation joint, the skeleton joint (none for a name the
    /// skeleton lacks, which UsdSkel ignores).
    to_skeleton: Vec<Option<usize>>,
}

/// Whether `attr` has an authored value or time samples.
fn authored(attr: &openusd::usd::Attribute) -> bool {
    matches!(attr.get::<Value>(), Ok(Some(_)))
        || attr.time_sample_times().is_ok_and(|t| !t.is_empty())
}

/// A USD matrix (row-vector convention, stored row by row) as a glam one
/// (column vectors): the same numbers read column by column.
fn matrix(m: &openusd::gf::Matrix4d) -> DMat4 {
    DMat4::from_cols_array(&m.0)
}

/// The skin of `mesh` (with `points` points), if it is bound to a skeleton;
/// refuses a binding this reader cannot evaluate, or one that is broken.
pub(super) fn skin(
    stage: &Stage,
    mesh: &openusd::schemas::geom::Mesh,
    points: usize,
    path: &Path,
) -> Result<Option<Skin>, FormatError> {
    let mp = mesh.prim().path().clone();
    let name = mp.as_str().to_string();
    let err = |what: &str| {
        let name = name.clone();
        let what = what.to_string();
        move |e: anyhow::Error| bad(path, format!("mesh {name}: {what}: {e:#}"))
    };
    let Some(binding) =
        SkelBindingAPI::get(stage, mp.clone()).map_err(err("its skeleton binding"))?
    else {
        let weights = stage.attribute(
            mp.append_property("primvars:skel:jointIndices")
                .map_err(err("its joint indices"))?,
        );
        if authored(&weights) {
            return Err(bad(
                path,
                format!("mesh {name} has joint influences (primvars:skel:jointIndices) but does not apply SkelBindingAPI, so USD does not skin it; apply the API or export the deformation baked into the points"),
            ));
        }
        return Ok(None);
    };
    let indices = binding
        .joint_indices()
        .map_err(err("primvars:skel:jointIndices"))?;
    let weights = binding
        .joint_weights()
        .map_err(err("primvars:skel:jointWeights"))?;
    let Some(skel_path) = binding.inherited_skeleton().map_err(err("skel:skeleton"))? else {
        if indices.is_empty() && weights.is_empty() {
            // SkelBindingAPI with nothing bound: a plain mesh.
            return Ok(None);
        }
        return Err(bad(
            path,
            format!("mesh {name} has joint influences but no skel:skeleton on it or an ancestor"),
        ));
    };
    let skel_name = skel_path.as_str().to_string();
    let Some(skeleton) = Skeleton::get(stage, skel_path.clone()).map_err(err("its skeleton"))?
    else {
        return Err(bad(
            path,
            format!("mesh {name}: its skel:skeleton {skel_name} is not a Skeleton prim"),
        ));
    };
    let at_skel = |what: &str| {
        let s = skel_name.clone();
        let what = what.to_string();
        move |e: anyhow::Error| bad(path, format!("skeleton {s}: {what}: {e:#}"))
    };
    let joints = skeleton.joints().map_err(at_skel("joints"))?;
    if joints.is_empty() {
        return Err(bad(path, format!("skeleton {skel_name} has no joints")));
    }
    let topology = skel::Topology::from_joint_paths(&joints);
    topology.validate().map_err(|e| {
        bad(
            path,
            format!(
                "skeleton {skel_name}: {e} (parents must come before their children in joints)"
            ),
        )
    })?;
    let parents = (0..joints.len())
        .map(|j| usize::try_from(topology.parent(j)).ok())
        .collect();
    let bind = skeleton
        .bind_transforms()
        .map_err(at_skel("bindTransforms"))?;
    if bind.len() != joints.len() {
        return Err(bad(
            path,
            format!(
                "skeleton {skel_name} has {} bindTransforms for {} joints",
                bind.len(),
                joints.len()
            ),
        ));
    }
    let mut inverse_bind = Vec::with_capacity(bind.len());
    for (j, m) in bind.iter().enumerate() {
        let m = matrix(m);
        let d = m.determinant();
        if !(d.is_finite() && d != 0.0 && m.is_finite()) {
            return Err(bad(
                path,
                format!(
                    "skeleton {skel_name}: the bind transform of joint {} cannot be inverted",
                    joints[j]
                ),
            ));
        }
        inverse_bind.push(m.inverse());
    }
    let rest = skeleton
        .rest_transforms()
        .map_err(at_skel("restTransforms"))?;
    let rest = match rest.len() {
        0 => None,
        n if n == joints.len() => Some(rest.iter().map(matrix).collect()),
        n => {
            return Err(bad(
                path,
                format!(
                    "skeleton {skel_name} has {n} restTransforms for {} joints",
                    joints.len()
                ),
            ))
        }
    };
    let animation = animation(stage, &skeleton, &joints, path)?;
    if animation.is_none() && rest.is_none() {
        return Err(bad(
            path,
            format!("skeleton {skel_name} has neither an animation (skel:animationSource) nor restTransforms, so it has no pose"),
        ));
    }
    if let Some(a) = &animation {
        let shapes = binding.blend_shapes().map_err(err("skel:blendShapes"))?;
        let animated = a
            .prim
            .blend_shapes()
            .map_err(err("its animation's blendShapes"))?;
        if !shapes.is_empty() && !animated.is_empty() {
            return Err(bad(
                path,
                format!("mesh {name} has blend shapes (Blender's shape keys) driven by {}, which this reader does not evaluate; export without shape keys, or with the deformation baked into the points", a.prim.prim().path().as_str()),
            ));
        }
    }
    if binding.skinning_method().map_err(err("skinningMethod"))? == SkinningMethod::DualQuaternion {
        return Err(bad(
            path,
            format!("mesh {name} asks for dual-quaternion skinning, which this reader does not do (only classicLinear)"),
        ));
    }
    let stride = binding.elements_per_element().map_err(err("elementSize"))?;
    let Ok(stride) = usize::try_from(stride) else {
        return Err(bad(
            path,
            format!("mesh {name}: the joint influences' elementSize is {stride}"),
        ));
    };
    if stride == 0 {
        return Err(bad(
            path,
            format!("mesh {name}: the joint influences' elementSize is 0"),
        ));
    }
    let rigid =
        binding.interpolation().map_err(err("interpolation"))? == InfluenceInterpolation::Constant;
    let want = if rigid { stride } else { points * stride };
    if indices.len() != want || weights.len() != want {
        return Err(bad(
            path,
            format!(
                "mesh {name} has {} joint indices and {} weights; {} need {want}",
                indices.len(),
                weights.len(),
                if rigid {
                    format!("a constant binding with {stride} influences")
                } else {
                    format!("{points} points with {stride} influences each")
                },
            ),
        ));
    }
    // The mesh's joint numbers: into skel:joints when it is authored, else
    // the skeleton's own.
    let subset = binding.joint_subset().map_err(err("skel:joints"))?;
    let to_skeleton: Vec<usize> = if subset.is_empty() {
        (0..joints.len()).collect()
    } else {
        let by_name: HashMap<&str, usize> = joints
            .iter()
            .enumerate()
            .map(|(i, j)| (j.as_str(), i))
            .collect();
        subset
            .iter()
            .map(|s| {
                by_name.get(s.as_str()).copied().ok_or_else(|| {
                    bad(path, format!("mesh {name}: skel:joints names {s}, which skeleton {skel_name} does not have"))
                })
            })
            .collect::<Result<_, _>>()?
    };
    let mut influences = Vec::with_capacity(want);
    for (e, (ids, ws)) in indices
        .chunks(stride)
        .zip(weights.chunks(stride))
        .enumerate()
    {
        let mut sum = 0.0;
        for (&i, &w) in ids.iter().zip(ws) {
            let w = f64::from(w);
            if !(w.is_finite() && w >= 0.0) {
                return Err(bad(path, format!("mesh {name}: point {e} has joint weight {w}; weights must be finite and not negative")));
            }
            let Some(&j) = usize::try_from(i).ok().and_then(|i| to_skeleton.get(i)) else {
                return Err(bad(
                    path,
                    format!(
                        "mesh {name}: point {e} names joint {i}, but there are {}",
                        to_skeleton.len()
                    ),
                ));
            };
            influences.push((j, w));
            sum += w;
        }
        if sum > 0.0 {
            let n = influences.len();
            for inf in &mut influences[n - stride..] {
                inf.1 /= sum;
            }
        }
    }
    let geom_bind = binding
        .geom_bind_transform()
        .map_err(err("primvars:skel:geomBindTransform"))?
        .map_or(DMat4::IDENTITY, |m| matrix(&m));
    if !geom_bind.is_finite() {
        return Err(bad(
            path,
            format!("mesh {name}: primvars:skel:geomBindTransform is not finite"),
        ));
    }
    Ok(Some(Skin {
        skeleton,
        joints,
        parents,
        rest,
        inverse_bind,
        animation,
        geom_bind,
        influences,
        stride,
        rigid,
    }))
}

/// The skeleton's animation: its own `skel:animationSource`, else the
/// nearest ancestor's.
fn animation(
    stage: &Stage,
    skeleton: &Skeleton,
    joints: &[String],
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
    let names = prim.joints().map_err(|e| {
        bad(
            path,
            format!("animation {}: joints: {e:#}", source.as_str()),
        )
    })?;
    let by_name: HashMap<&str, usize> = joints
        .iter()
        .enumerate()
        .map(|(i, j)| (j.as_str(), i))
        .collect();
    let to_skeleton = names
        .iter()
        .map(|n| by_name.get(n.as_str()).copied())
        .collect();
    Ok(Some(Animation { prim, to_skeleton }))
}

impl Skin {
    /// `skeleton (animation)`, for the summary.
    pub(super) fn describe(&self) -> String {
        let skel = self.skeleton.prim().path().as_str();
        let n = self.joints.len();
        let joints = format!("{n} joint{}", if n == 1 { "" } else { "s" });
        match &self.animation {
            Some(a) => format!(
                "skeleton {skel} ({joints}, animation {})",
                a.prim.prim().path().as_str()
            ),
            None => format!("skeleton {skel} ({joints}, at rest: no animation)"),
        }
    }

    /// The animation's time samples.
    pub(super) fn sample_times(&self, path: &Path) -> Result<Vec<f64>, FormatError> {
        let Some(a) = &self.animation else {
            return Ok(Vec::new());
        };
        let mut times = Vec::new();
        for attr in [
            a.prim.translations_attr(),
            a.prim.rotations_attr(),
            a.prim.scales_attr(),
        ] {
            times.extend(attr.time_sample_times().map_err(|e| {
                bad(
                    path,
                    format!("animation {}: {e:#}", a.prim.prim().path().as_str()),
                )
            })?);
        }
        Ok(times)
    }

    /// Each joint's skinning transform at time code `t`: from the bind pose
    /// to the pose at `t`, in the skeleton's space.
    pub(super) fn pose(&self, t: f64, path: &Path) -> Result<Vec<DMat4>, FormatError> {
        let mut local: Vec<Option<DMat4>> = match &self.rest {
            Some(r) => r.iter().copied().map(Some).collect(),
            None => vec![None; self.joints.len()],
        };
        if let Some(a) = &self.animation {
            for (k, m) in a.local_transforms(t, path)?.into_iter().enumerate() {
                if let Some(j) = a.to_skeleton[k] {
                    local[j] = Some(m);
                }
            }
        }
        let mut skel: Vec<DMat4> = Vec::with_capacity(local.len());
        for (j, m) in local.into_iter().enumerate() {
            let Some(m) = m else {
                return Err(bad(
                    path,
                    format!(
                        "skeleton {}: joint {} is not animated and has no rest transform",
                        self.skeleton.prim().path().as_str(),
                        self.joints[j]
                    ),
                ));
            };
            // Parents come first (checked when read).
            skel.push(self.parents[j].map_or(m, |p| skel[p] * m));
        }
        Ok(skel
            .iter()
            .zip(&self.inverse_bind)
            .map(|(s, b)| *s * *b)
            .collect())
    }

    /// The mesh's bind-pose `points` posed by the skinning transforms
    /// `skinning` (from [`Skin::pose`]), in the skeleton's space.
    pub(super) fn deform(&self, points: &[DVec3], skinning: &[DMat4]) -> Vec<DVec3> {
        let blend = |q: DVec3, influences: &[(usize, f64)]| {
            let mut acc = DVec3::ZERO;
            let mut total = 0.0;
            for &(j, w) in influences {
                if w != 0.0 {
                    acc += w * skinning[j].transform_point3(q);
                    total += w;
                }
            }
            if total > 0.0 {
                acc
            } else {
                q
            }
        };
        points
            .iter()
            .enumerate()
            .map(|(i, &p)| {
                let q = self.geom_bind.transform_point3(p);
                if self.rigid {
                    blend(q, &self.influences)
                } else {
                    blend(q, &self.influences[i * self.stride..(i + 1) * self.stride])
                }
            })
            .collect()
    }
}

impl Animation {
    /// The local transform (`T R S`) of each of the animation's joints at
    /// time code `t`; a component it does not author is the identity.
    fn local_transforms(&self, t: f64, path: &Path) -> Result<Vec<DMat4>, FormatError> {
        let n = self.to_skeleton.len();
        let name = self.prim.prim().path().as_str();
        let time = TimeCode::new(t);
        let read =
            |attr: openusd::usd::Attribute, what: &str| -> Result<Option<Value>, FormatError> {
                let v = attr
                    .get_at::<Value>(time)
                    .map_err(|e| bad(path, format!("animation {name}: {what}: {e:#}")))?;
                Ok(v)
            };
        let wrong = |what: &str, got: usize| {
            bad(
                path,
                format!(
                    "animation {name}: {what} has {got} entries at time code {t}, for {n} joints"
                ),
            )
        };
        let vectors = |v: Option<Value>,
                       what: &str,
                       default: DVec3|
         -> Result<Vec<DVec3>, FormatError> {
            let out: Vec<DVec3> = match v {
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
                        format!("animation {name}: {what} is not an array of 3-vectors"),
                    ))
                }
            };
            if out.len() != n {
                return Err(wrong(what, out.len()));
            }
            Ok(out)
        };
        let translations = vectors(
            read(self.prim.translations_attr(), "translations")?,
            "translations",
            DVec3::ZERO,
        )?;
        let scales = vectors(
            read(self.prim.scales_attr(), "scales")?,
            "scales",
            DVec3::ONE,
        )?;
        // USD's quaternions are (w, x, y, z).
        let rotations: Vec<[f64; 4]> = match read(self.prim.rotations_attr(), "rotations")? {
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
                    format!("animation {name}: rotations is not an array of quaternions"),
                ))
            }
        };
        if rotations.len() != n {
            return Err(wrong("rotations", rotations.len()));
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
                    format!("animation {name}: joint {k} at time code {t} has a zero or non-finite rotation, translation or scale"),
                ));
            }
            out.push(DMat4::from_scale_rotation_translation(*s, q / len, *t3));
        }
        Ok(out)
    }
}
