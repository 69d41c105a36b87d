//! The transforms that place a mesh's points in the stage: the prim's own
//! and its `Xform` and `SkelRoot` ancestors' (or, for a mesh skinned by
//! joints, its skeleton's and the skeleton's ancestors').

use std::path::Path;

use glam::DMat4;
use openusd::schemas::geom::{self, Xformable};
use openusd::schemas::skel;
use openusd::sdf;
use openusd::usd::{self, SchemaBase, Stage, TimeCode};

use super::{bad, Part};
use crate::error::FormatError;

/// A USD matrix (row-vector convention, stored row by row) as a glam one
/// (column vectors): the same numbers read column by column.
pub(super) fn matrix(m: &openusd::gf::Matrix4d) -> DMat4 {
    DMat4::from_cols_array(&m.0)
}

/// A prim whose transform applies to a mesh.
pub(super) enum Transformed {
    Mesh(geom::Mesh),
    Xform(geom::Xform),
    SkelRoot(skel::SkelRoot),
    Skeleton(skel::Skeleton),
}

impl Transformed {
    fn local(&self, t: f64) -> anyhow::Result<openusd::gf::Matrix4d> {
        let t = TimeCode::new(t);
        match self {
            Transformed::Mesh(m) => m.local_to_parent_transform(t),
            Transformed::Xform(x) => x.local_to_parent_transform(t),
            Transformed::SkelRoot(x) => x.local_to_parent_transform(t),
            Transformed::Skeleton(x) => x.local_to_parent_transform(t),
        }
    }

    fn resets(&self) -> bool {
        match self {
            Transformed::Mesh(m) => m.resets_xform_stack(),
            Transformed::Xform(x) => x.resets_xform_stack(),
            Transformed::SkelRoot(x) => x.resets_xform_stack(),
            Transformed::Skeleton(x) => x.resets_xform_stack(),
        }
        .unwrap_or(false)
    }

    pub(super) fn prim(&self) -> &usd::Prim {
        match self {
            Transformed::Mesh(m) => m.prim(),
            Transformed::Xform(x) => x.prim(),
            Transformed::SkelRoot(x) => x.prim(),
            Transformed::Skeleton(x) => x.prim(),
        }
    }

    /// The prim at `at` as a transformable ancestor, if it is one this
    /// reader evaluates.
    fn ancestor(stage: &Stage, at: &sdf::Path) -> Option<Transformed> {
        if let Ok(Some(x)) = geom::Xform::get(stage, at.clone()) {
            return Some(Transformed::Xform(x));
        }
        if let Ok(Some(x)) = skel::SkelRoot::get(stage, at.clone()) {
            return Some(Transformed::SkelRoot(x));
        }
        None
    }
}

/// The transforms that place `first`'s points (a mesh's, or a skeleton's
/// for a mesh its joints skin): its own, then each ancestor's until one
/// resets the stack (checked for held samples).
pub(super) fn transform_chain(
    stage: &Stage,
    first: Transformed,
    path: &Path,
) -> Result<Vec<Transformed>, FormatError> {
    let what = format!(
        "{} {}",
        if matches!(first, Transformed::Skeleton(_)) {
            "skeleton"
        } else {
            "mesh"
        },
        first.prim().path().as_str()
    );
    let mut resets = first.resets();
    let mut up = first.prim().path().parent();
    let mut chain = vec![first];
    while let Some(a) = up.filter(|a| *a != sdf::Path::abs_root()) {
        if resets {
            break;
        }
        if let Some(x) = Transformed::ancestor(stage, &a) {
            resets = x.resets();
            chain.push(x);
        } else {
            let prim = stage.prim(a.clone());
            if prim
                .attribute("xformOpOrder")
                .get::<sdf::Value>()
                .ok()
                .flatten()
                .is_some()
            {
                let kind = prim.type_name().ok().flatten();
                return Err(bad(
                    path,
                    format!(
                        "{what} lies under {} (a {}), whose transform this reader does not evaluate (only Xform and SkelRoot prims')",
                        a.as_str(),
                        kind.as_ref().map_or("prim without a type", |k| k.as_str())
                    ),
                ));
            }
        }
        up = a.parent();
    }
    for x in &chain {
        held_samples(x, path)?;
    }
    Ok(chain)
}

/// Refuses a scalar transform op whose time samples a text file writes as
/// whole numbers (`1: 90`): the `openusd` reader keeps those as integers,
/// which it holds from sample to sample instead of interpolating, so the
/// motion between samples would be wrong.
fn held_samples(x: &Transformed, path: &Path) -> Result<(), FormatError> {
    let prim = x.prim();
    let order = match prim.attribute("xformOpOrder").get::<sdf::Value>() {
        Ok(Some(sdf::Value::TokenVec(v))) => {
            v.into_iter().map(|t| t.as_str().to_string()).collect()
        }
        _ => Vec::new(),
    };
    for op in order {
        let name = op.strip_prefix("!invert!").unwrap_or(&op);
        let Ok(Some(samples)) = prim.attribute(name).time_samples() else {
            continue;
        };
        if samples.len() > 1
            && samples
                .iter()
                .any(|(_, v)| matches!(v, sdf::Value::Int64(_) | sdf::Value::Int(_)))
        {
            return Err(bad(
                path,
                format!(
                    "{} {name}: its time samples are written as whole numbers (such as `1: 90`), which the USD reader holds from sample to sample instead of interpolating; write them with a decimal point (`1: 90.0`) or save the stage as .usdc",
                    prim.path().as_str()
                ),
            ));
        }
    }
    Ok(())
}

/// The transform from the mesh's points to the stage's space at time `t`.
pub(super) fn world_transform(p: &Part, t: f64, path: &Path) -> Result<DMat4, FormatError> {
    let mut m = DMat4::IDENTITY;
    for x in &p.chain {
        let local = x.local(t).map_err(|e| {
            bad(
                path,
                format!("{}: its transform: {e:#}", x.prim().path().as_str()),
            )
        })?;
        // The ancestors' transforms apply after the prim's own.
        m = matrix(&local) * m;
    }
    Ok(m)
}
