//! glTF 2.0 animations (`.gltf` with its buffers, or `.glb`), read with the
//! `gltf` crate and evaluated here at a chosen frame rate.
//!
//! What moves the mesh: the node hierarchy's translation, rotation and scale
//! channels, a skin (joints, weights `JOINTS_0/WEIGHTS_0` and
//! `JOINTS_1/WEIGHTS_1`, inverse bind matrices), and morph targets (the
//! node's `weights` channel, else the node's or the mesh's default
//! weights), with STEP, LINEAR (spherical for rotations) and CUBICSPLINE
//! interpolation as the glTF specification defines them. Each primitive
//! (triangles only) becomes a face group named `mesh/node` (with `#k` for
//! its k-th primitive when a mesh has several). Vertices that glTF
//! duplicates with identical inputs (position, joints, weights, morph
//! offsets) are welded, so neighbouring triangles share their edges.
//!
//! Units: glTF is in metres, y up, +z forward, so by default positions map
//! to wingbeat's x forward, y up, z side as `(z, y, -x)`; another
//! [`AxisMap`] can be given.

use std::collections::HashMap;
use std::path::Path;

use base64::Engine as _;
use glam::{DMat4, DQuat, DVec3};
use gltf::animation::util::ReadOutputs;
use gltf::animation::{Interpolation, Property};
use rayon::prelude::*;
use wingbeat_core::{AnimatedMesh, AxisMap, Timing, Topology};

use crate::error::FormatError;

/// Which animation of the file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum AnimationChoice {
    /// By its index (0-based).
    Index(usize),
    /// By its name.
    Name(String),
}

impl AnimationChoice {
    /// A number is an index, anything else a name.
    #[must_use]
    pub fn parse(s: &str) -> AnimationChoice {
        s.parse().map_or_else(
            |_| AnimationChoice::Name(s.to_string()),
            AnimationChoice::Index,
        )
    }
}

/// How to read a glTF animation.
#[derive(Debug, Clone, PartialEq)]
pub struct GltfOptions {
    /// The animation; the first when `None`.
    pub animation: Option<AnimationChoice>,
    /// Only the meshes whose mesh or node name is this.
    pub mesh_name: Option<String>,
    /// Frames per second to sample at; `None` for the rate of the keys (one
    /// frame per smallest key interval).
    pub fps: Option<f64>,
    /// The animation is one period (the last key's time is the first's, one
    /// period on); otherwise an open clip whose last frame is the last key.
    pub periodic: bool,
    /// Metres per file unit (glTF's unit is the metre).
    pub scale: f64,
    /// Reverse every triangle's winding.
    pub flip_normals: bool,
    /// File axes to wingbeat's; [`gltf_axes`] for glTF's own convention.
    pub axes: AxisMap,
}

/// glTF's convention (y up, +z forward) as an axis map: `(z, y, -x)`.
#[must_use]
pub fn gltf_axes() -> AxisMap {
    AxisMap::from_up_forward("y", "z").expect("a valid axis pair")
}

/// What was read, for the summary.
#[derive(Debug, Clone, PartialEq)]
pub struct GltfInfo {
    /// The animation's name (or `animation N`).
    pub animation: String,
    /// Frames per second used.
    pub fps: f64,
    /// Whether the rate came from the keys rather than the user.
    pub fps_from_keys: bool,
    /// Duration of the animation's keys (s).
    pub duration: f64,
    /// The face groups, `mesh/node`.
    pub groups: Vec<String>,
}

/// A channel's keys.
#[derive(Debug, Clone)]
struct Sampler {
    interpolation: Interpolation,
    times: Vec<f64>,
    /// Per key `width` values, or for CUBICSPLINE `3 width` (in-tangent,
    /// value, out-tangent).
    values: Vec<f64>,
    width: usize,
}

