//! Meshes deformed by a skeleton (UsdSkel), as Blender writes an
//! armature-driven mesh when its USD export's Armatures option is on, and a
//! mesh with shape keys when its Shape Keys option is: the mesh keeps its
//! bind-pose points, and a `Skeleton` with a `SkelAnimation` moves them, by
//! its joints, its blend shapes' weights, or both.
//!
//! The `openusd` crate finds the binding (the inherited `skel:skeleton`, the
//! joint influences, `skel:joints`, `geomBindTransform`, the blend shapes),
//! the skeleton's joints and poses and the animation's interpolated
//! translations, rotations (spherically), scales and blend shape weights.
//! The pose and the skinning are composed here in 64-bit arithmetic, because
//! the points are differenced twice in time afterwards and the library's
//! skinning rounds each point to 32 bits:
//!
//! - blend shapes first: each shape's offsets (on all points, or on those
//!   its `pointIndices` name), times the animation's weight for it (zero
//!   when it does not animate it), are added to the points;
//! - a joint's local transform is the animation's `T R S` where it animates
//!   the joint, else the skeleton's rest transform;
//! - skeleton space: a joint's local transform after its parent's;
//! - skinning transform: the joint's skeleton-space transform after the
//!   inverse of its bind transform;
//! - a point: the weighted sum of its joints' skinning transforms applied to
//!   the point placed by `geomBindTransform` (weights normalised to sum to
//!   one; a point with no weight stays at its bind position).
//!
//! The result of joint skinning is in the skeleton's space, which its own
//! and its ancestors' transforms place in the stage (the mesh's own
//! transform does not apply, as UsdSkel defines it). A mesh with blend
//! shapes but no joint influences stays in its own space. Only a mesh under
//! a `SkelRoot` is skinned, as in USD itself; a binding elsewhere (as
//! `UsdSkel.BakeSkinning` leaves one, beside the baked points) is ignored.

use std::path::Path;

use glam::DVec3;
use openusd::schemas::skel::{SkelBindingAPI, SkelRoot, Skeleton};
use openusd::sdf::Value;
use openusd::usd::{SchemaBase, Stage};

use super::bad;
use crate::error::FormatError;

mod anim;
mod joints;
mod shapes;

use anim::Animation;
use joints::{Influences, Joints};
use shapes::Shape;

/// How a skinned mesh's points follow its skeleton.
pub(super) struct Skin {
    /// The skeleton prim (its transforms place points skinned by joints).
    pub(super) skeleton: Skeleton,
    joints: Joints,
    /// The mesh's joint influences, if its joints move it.
    influences: Option<Influences>,
    /// The mesh's blend shapes, in its `skel:blendShapes` order.
    shapes: Vec<Shape>,
    /// The animation, if the skeleton has one.
    animation: Option<Animation>,
}

/// Whether `attr` has an authored value or time samples.
fn authored(attr: &openusd::usd::Attribute) -> bool {
    matches!(attr.get::<Value>(), Ok(Some(_)))
        || attr.time_sample_times().is_ok_and(|t| !t.is_empty())
}

/// What binds a mesh to a skeleton.
pub(super) enum Binding {
    /// Nothing: the mesh is read as its points.
    None,
    /// A skeleton moves it.
    Skin(Box<Skin>),
    /// A skeleton binding, but not under a `SkelRoot`: UsdSkel skins only
    /// what a SkelRoot encapsulates (`UsdSkel.BakeSkinning` leaves its
    /// result so, the SkelRoot turned into an Xform), so the mesh is read as
    /// its points.
    OutsideSkelRoot,
}

/// Whether a prim at or above `at` is a `SkelRoot`.
fn under_skel_root(stage: &Stage, at: &openusd::sdf::Path) -> bool {
    let mut p = Some(at.clone());
    while let Some(q) = p {
        if matches!(SkelRoot::get(stage, q.clone()), Ok(Some(_))) {
            return true;
        }
        p = q.parent();
    }
    false
}

