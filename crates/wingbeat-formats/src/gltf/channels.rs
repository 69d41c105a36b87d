//! Animation channels: their keys, read and checked, and sampled with STEP,
//! LINEAR (spherical for rotations) or CUBICSPLINE interpolation.

use std::collections::HashMap;
use std::path::Path;

use glam::DQuat;
use gltf::animation::util::ReadOutputs;
use gltf::animation::{Interpolation, Property};

use super::bad;
use crate::error::FormatError;

/// A channel's keys.
#[derive(Debug, Clone)]
pub(super) struct Sampler {
    interpolation: Interpolation,
    pub(super) times: Vec<f64>,
    /// Per key `width` values, or for CUBICSPLINE `3 width` (in-tangent,
    /// value, out-tangent).
    values: Vec<f64>,
    width: usize,
}

impl Sampler {
    pub(super) fn at(&self, t: f64, rotation: bool) -> Vec<f64> {
        let w = self.width;
        let cubic = self.interpolation == Interpolation::CubicSpline;
        let stride = if cubic { 3 * w } else { w };
        let value = |k: usize| {
            let o = k * stride + if cubic { w } else { 0 };
            self.values[o..o + w].to_vec()
        };
        let n = self.times.len();
        if n == 1 || t <= self.times[0] {
            return value(0);
        }
        if t >= self.times[n - 1] {
            return value(n - 1);
        }
        let k = self.times.partition_point(|&x| x <= t) - 1;
        let (t0, t1) = (self.times[k], self.times[k + 1]);
        let h = t1 - t0;
        let s = (t - t0) / h;
        let out = match self.interpolation {
            Interpolation::Step => value(k),
            Interpolation::Linear if rotation => {
                let q = |v: Vec<f64>| DQuat::from_xyzw(v[0], v[1], v[2], v[3]);
                let r = q(value(k)).slerp(q(value(k + 1)), s);
                vec![r.x, r.y, r.z, r.w]
            }
            Interpolation::Linear => {
                let (a, b) = (value(k), value(k + 1));
                a.iter().zip(&b).map(|(a, b)| a + s * (b - a)).collect()
            }
            Interpolation::CubicSpline => {
                let v0 = value(k);
                let v1 = value(k + 1);
                let out0 = &self.values[k * stride + 2 * w..k * stride + 3 * w];
                let in1 = &self.values[(k + 1) * stride..(k + 1) * stride + w];
                let (s2, s3) = (s * s, s * s * s);
                (0..w)
                    .map(|i| {
                        (2.0 * s3 - 3.0 * s2 + 1.0) * v0[i]
                            + (s3 - 2.0 * s2 + s) * h * out0[i]
                            + (-2.0 * s3 + 3.0 * s2) * v1[i]
                            + (s3 - s2) * h * in1[i]
                    })
                    .collect()
            }
        };
        if rotation {
            let q = DQuat::from_xyzw(out[0], out[1], out[2], out[3]).normalize();
            vec![q.x, q.y, q.z, q.w]
        } else {
            out
        }
    }
}

/// One node's animated properties.
#[derive(Debug, Clone, Default)]
pub(super) struct NodeChannels {
    pub(super) translation: Option<Sampler>,
    pub(super) rotation: Option<Sampler>,
    pub(super) scale: Option<Sampler>,
    pub(super) weights: Option<Sampler>,
}

/// Why animations' channels could not be read together.
pub(super) enum Clash {
    /// Two animations animate the same property of the same node.
    Same(FormatError),
    /// A channel is malformed.
    Bad(FormatError),
}

impl Clash {
    pub(super) fn into_error(self) -> FormatError {
        match self {
            Clash::Same(e) | Clash::Bad(e) => e,
        }
    }
}

/// Every channel of `anims`, by target node, with its keys checked (finite,
/// increasing, as many values as the keys need); `label` names an
/// animation in messages.
pub(super) fn read_channels(
    anims: &[gltf::Animation],
    label: &impl Fn(&gltf::Animation) -> String,
    buffers: &[Vec<u8>],
    path: &Path,
) -> Result<HashMap<usize, NodeChannels>, Clash> {
    let mut channels: HashMap<usize, NodeChannels> = HashMap::new();
    // Which animation set each (node, property).
    let mut owner: HashMap<(usize, u8), String> = HashMap::new();
    for anim in anims {
        let anim_name = label(anim);
        read_one(anim, &anim_name, buffers, path, &mut channels, &mut owner)?;
    }
    Ok(channels)
}