impl Sampler {
    fn at(&self, t: f64, rotation: bool) -> Vec<f64> {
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
struct NodeChannels {
    translation: Option<Sampler>,
    rotation: Option<Sampler>,
    scale: Option<Sampler>,
    weights: Option<Sampler>,
}

/// One primitive instance, welded, ready to pose.
#[derive(Debug, Clone)]
struct Part {
    node: usize,
    base: Vec<DVec3>,
    /// Morph offsets per target, per vertex.
    targets: Vec<Vec<DVec3>>,
    default_weights: Vec<f64>,
    /// Per vertex: (joint node index, weight) pairs, when skinned.
    skin: Option<Vec<Vec<(usize, f64)>>>,
    /// Inverse bind matrix per joint node index, when skinned.
    inverse_bind: HashMap<usize, DMat4>,
    triangles: Vec<[u32; 3]>,
}

fn bad(path: &Path, message: impl Into<String>) -> FormatError {
    FormatError::content(path, message)
}

/// Reads a glTF animation into an animated mesh.
pub fn read(path: &Path, options: &GltfOptions) -> Result<(AnimatedMesh, GltfInfo), FormatError> {
    let bytes = std::fs::read(path).map_err(|e| FormatError::io(path, e))?;
    parse(&bytes, path, options)
}

/// Parses glTF or GLB bytes; `path` names the file in errors and locates
/// external buffers.
pub fn parse(
    bytes: &[u8],
    path: &Path,
    options: &GltfOptions,
) -> Result<(AnimatedMesh, GltfInfo), FormatError> {
    // The gltf crate indexes some fields of a document it has validated
    // without checking them again; a malformed file that reaches such a
    // place is reported as a bad file rather than ending the program.
    std::panic::catch_unwind(|| parse_checked(bytes, path, options)).unwrap_or_else(|_| {
        Err(bad(
            path,
            "not a valid glTF 2.0 file (the glTF reader failed on it)",
        ))
    })
}

fn parse_checked(
    bytes: &[u8],
    path: &Path,
    options: &GltfOptions,
) -> Result<(AnimatedMesh, GltfInfo), FormatError> {
    if !(options.scale.is_finite() && options.scale > 0.0) {
        return Err(bad(
            path,
            format!("unit scale must be positive, got {}", options.scale),
        ));
    }
    precheck(bytes, path)?;
    let g = gltf::Gltf::from_slice(bytes)
        .map_err(|e| bad(path, format!("not a valid glTF 2.0 file: {e}")))?;
    let buffers = load_buffers(&g, path)?;
    check_accessors(&g.document, &buffers, path)?;
    let doc = &g.document;
    let get = |b: gltf::Buffer| buffers.get(b.index()).map(Vec::as_slice);

    // The animation.
    let anims: Vec<gltf::Animation> = doc.animations().collect();
    let names = || {
        anims
            .iter()
            .map(|a| format!("{} ({})", a.index(), a.name().unwrap_or("unnamed")))
            .collect::<Vec<_>>()
            .join(", ")
    };
    if anims.is_empty() {
        return Err(bad(
            path,
            "has no animations; wingbeat needs an animated wing",
        ));
    }
    let anim = match &options.animation {
        None => anims[0].clone(),
        Some(AnimationChoice::Index(i)) => anims
            .get(*i)
            .cloned()
            .ok_or_else(|| bad(path, format!("has no animation {i}; it has: {}", names())))?,
        Some(AnimationChoice::Name(n)) => anims
            .iter()
            .find(|a| a.name() == Some(n.as_str()))
            .cloned()
            .ok_or_else(|| {
                bad(
                    path,
                    format!("has no animation named `{n}`; it has: {}", names()),
                )
            })?,
    };
    let anim_name = anim
        .name()
        .map_or_else(|| format!("animation {}", anim.index()), str::to_string);
    let mut channels: HashMap<usize, NodeChannels> = HashMap::new();
    for (ci, ch) in anim.channels().enumerate() {
        let at = |m: &str| bad(path, format!("animation `{anim_name}`, channel {ci}: {m}"));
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
                if v.len() % keys != 0 || v.is_empty() {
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
        let s = Sampler {
            interpolation,
            times,
            values,
            width,
        };
        let e = channels.entry(ch.target().node().index()).or_default();
        match property {
            Property::Translation => e.translation = Some(s),
            Property::Rotation => e.rotation = Some(s),
            Property::Scale => e.scale = Some(s),
            Property::MorphTargetWeights => e.weights = Some(s),
        }
    }
    let all = || {
        channels.values().flat_map(|c| {
            [&c.translation, &c.rotation, &c.scale, &c.weights]
                .into_iter()
                .flatten()
        })
    };
    let t0 = all().map(|s| s.times[0]).fold(f64::INFINITY, f64::min);
    let t1 = all()
        .map(|s| s.times[s.times.len() - 1])
        .fold(f64::NEG_INFINITY, f64::max);
    let duration = t1 - t0;
    if !(duration > 0.0) {
        return Err(bad(
            path,
            format!("animation `{anim_name}` has no duration: all its keys are at {t0} s"),
        ));
    }
    let (fps, from_keys) = match options.fps {
        Some(f) if f.is_finite() && f > 0.0 => (f, false),
        Some(f) => return Err(bad(path, format!("--fps must be positive, got {f}"))),
        None => {
            let step = all()
                .flat_map(|s| s.times.windows(2).map(|w| w[1] - w[0]))
                .fold(f64::INFINITY, f64::min);
            (1.0 / step, true)
        }
    };
    let intervals_f = (duration * fps).round().max(1.0);
    let frames_f = intervals_f + if options.periodic { 0.0 } else { 1.0 };
    if !(3.0..=1_000_000.0).contains(&frames_f) {
        let frames = frames_f;
        return Err(bad(
            path,
            format!(
                "animation `{anim_name}` lasts {duration} s, which at {fps:.3} frames/s {} gives {frames} frames; give --fps for 3 to 1000000",
                if from_keys { "(the rate of its keys)" } else { "" }
            ),
        ));
    }
    let (intervals, frames) = (intervals_f as usize, frames_f as usize);
    let dt = duration / intervals as f64;

    // The scene's node tree.
    let scene = doc
        .default_scene()
        .or_else(|| doc.scenes().next())
        .ok_or_else(|| bad(path, "has no scene"))?;
    let n_nodes = doc.nodes().count();
    let mut parent: Vec<Option<usize>> = vec![None; n_nodes];
    let mut order: Vec<usize> = Vec::new();
    let mut stack: Vec<gltf::Node> = scene.nodes().collect();
    let mut seen = vec![false; n_nodes];
    while let Some(n) = stack.pop() {
        if std::mem::replace(&mut seen[n.index()], true) {
            return Err(bad(
                path,
                format!("node {} appears twice in the scene's tree", n.index()),
            ));
        }
        order.push(n.index());
        for c in n.children() {
            parent[c.index()] = Some(n.index());
            stack.push(c);
        }
    }
    let rest: Vec<(DVec3, DQuat, DVec3)> = doc
        .nodes()
        .map(|n| {
            let (t, r, s) = n.transform().decomposed();
            (
                DVec3::from_array(t.map(f64::from)),
                DQuat::from_array(r.map(f64::from)).normalize(),
                DVec3::from_array(s.map(f64::from)),
            )
        })
        .collect();

    // The primitives.
    let mut parts = Vec::new();
    let mut group_names = Vec::new();
    for &ni in &order {
        let node = doc.nodes().nth(ni).expect("node index from the document");
        let Some(mesh) = node.mesh() else { continue };
        let mesh_name = mesh
            .name()
            .map_or_else(|| format!("mesh{}", mesh.index()), str::to_string);
        let node_name = node
            .name()
            .map_or_else(|| format!("node{ni}"), str::to_string);
        if let Some(want) = &options.mesh_name {
            if want != &mesh_name && want != &node_name {
                continue;
            }
        }
        let prims: Vec<gltf::Primitive> = mesh.primitives().collect();
        for (pi, prim) in prims.iter().enumerate() {
            let label = if prims.len() > 1 {
                format!("{mesh_name}/{node_name}#{pi}")
            } else {
                format!("{mesh_name}/{node_name}")
            };
            parts.push(read_part(&node, &mesh, prim, &buffers, path, &label)?);
            group_names.push(label);
        }
    }
    if parts.is_empty() {
        return Err(bad(
            path,
            match &options.mesh_name {
                Some(n) => format!("has no mesh or node named `{n}` in its scene"),
                None => "has no mesh in its scene".to_string(),
            },
        ));
    }

    // Topology: parts one after another.
    let mut polygons = Vec::new();
    let mut groups = Vec::new();
    let mut offset = 0u32;
    for (part, name) in parts.iter().zip(&group_names) {
        let first = polygons.len() as u32;
        for t in &part.triangles {
            let mut f = vec![t[0] + offset, t[1] + offset, t[2] + offset];
            if options.flip_normals {
                f.reverse();
            }
            polygons.push(f);
        }
        groups.push((name.clone(), (first..polygons.len() as u32).collect()));
        offset += part.base.len() as u32;
    }
    let topology = Topology::with_groups(offset as usize, &polygons, groups)
        .map_err(|e| FormatError::core(path, e))?;

    // Pose every frame.
    let (scale, axes) = (options.scale, options.axes);
    let positions: Vec<Vec<DVec3>> = (0..frames)
        .into_par_iter()
        .map(|k| {
            let t = t0 + k as f64 * dt;
            let global = globals(t, &order, &parent, &rest, &channels);
            let mut out = Vec::with_capacity(offset as usize);
            for part in &parts {
                pose_part(part, t, &global, &channels, &mut out);
            }
            out.into_iter().map(|p| axes.apply(p * scale)).collect()
        })
        .collect();
    let mesh = AnimatedMesh::new(
        topology,
        positions,
        Timing {
            dt,
            periodic: options.periodic,
        },
    )
    .map_err(|e| FormatError::core(path, e))?;
    Ok((
        mesh,
        GltfInfo {
            animation: anim_name,
            fps: 1.0 / dt,
            fps_from_keys: from_keys,
            duration,
            groups: group_names,
        },
    ))
}

/// Every node's global matrix at time `t`.
fn globals(
    t: f64,
    order: &[usize],
    parent: &[Option<usize>],
    rest: &[(DVec3, DQuat, DVec3)],
    channels: &HashMap<usize, NodeChannels>,
) -> Vec<DMat4> {
    let mut g = vec![DMat4::IDENTITY; rest.len()];
    // `order` lists every parent before its children.
    for &n in order {
        let (mut tr, mut rot, mut sc) = rest[n];
        if let Some(c) = channels.get(&n) {
            if let Some(s) = &c.translation {
                tr = DVec3::from_slice(&s.at(t, false));
            }
            if let Some(s) = &c.rotation {
                let v = s.at(t, true);
                rot = DQuat::from_xyzw(v[0], v[1], v[2], v[3]);
            }
            if let Some(s) = &c.scale {
                sc = DVec3::from_slice(&s.at(t, false));
            }
        }
        let local = DMat4::from_scale_rotation_translation(sc, rot, tr);
        g[n] = match parent[n] {
            Some(p) => g[p] * local,
            None => local,
        };
    }
    g
}

fn pose_part(
    part: &Part,
    t: f64,
    global: &[DMat4],
    channels: &HashMap<usize, NodeChannels>,
    out: &mut Vec<DVec3>,
) {
    let weights = channels
        .get(&part.node)
        .and_then(|c| c.weights.as_ref())
        .map_or_else(|| part.default_weights.clone(), |s| s.at(t, false));
    let joint_mats: HashMap<usize, DMat4> = part
        .inverse_bind
        .iter()
        .map(|(&j, ib)| (j, global[j] * *ib))
        .collect();
    for (v, &b) in part.base.iter().enumerate() {
        let mut p = b;
        for (target, w) in part.targets.iter().zip(&weights) {
            p += target[v] * *w;
        }
        let q = match &part.skin {
            Some(skin) => {
                let mut m = DMat4::ZERO;
                for &(j, w) in &skin[v] {
                    m += joint_mats[&j] * w;
                }
                m.transform_point3(p)
            }
            None => global[part.node].transform_point3(p),
        };
        out.push(q);
    }
}

fn read_part(
    node: &gltf::Node,
    mesh: &gltf::Mesh,
    prim: &gltf::Primitive,
    buffers: &[Vec<u8>],
    path: &Path,
    label: &str,
) -> Result<Part, FormatError> {
    let get = |b: gltf::Buffer| buffers.get(b.index()).map(Vec::as_slice);
    let at = |m: &str| bad(path, format!("{label}: {m}"));
    if prim.mode() != gltf::mesh::Mode::Triangles {
        return Err(at(&format!(
            "primitive mode {:?} is not read; export triangles",
            prim.mode()
        )));
    }
    let r = prim.reader(get);
    let raw: Vec<DVec3> = r
        .read_positions()
        .ok_or_else(|| at("has no POSITION attribute"))?
        .map(|p| DVec3::from_array(p.map(f64::from)))
        .collect();
    let n = raw.len();
    if raw.iter().any(|p| !p.is_finite()) {
        return Err(at("a position is not finite"));
    }
    let indices: Vec<u32> = match r.read_indices() {
        Some(i) => i.into_u32().collect(),
        None => (0..n as u32).collect(),
    };
    if indices.len() % 3 != 0 {
        return Err(at(&format!(
            "{} indices do not make whole triangles",
            indices.len()
        )));
    }
    if let Some(&i) = indices.iter().find(|&&i| i as usize >= n) {
        return Err(at(&format!("index {i} is past its {n} vertices")));
    }
    let mut targets: Vec<Vec<DVec3>> = Vec::new();
    for (ti, (pos, _, _)) in r.read_morph_targets().enumerate() {
        let d: Vec<DVec3> = match pos {
            Some(it) => it.map(|p| DVec3::from_array(p.map(f64::from))).collect(),
            None => vec![DVec3::ZERO; n],
        };
        if d.len() != n || d.iter().any(|p| !p.is_finite()) {
            return Err(at(&format!(
                "morph target {ti} does not give a finite offset for each of the {n} vertices"
            )));
        }
        targets.push(d);
    }
    let default_weights: Vec<f64> = node.weights().or_else(|| mesh.weights()).map_or_else(
        || vec![0.0; targets.len()],
        |w| w.iter().map(|&x| f64::from(x)).collect(),
    );
    let mut inverse_bind = HashMap::new();
    let skin = match node.skin() {
        None => None,
        Some(sk) => {
            let joints: Vec<usize> = sk.joints().map(|j| j.index()).collect();
            let ibms: Vec<DMat4> = match sk.reader(get).read_inverse_bind_matrices() {
                Some(it) => it
                    .map(|m| DMat4::from_cols_array_2d(&m.map(|c| c.map(f64::from))))
                    .collect(),
                None => vec![DMat4::IDENTITY; joints.len()],
            };
            if ibms.len() < joints.len() {
                return Err(at("the skin has fewer inverse bind matrices than joints"));
            }
            for (j, m) in joints.iter().zip(&ibms) {
                inverse_bind.insert(*j, *m);
            }
            let mut per_vertex: Vec<Vec<(usize, f64)>> = vec![Vec::new(); n];
            for set in 0..2 {
                let (Some(js), Some(ws)) = (r.read_joints(set), r.read_weights(set)) else {
                    if set == 0 {
                        return Err(at("is skinned but has no JOINTS_0/WEIGHTS_0"));
                    }
                    break;
                };
                for (v, (j, w)) in js.into_u16().zip(ws.into_f32()).enumerate().take(n) {
                    for c in 0..4 {
                        let w = f64::from(w[c]);
                        if w == 0.0 {
                            continue;
                        }
                        let node = *joints.get(j[c] as usize).ok_or_else(|| {
                            at(&format!(
                                "vertex {v} names joint {} of a skin with {}",
                                j[c],
                                joints.len()
                            ))
                        })?;
                        if !w.is_finite() || w < 0.0 {
                            return Err(at(&format!("vertex {v} has weight {w}")));
                        }
                        per_vertex[v].push((node, w));
                    }
                }
            }
            for (v, list) in per_vertex.iter_mut().enumerate() {
                let total: f64 = list.iter().map(|x| x.1).sum();
                if !(total > 0.0) {
                    return Err(at(&format!("vertex {v} has no joint weight")));
                }
                // The specification asks for weights that sum to one; small
                // export rounding is normalised away.
                for x in list.iter_mut() {
                    x.1 /= total;
                }
            }
            Some(per_vertex)
        }
    };
    // Weld vertices whose inputs are identical.
    let key = |v: usize| {
        let mut k: Vec<u64> = raw[v].to_array().iter().map(|x| x.to_bits()).collect();
        for t in &targets {
            k.extend(t[v].to_array().iter().map(|x| x.to_bits()));
        }
        if let Some(s) = &skin {
            for &(j, w) in &s[v] {
                k.push(j as u64);
                k.push(w.to_bits());
            }
        }
        k
    };
    let mut map: HashMap<Vec<u64>, u32> = HashMap::new();
    let mut remap = Vec::with_capacity(n);
    let mut keep = Vec::new();
    for v in 0..n {
        let next = keep.len() as u32;
        let id = *map.entry(key(v)).or_insert(next);
        if id == next {
            keep.push(v);
        }
        remap.push(id);
    }
    let triangles = indices
        .chunks(3)
        .map(|t| {
            [
                remap[t[0] as usize],
                remap[t[1] as usize],
                remap[t[2] as usize],
            ]
        })
        .collect();
    Ok(Part {
        node: node.index(),
        base: keep.iter().map(|&v| raw[v]).collect(),
        targets: targets
            .iter()
            .map(|t| keep.iter().map(|&v| t[v]).collect())
            .collect(),
        default_weights,
        skin: skin.map(|s| keep.iter().map(|&v| s[v].clone()).collect()),
        inverse_bind,
        triangles,
    })
}

/// The JSON document of glTF or GLB bytes, when it can be found and parsed.
fn json_of(bytes: &[u8]) -> Option<serde_json::Value> {
    let text = if bytes.starts_with(b"glTF") {
        let len = u32::from_le_bytes(bytes.get(12..16)?.try_into().ok()?) as usize;
        bytes.get(20..20usize.checked_add(len)?)?
    } else {
        bytes
    };
    serde_json::from_slice(text).ok()
}

/// Checks what the gltf crate's validation indexes without checking: each
/// primitive's attribute and morph-target accessors must exist.
fn precheck(bytes: &[u8], path: &Path) -> Result<(), FormatError> {
    let Some(doc) = json_of(bytes) else {
        return Ok(()); // the parser gives the error
    };
    fn list(v: &serde_json::Value) -> Vec<&serde_json::Value> {
        v.as_array().map_or(Vec::new(), |a| a.iter().collect())
    }
    let one_of = |v: &serde_json::Value, allowed: &[&str], what: String| {
        if v.is_null() || v.as_str().is_some_and(|s| allowed.contains(&s)) {
            Ok(())
        } else {
            Err(bad(
                path,
                format!("{what} is {v}; it must be one of {}", allowed.join(", ")),
            ))
        }
    };
    for (ai, a) in list(&doc["animations"]).into_iter().enumerate() {
        for (si, smp) in list(&a["samplers"]).into_iter().enumerate() {
            one_of(
                &smp["interpolation"],
                &["LINEAR", "STEP", "CUBICSPLINE"],
                format!("animation {ai}, sampler {si}: interpolation"),
            )?;
        }
        for (ci, ch) in list(&a["channels"]).into_iter().enumerate() {
            one_of(
                &ch["target"]["path"],
                &["translation", "rotation", "scale", "weights"],
                format!("animation {ai}, channel {ci}: target path"),
            )?;
        }
    }
    for (i, a) in list(&doc["accessors"]).into_iter().enumerate() {
        one_of(
            &a["type"],
            &["SCALAR", "VEC2", "VEC3", "VEC4", "MAT2", "MAT3", "MAT4"],
            format!("accessor {i}: type"),
        )?;
        if !a["componentType"]
            .as_u64()
            .is_some_and(|c| [5120, 5121, 5122, 5123, 5125, 5126].contains(&c))
        {
            return Err(bad(
                path,
                format!(
                    "accessor {i}: componentType {} is not a glTF component type",
                    a["componentType"]
                ),
            ));
        }
    }
    let accessors = doc["accessors"].as_array().map_or(0, Vec::len);
    let meshes = doc["meshes"].as_array().map_or(&[][..], Vec::as_slice);
    for (mi, m) in meshes.iter().enumerate() {
        let prims = m["primitives"].as_array().map_or(&[][..], Vec::as_slice);
        for (pi, p) in prims.iter().enumerate() {
            let mut maps = vec![&p["attributes"]];
            if let Some(t) = p["targets"].as_array() {
                maps.extend(t.iter());
            }
            for map in maps {
                let Some(obj) = map.as_object() else { continue };
                for (name, v) in obj {
                    if v.as_u64().is_none_or(|i| i as usize >= accessors) {
                        return Err(bad(
                            path,
                            format!("mesh {mi}, primitive {pi}: attribute {name} names accessor {v}, but the file has {accessors}"),
                        ));
                    }
                }
            }
        }
    }
    Ok(())
}

/// The buffers' bytes: the GLB's binary chunk, data URIs, or files beside
/// the glTF.
fn load_buffers(g: &gltf::Gltf, path: &Path) -> Result<Vec<Vec<u8>>, FormatError> {
    let mut out = Vec::new();
    for b in g.document.buffers() {
        let data = match b.source() {
            gltf::buffer::Source::Bin => g.blob.clone().ok_or_else(|| {
                bad(
                    path,
                    format!(
                        "buffer {} refers to a binary chunk the file does not have",
                        b.index()
                    ),
                )
            })?,
            gltf::buffer::Source::Uri(uri) => {
                if let Some(rest) = uri.strip_prefix("data:") {
                    let (_, b64) = rest.split_once(";base64,").ok_or_else(|| {
                        bad(
                            path,
                            format!("buffer {}: only base64 data URIs are read", b.index()),
                        )
                    })?;
                    base64::engine::general_purpose::STANDARD
                        .decode(b64)
                        .map_err(|e| bad(path, format!("buffer {}: bad base64: {e}", b.index())))?
                } else {
                    let file = path.parent().unwrap_or(Path::new(".")).join(uri);
                    std::fs::read(&file).map_err(|e| FormatError::io(&file, e))?
                }
            }
        };
        if data.len() < b.length() {
            return Err(bad(
                path,
                format!(
                    "buffer {} has {} bytes, but the file declares {}",
                    b.index(),
                    data.len(),
                    b.length()
                ),
            ));
        }
        out.push(data);
    }
    Ok(out)
}

/// Every accessor must lie inside its buffer view and every view inside its
/// buffer, so that reading can never run past the data.
fn check_accessors(
    doc: &gltf::Document,
    buffers: &[Vec<u8>],
    path: &Path,
) -> Result<(), FormatError> {
    for v in doc.views() {
        let end = v.offset().checked_add(v.length());
        if end.is_none_or(|e| e > buffers[v.buffer().index()].len()) {
            return Err(bad(
                path,
                format!(
                    "buffer view {} runs past the end of buffer {}",
                    v.index(),
                    v.buffer().index()
                ),
            ));
        }
    }
    for a in doc.accessors() {
        if a.sparse().is_some() {
            return Err(bad(
                path,
                format!(
                    "accessor {} is sparse, which wingbeat does not read",
                    a.index()
                ),
            ));
        }
        let Some(view) = a.view() else {
            return Err(bad(
                path,
                format!("accessor {} has no buffer view", a.index()),
            ));
        };
        let size = a.size();
        let stride = view.stride().unwrap_or(size);
        let need = if a.count() == 0 {
            Some(0)
        } else {
            (a.count() - 1)
                .checked_mul(stride)
                .and_then(|x| x.checked_add(size))
                .and_then(|x| x.checked_add(a.offset()))
        };
        if need.is_none_or(|n| n > view.length()) {
            return Err(bad(
                path,
                format!(
                    "accessor {} runs past the end of buffer view {}",
                    a.index(),
                    view.index()
                ),
            ));
        }
    }
    Ok(())
}
