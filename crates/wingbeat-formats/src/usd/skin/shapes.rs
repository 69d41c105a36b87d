//! Blend shapes (Blender's shape keys): offsets added to a mesh's points in
//! proportion to the animation's weights.

use std::path::Path;

use glam::DVec3;
use openusd::schemas::skel::{BlendShape, SkelBindingAPI};
use openusd::usd::Stage;

use super::super::bad;
use crate::error::FormatError;

/// A blend shape: its name and its offsets (the point each moves, and by
/// how much at weight one, in the mesh's units).
pub(super) struct Shape {
    pub(super) name: String,
    offsets: Vec<(usize, DVec3)>,
}

/// The blend shapes of mesh `name`: its `skel:blendShapes` `names`, naming
/// its `skel:blendShapeTargets`, checked against its `points`.
pub(super) fn shapes(
    stage: &Stage,
    binding: &SkelBindingAPI,
    names: Vec<String>,
    name: &str,
    points: usize,
    path: &Path,
) -> Result<Vec<Shape>, FormatError> {
    let err = |e: anyhow::Error| bad(path, format!("mesh {name}: its blend shapes: {e:#}"));
    let targets = binding.blend_shape_targets().map_err(err)?;
    if names.len() != targets.len() {
        return Err(bad(
            path,
            format!(
                "mesh {name} names {} blend shapes (skel:blendShapes) but has {} skel:blendShapeTargets",
                names.len(),
                targets.len()
            ),
        ));
    }
    let mut out = Vec::with_capacity(names.len());
    for (shape_name, target) in names.into_iter().zip(targets) {
        let at = target.as_str().to_string();
        let Some(shape) = BlendShape::get(stage, target).map_err(err)? else {
            return Err(bad(
                path,
                format!("mesh {name}: its blend shape target {at} is not a BlendShape prim"),
            ));
        };
        let shape_err = |e: anyhow::Error| bad(path, format!("blend shape {at}: {e:#}"));
        if !shape.inbetweens().map_err(shape_err)?.is_empty() {
            return Err(bad(
                path,
                format!(
                    "blend shape {at} has inbetween shapes, which this reader does not evaluate"
                ),
            ));
        }
        let offsets = shape.offsets().map_err(shape_err)?;
        let ids = shape.point_indices().map_err(shape_err)?;
        let ids: Vec<i64> = if ids.is_empty() {
            (0..points as i64).collect()
        } else {
            ids.into_iter().map(i64::from).collect()
        };
        if offsets.len() != ids.len() {
            return Err(bad(
                path,
                format!(
                    "blend shape {at} has {} offsets for {} points",
                    offsets.len(),
                    ids.len()
                ),
            ));
        }
        let mut moved = Vec::with_capacity(ids.len());
        for (&i, o) in ids.iter().zip(&offsets) {
            let Some(i) = usize::try_from(i).ok().filter(|&i| i < points) else {
                return Err(bad(
                    path,
                    format!("blend shape {at} moves point {i}, but mesh {name} has {points}"),
                ));
            };
            let o = DVec3::new(o.x.into(), o.y.into(), o.z.into());
            if !o.is_finite() {
                return Err(bad(
                    path,
                    format!("blend shape {at}: the offset of point {i} is not finite"),
                ));
            }
            moved.push((i, o));
        }
        out.push(Shape {
            name: shape_name,
            offsets: moved,
        });
    }
    Ok(out)
}

/// Adds each shape's offsets, times its weight, to `points`.
pub(super) fn apply(shapes: &[Shape], weights: &[f64], points: &mut [DVec3]) {
    for (s, &w) in shapes.iter().zip(weights) {
        if w != 0.0 {
            for &(i, o) in &s.offsets {
                points[i] += w * o;
            }
        }
    }
}
