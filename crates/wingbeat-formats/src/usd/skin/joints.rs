//! Linear blend skinning by a skeleton's joints, composed in 64-bit.

use std::collections::HashMap;
use std::path::Path;

use glam::{DMat4, DVec3};
use openusd::schemas::skel::{
    self, InfluenceInterpolation, SkelBindingAPI, Skeleton, SkinningMethod,
};
use openusd::usd::SchemaBase;

use super::super::bad;
use super::super::transforms::matrix;
use super::anim::Animation;
use crate::error::FormatError;

/// A skeleton's joints: their paths, hierarchy and bind and rest poses.
pub(super) struct Joints {
    /// The skeleton's prim path, for messages.
    skeleton: String,
    /// The joint paths, for messages.
    pub(super) names: Vec<String>,
    /// Each joint's parent (an earlier joint), or `None` for a root.
    parents: Vec<Option<usize>>,
    /// Each joint's rest transform (local, column-vector convention), when
    /// the skeleton authors them.
    rest: Option<Vec<DMat4>>,
    /// The inverse of each joint's bind transform.
    inverse_bind: Vec<DMat4>,
}

/// The skeleton's joints, checked: parents before children, a bind
/// transform for each that can be inverted, rest transforms for all or none.
pub(super) fn joints(skeleton: &Skeleton, path: &Path) -> Result<Joints, FormatError> {
    let skel_name = skeleton.prim().path().as_str();
    let at = |what: &'static str| {
        move |e: anyhow::Error| bad(path, format!("skeleton {skel_name}: {what}: {e:#}"))
    };
    let names = skeleton.joints().map_err(at("joints"))?;
    let topology = skel::Topology::from_joint_paths(&names);
    topology.validate().map_err(|e| {
        bad(
            path,
            format!(
                "skeleton {skel_name}: {e} (parents must come before their children in joints)"
            ),
        )
    })?;
    let parents = (0..names.len())
        .map(|j| usize::try_from(topology.parent(j)).ok())
        .collect();
    let bind = skeleton.bind_transforms().map_err(at("bindTransforms"))?;
    if bind.len() != names.len() {
        return Err(bad(
            path,
            format!(
                "skeleton {skel_name} has {} bindTransforms for {} joints",
                bind.len(),
                names.len()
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
                    names[j]
                ),
            ));
        }
        inverse_bind.push(m.inverse());
    }
    let rest = skeleton.rest_transforms().map_err(at("restTransforms"))?;
    let rest = match rest.len() {
        0 => None,
        n if n == names.len() => Some(rest.iter().map(matrix).collect()),
        n => {
            return Err(bad(
                path,
                format!(
                    "skeleton {skel_name} has {n} restTransforms for {} joints",
                    names.len()
                ),
            ))
        }
    };
    Ok(Joints {
        skeleton: skel_name.to_string(),
        names,
        parents,
        rest,
        inverse_bind,
    })
}

impl Joints {
    /// Each joint's skinning transform at time code `t`: from the bind pose
    /// to the pose at `t`, in the skeleton's space.
    pub(super) fn pose(
        &self,
        animation: Option<&Animation>,
        t: f64,
        path: &Path,
    ) -> Result<Vec<DMat4>, FormatError> {
        let mut local: Vec<Option<DMat4>> = match &self.rest {
            Some(r) => r.iter().copied().map(Some).collect(),
            None => vec![None; self.names.len()],
        };
        if let Some(a) = animation {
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
                        self.skeleton, self.names[j]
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

    /// Whether every joint has a pose without an animation.
    pub(super) fn has_rest(&self) -> bool {
        self.rest.is_some()
    }
}

/// A mesh's joint influences.
pub(super) struct Influences {
    /// `geomBindTransform`.
    geom_bind: DMat4,
    /// Per point (`stride` of them), or one set for the whole mesh:
    /// (skeleton joint, weight), the weights summing to one, or all zero
    /// for a point no joint moves.
    influences: Vec<(usize, f64)>,
    stride: usize,
    rigid: bool,
}

/// The skeleton's joint number of each of the mesh's joint numbers: through
/// `skel:joints` when it is authored, else the skeleton's own.
fn skeleton_numbers(
    binding: &SkelBindingAPI,
    joints: &Joints,
    name: &str,
    path: &Path,
) -> Result<Vec<usize>, FormatError> {
    let skel_name = &joints.skeleton;
    let subset = binding
        .joint_subset()
        .map_err(|e| bad(path, format!("mesh {name}: skel:joints: {e:#}")))?;
    Ok(if subset.is_empty() {
        (0..joints.names.len()).collect()
    } else {
        let by_name: HashMap<&str, usize> = joints
            .names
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
    })
}

/// Each point's (skeleton joint, weight) pairs, `stride` of them, the
/// weights checked and normalised to sum to one.
fn weighted(
    indices: &[i32],
    weights: &[f32],
    stride: usize,
    to_skeleton: &[usize],
    name: &str,
    path: &Path,
) -> Result<Vec<(usize, f64)>, FormatError> {
    let mut influences = Vec::with_capacity(indices.len());
    for (e, (ids, ws)) in indices
        .chunks(stride)
        .zip(weights.chunks(stride))
        .enumerate()
    {
        let mut sum = 0.0;
        for (&i, &w) in ids.iter().zip(ws) {
            let w = f64::from(w);
            if !(w.is_finite() && w >= 0.0) {
                return Err(bad(
                    path,
                    format!("mesh {name}: point {e} has joint weight {w}; weights must be finite and not negative"),
                ));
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
    Ok(influences)
}

/// The joint influences of mesh `name` (with `points` points) bound by
/// `binding` to a skeleton with `joints`: its `indices` and `weights`,
/// checked; `None` when it has none.
pub(super) fn influences(
    binding: &SkelBindingAPI,
    joints: &Joints,
    indices: &[i32],
    weights: &[f32],
    points: usize,
    name: &str,
    path: &Path,
) -> Result<Option<Influences>, FormatError> {
    let err = |what: &'static str| {
        move |e: anyhow::Error| bad(path, format!("mesh {name}: {what}: {e:#}"))
    };
    let skel_name = &joints.skeleton;
    if indices.is_empty() && weights.is_empty() {
        return Ok(None);
    }
    if joints.names.is_empty() {
        return Err(bad(
            path,
            format!("mesh {name} has joint influences, but skeleton {skel_name} has no joints"),
        ));
    }
    if binding.skinning_method().map_err(err("skinningMethod"))? == SkinningMethod::DualQuaternion {
        return Err(bad(
            path,
            format!("mesh {name} asks for dual-quaternion skinning, which this reader does not do (only classicLinear)"),
        ));
    }
    let stride = binding.elements_per_element().map_err(err("elementSize"))?;
    let stride = usize::try_from(stride)
        .ok()
        .filter(|&s| s > 0)
        .ok_or_else(|| {
            bad(
                path,
                format!("mesh {name}: the joint influences' elementSize is {stride}"),
            )
        })?;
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
    let to_skeleton = skeleton_numbers(binding, joints, name, path)?;
    let influences = weighted(indices, weights, stride, &to_skeleton, name, path)?;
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
    Ok(Some(Influences {
        geom_bind,
        influences,
        stride,
        rigid,
    }))
}

impl Influences {
    /// The mesh's bind-pose `points` posed by the skinning transforms
    /// `skinning` (from [`Joints::pose`]), in the skeleton's space.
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