/// The skin of `mesh` (with `points` points), if a skeleton moves it;
/// refuses a binding this reader cannot evaluate, or one that is broken.
pub(super) fn skin(
    stage: &Stage,
    mesh: &openusd::schemas::geom::Mesh,
    points: usize,
    path: &Path,
) -> Result<Binding, FormatError> {
    let mp = mesh.prim().path().clone();
    let name = mp.as_str();
    let err = |what: &'static str| {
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
        return Ok(Binding::None);
    };
    // Only a mesh with joint influences or blend shapes is moved by a
    // skeleton; any other (SkelBindingAPI with nothing bound) is plain.
    let indices = binding
        .joint_indices()
        .map_err(err("primvars:skel:jointIndices"))?;
    let weights = binding
        .joint_weights()
        .map_err(err("primvars:skel:jointWeights"))?;
    let blend_shapes = binding.blend_shapes().map_err(err("skel:blendShapes"))?;
    let influenced = !(indices.is_empty() && weights.is_empty());
    let shaped = !blend_shapes.is_empty();
    if !(influenced || shaped) {
        return Ok(Binding::None);
    }
    if !under_skel_root(stage, &mp) {
        return Ok(Binding::OutsideSkelRoot);
    }
    let Some(skel_path) = binding.inherited_skeleton().map_err(err("skel:skeleton"))? else {
        return Err(bad(
            path,
            format!(
                "mesh {name} has {} but no skel:skeleton on it or an ancestor",
                if influenced {
                    "joint influences"
                } else {
                    "blend shapes"
                }
            ),
        ));
    };
    let skel_name = skel_path.as_str().to_string();
    let Some(skeleton) = Skeleton::get(stage, skel_path).map_err(err("its skeleton"))? else {
        return Err(bad(
            path,
            format!("mesh {name}: its skel:skeleton {skel_name} is not a Skeleton prim"),
        ));
    };
    let joints = joints::joints(&skeleton, path)?;
    let influences = joints::influences(&binding, &joints, &indices, &weights, points, name, path)?;
    let shapes = shapes::shapes(stage, &binding, blend_shapes, name, points, path)?;
    let shape_names: Vec<&str> = shapes.iter().map(|s| s.name.as_str()).collect();
    let animation = anim::find(stage, &skeleton, &joints.names, &shape_names, path)?;
    if influences.is_some() && animation.is_none() && !joints.has_rest() {
        return Err(bad(
            path,
            format!("skeleton {skel_name} has neither an animation (skel:animationSource) nor restTransforms, so it has no pose"),
        ));
    }
    Ok(Binding::Skin(Box::new(Skin {
        skeleton,
        joints,
        influences,
        shapes,
        animation,
    })))
}

impl Skin {
    /// Whether the skeleton's joints move the mesh (so that its points end
    /// in the skeleton's space, not the mesh's).
    pub(super) fn by_joints(&self) -> bool {
        self.influences.is_some()
    }

    /// `skeleton (joints, blend shapes, animation)`, for the summary.
    pub(super) fn describe(&self) -> String {
        let mut parts = Vec::new();
        if self.influences.is_some() {
            let n = self.joints.names.len();
            parts.push(format!("{n} joint{}", if n == 1 { "" } else { "s" }));
        }
        if !self.shapes.is_empty() {
            let names: Vec<&str> = self.shapes.iter().map(|s| s.name.as_str()).collect();
            parts.push(format!("blend shapes {}", names.join(" ")));
        }
        parts.push(match &self.animation {
            Some(a) => format!("animation {}", a.prim.prim().path().as_str()),
            None => "at rest: no animation".to_string(),
        });
        format!(
            "skeleton {} ({})",
            self.skeleton.prim().path().as_str(),
            parts.join(", ")
        )
    }

    /// The animation's time samples.
    pub(super) fn sample_times(&self, path: &Path) -> Result<Vec<f64>, FormatError> {
        self.animation
            .as_ref()
            .map_or(Ok(Vec::new()), |a| a.sample_times(path))
    }

    /// The mesh's bind-pose `points` posed at time code `t`: blend shapes,
    /// then joints (the result in the skeleton's space if [`Skin::by_joints`]).
    pub(super) fn posed(
        &self,
        points: &[DVec3],
        t: f64,
        path: &Path,
    ) -> Result<Vec<DVec3>, FormatError> {
        let mut p = points.to_vec();
        if let (false, Some(a)) = (self.shapes.is_empty(), &self.animation) {
            let weights = a.shape_weights(self.shapes.len(), t, path)?;
            shapes::apply(&self.shapes, &weights, &mut p);
        }
        if let Some(inf) = &self.influences {
            let skinning = self.joints.pose(self.animation.as_ref(), t, path)?;
            p = inf.deform(&p, &skinning);
        }
        Ok(p)
    }
}