/// One channel's keys and values as a sampler, checked (finite, keys
/// increasing, as many values as the keys need), and what it animates.
fn sampler_of(
    ch: &gltf::animation::Channel,
    buffers: &[Vec<u8>],
    at: &impl Fn(&str) -> Clash,
) -> Result<(Sampler, Property), Clash> {
    let get = |b: gltf::Buffer| buffers.get(b.index()).map(Vec::as_slice);
    let r = ch.reader(get);
    let times: Vec<f64> = r
        .read_inputs()
        .ok_or_else(|| at("its key times cannot be read"))?
        .map(f64::from)
        .collect();
    if times.is_empty() || times.iter().any(|t| !t.is_finite()) {
        return Err(at("key times must be finite and at least one"));
    }
    if times.windows(2).any(|w| w[1] <= w[0]) {
        return Err(at("key times must increase"));
    }
    // Translations and scales are floats by the specification; rotations
    // and weights may also be normalised integers, which the reader casts.
    let out = ch.sampler().output();
    if matches!(
        ch.target().property(),
        Property::Translation | Property::Scale
    ) && out.data_type() != gltf::accessor::DataType::F32
    {
        return Err(at(&format!(
            "its values (accessor {}) are {:?}; translations and scales are 32-bit floats",
            out.index(),
            out.data_type()
        )));
    }
    let (values, width, property): (Vec<f64>, usize, Property) = match r
        .read_outputs()
        .ok_or_else(|| at("its values cannot be read"))?
    {
        ReadOutputs::Translations(it) => (
            it.flatten().map(f64::from).collect(),
            3,
            Property::Translation,
        ),
        ReadOutputs::Scales(it) => (it.flatten().map(f64::from).collect(), 3, Property::Scale),
        ReadOutputs::Rotations(it) => (
            it.into_f32().flatten().map(f64::from).collect(),
            4,
            Property::Rotation,
        ),
        ReadOutputs::MorphTargetWeights(it) => {
            let v: Vec<f64> = it.into_f32().map(f64::from).collect();
            let keys = times.len()
                * if ch.sampler().interpolation() == Interpolation::CubicSpline {
                    3
                } else {
                    1
                };
            if !v.len().is_multiple_of(keys) || v.is_empty() {
                return Err(at("the number of weights is not a multiple of the keys"));
            }
            let w = v.len() / keys;
            (v, w, Property::MorphTargetWeights)
        }
    };
    let interpolation = ch.sampler().interpolation();
    let per_key = if interpolation == Interpolation::CubicSpline {
        3 * width
    } else {
        width
    };
    if values.len() != times.len() * per_key {
        return Err(at(&format!(
            "{} values for {} keys of {} numbers",
            values.len(),
            times.len(),
            per_key
        )));
    }
    if values.iter().any(|v| !v.is_finite()) {
        return Err(at("a value is not a finite number"));
    }
    Ok((
        Sampler {
            interpolation,
            times,
            values,
            width,
        },
        property,
    ))
}

fn read_one(
    anim: &gltf::Animation,
    anim_name: &str,
    buffers: &[Vec<u8>],
    path: &Path,
    channels: &mut HashMap<usize, NodeChannels>,
    owner: &mut HashMap<(usize, u8), String>,
) -> Result<(), Clash> {
    for (ci, ch) in anim.channels().enumerate() {
        let at = |m: &str| {
            Clash::Bad(bad(
                path,
                format!("animation `{anim_name}`, channel {ci}: {m}"),
            ))
        };
        let (s, property) = sampler_of(&ch, buffers, &at)?;
        let node = ch.target().node().index();
        let (key, what) = match property {
            Property::Translation => (0, "translation"),
            Property::Rotation => (1, "rotation"),
            Property::Scale => (2, "scale"),
            Property::MorphTargetWeights => (3, "weights"),
        };
        if let Some(first) = owner.insert((node, key), anim_name.to_string()) {
            if first == anim_name {
                return Err(at(&format!(
                    "node {node}'s {what} is animated twice in this animation"
                )));
            }
            return Err(Clash::Same(bad(
                path,
                format!(
                    "animations `{first}` and `{anim_name}` both animate node {node}'s {what}, so they cannot be played together; choose one with --animation NAME|INDEX"
                ),
            )));
        }
        let e = channels.entry(node).or_default();
        match property {
            Property::Translation => e.translation = Some(s),
            Property::Rotation => e.rotation = Some(s),
            Property::Scale => e.scale = Some(s),
            Property::MorphTargetWeights => e.weights = Some(s),
        }
    }
    Ok(())
}
