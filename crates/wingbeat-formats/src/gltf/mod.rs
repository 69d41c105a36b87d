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
//! Accessors may be sparse (as Blender writes shape keys), with or without a
//! base buffer view.
//!
//! Units: glTF is in metres, y up, +z forward, so by default positions map
//! to wingbeat's x forward, y up, z side as `(z, y, -x)`; another
//! [`AxisMap`] can be given.

use std::borrow::Cow;
use std::collections::{HashMap, HashSet};
use std::path::Path;

use glam::{DMat4, DQuat, DVec3};
use rayon::prelude::*;
use wingbeat_core::{AnimatedMesh, AxisMap, Timing, Topology};

use crate::error::FormatError;
use crate::period::{Ends, PeriodEnd};

mod channels;
mod checks;
mod part;

use channels::{read_channels, Clash, NodeChannels};
use checks::{check_accessors, load_buffers, precheck};
use part::{pose_part, read_part};

/// Which animation of the file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum AnimationChoice {
    /// By its index (0-based).
    Index(usize),
    /// By its name.
    Name(String),
    /// Every animation in the file, played together (they must not animate
    /// the same property of the same node).
    All,
}

impl AnimationChoice {
    /// `all` is every animation, a number an index, anything else a name.
    #[must_use]
    pub fn parse(s: &str) -> AnimationChoice {
        if s == "all" {
            return AnimationChoice::All;
        }
        s.parse().map_or_else(
            |_| AnimationChoice::Name(s.to_string()),
            AnimationChoice::Index,
        )
    }
}

/// How to read a glTF animation.
#[derive(Debug, Clone, PartialEq)]
pub struct GltfOptions {
    /// The animation; when `None`, every animation that moves the meshes
    /// read (their nodes, skins' joints or ancestors), played together if
    /// no two of them animate the same property of a node (as Blender
    /// exports each object's and each shape-key block's action as an
    /// animation of its own), else the first of them.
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
    /// The animations played, by name (or `animation N`), joined by ` + `.
    pub animation: String,
    /// The file's other animations, left out (by name or `animation N`).
    pub left_out: Vec<String>,
    /// Frames per second used (1/s).
    pub fps: f64,
    /// Whether the rate came from the keys rather than the user.
    pub fps_from_keys: bool,
    /// Duration of the animation's keys (s).
    pub duration: f64,
    /// The smallest interval between its keys (s).
    pub key_step: f64,
    /// For a periodic animation, whether its last key is its first pose
    /// again or the one before it (then the period is `duration + key_step`);
    /// `None` for an open clip.
    pub period_end: Option<PeriodEnd>,
    /// The face groups, `mesh/node`.
    pub groups: Vec<String>,
}

pub(super) fn bad(path: &Path, message: impl Into<String>) -> FormatError {
    FormatError::content(path, message)
}

/// Reads a glTF animation into an animated mesh.
pub fn read(path: &Path, options: &GltfOptions) -> Result<(AnimatedMesh, GltfInfo), FormatError> {
    let bytes = crate::input_file::read(path, crate::input_file::Kind::Gltf)?;
    // Handed over, so that the file's bytes are let go once parsed.
    guarded_parse(Cow::Owned(bytes), path, options)
}

/// Parses glTF or GLB bytes; `path` names the file in errors and locates
/// external buffers.
pub fn parse(
    bytes: &[u8],
    path: &Path,
    options: &GltfOptions,
) -> Result<(AnimatedMesh, GltfInfo), FormatError> {
    guarded_parse(Cow::Borrowed(bytes), path, options)
}

fn guarded_parse(
    bytes: Cow<'_, [u8]>,
    path: &Path,
    options: &GltfOptions,
) -> Result<(AnimatedMesh, GltfInfo), FormatError> {
    // The gltf crate indexes some fields of a document it has validated
    // without checking them again.
    crate::guard::guarded(
        path,
        "not a valid glTF 2.0 file (the glTF reader failed on it)",
        || parse_checked(bytes, path, options),
    )
}

fn parse_checked(
    bytes: Cow<'_, [u8]>,
    path: &Path,
    options: &GltfOptions,
) -> Result<(AnimatedMesh, GltfInfo), FormatError> {
    if !(options.scale.is_finite() && options.scale > 0.0) {
        return Err(bad(
            path,
            format!("unit scale must be positive, got {:?}", options.scale),
        ));
    }
    precheck(&bytes, path)?;
    let mut g = gltf::Gltf::from_slice(&bytes)
        .map_err(|e| bad(path, format!("not a valid glTF 2.0 file: {e}")))?;
    // The document holds its own copy of the binary chunk.
    drop(bytes);
    let buffers = load_buffers(&mut g, path)?;
    check_accessors(&g.document, &buffers, path)?;
    let doc = &g.document;

    let SceneTree {
        parent,
        order,
        rest,
    } = scene_tree(doc, path)?;
    let (parts, group_names) = read_parts(doc, &order, &buffers, path, options)?;
    let moving = moving_nodes(&parts, &parent);
    let Played {
        channels,
        name: anim_name,
        left_out,
    } = play(doc, &moving, &buffers, options, path)?;
    let KeyTimes {
        t0,
        t1,
        duration,
        key_step,
        fps,
        from_keys,
    } = key_times(&channels, &moving, &anim_name, options.fps, path)?;
    let (topology, offset) = joined_topology(&parts, &group_names, options.flip_normals, path)?;

    // The whole mesh posed at time `t` (s), in the file's axes and units.
    let pose_into = |t: f64, posed: &mut Vec<DVec3>| {
        let global = globals(t, &order, &parent, &rest, &channels);
        posed.clear();
        for part in &parts {
            pose_part(part, t, &global, &channels, posed);
        }
    };
    let pose = |t: f64| {
        let mut posed = Vec::new();
        pose_into(t, &mut posed);
        posed
    };
    // A periodic animation's period: its keys' span, or one key interval
    // more when its last pose is not its first again.
    let ends = options
        .periodic
        .then(|| Ends::find(t0, t1, key_step, |t| Ok::<_, FormatError>(pose(t))))
        .transpose()?;
    let span = ends.as_ref().map_or(duration, Ends::period);
    let (frames, dt) = frame_count(span, fps, from_keys, options.periodic, &anim_name, path)?;

    // Pose every frame.
    // Straight into the one array the mesh keeps, a frame per chunk.
    let (scale, axes) = (options.scale, options.axes);
    let nv = offset as usize;
    crate::memory::positions_fit(nv, frames).map_err(|e| bad(path, e))?;
    let mut positions = vec![DVec3::ZERO; frames * nv];
    positions
        .par_chunks_mut(nv.max(1))
        .enumerate()
        .for_each_init(Vec::new, |posed, (k, frame)| {
            let t = t0 + k as f64 * dt;
            match ends.as_ref().and_then(|e| e.past_last(t)) {
                Some(p) => *posed = p,
                None => pose_into(t, posed),
            }
            for (slot, p) in frame.iter_mut().zip(posed.iter()) {
                *slot = axes.apply(*p * scale);
            }
        });
    let mesh = AnimatedMesh::from_flat(
        topology,
        positions,
        frames,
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
            left_out,
            fps: 1.0 / dt,
            fps_from_keys: from_keys,
            duration,
            key_step,
            period_end: ends.map(|e| e.kind),
            groups: group_names,
        },
    ))
}

/// Frames and frame interval (s) for `span` seconds at `fps`: a periodic
/// animation's frames cover the period, an open clip's include its end.
fn frame_count(
    span: f64,
    fps: f64,
    from_keys: bool,
    periodic: bool,
    anim_name: &str,
    path: &Path,
) -> Result<(usize, f64), FormatError> {
    let intervals_f = (span * fps).round().max(1.0);
    let frames_f = intervals_f + if periodic { 0.0 } else { 1.0 };
    if !(3.0..=1_000_000.0).contains(&frames_f) {
        let frames = frames_f;
        return Err(bad(
            path,
            format!(
                "animation `{anim_name}` {} {span} s, which at {fps:.3} frames/s {} gives {frames} frames; give --fps for 3 to 1000000",
                if periodic { "has a period of" } else { "lasts" },
                if from_keys { "(the rate of its keys)" } else { "" }
            ),
        ));
    }
    Ok((frames_f as usize, span / intervals_f))
}

/// The channels an analysis plays, the animations they come from and
/// those left out.
struct Played {
    channels: HashMap<usize, NodeChannels>,
    /// The animations played, joined by " + ".
    name: String,
    left_out: Vec<String>,
}

/// Chooses the animations to play (`--animation`, or by default those that
/// move what is read, the first of them when they animate the same thing)
/// and reads their channels.
fn play(
    doc: &gltf::Document,
    moving: &HashSet<usize>,
    buffers: &[Vec<u8>],
    options: &GltfOptions,
    path: &Path,
) -> Result<Played, FormatError> {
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
    let label = |a: &gltf::Animation| {
        a.name()
            .map_or_else(|| format!("animation {}", a.index()), str::to_string)
    };
    // By default, the animations that move what is read (all of them if
    // none does, for the message below).
    let moves = |a: &gltf::Animation| {
        a.channels()
            .any(|c| moving.contains(&c.target().node().index()))
    };
    let candidates: Vec<gltf::Animation> = match anims
        .iter()
        .filter(|a| moves(a))
        .cloned()
        .collect::<Vec<_>>()
    {
        c if c.is_empty() => anims.clone(),
        c => c,
    };
    let chosen: Vec<gltf::Animation> = match &options.animation {
        None => candidates.clone(),
        Some(AnimationChoice::All) => anims.clone(),
        Some(AnimationChoice::Index(i)) => vec![anims
            .get(*i)
            .cloned()
            .ok_or_else(|| bad(path, format!("has no animation {i}; it has: {}", names())))?],
        Some(AnimationChoice::Name(n)) => vec![anims
            .iter()
            .find(|a| a.name() == Some(n.as_str()))
            .cloned()
            .ok_or_else(|| {
                bad(
                    path,
                    format!("has no animation named `{n}`; it has: {}", names()),
                )
            })?],
    };
    let merged = read_channels(&chosen, &label, buffers, path);
    let (channels, played) = match (merged, &options.animation) {
        (Ok(c), _) => (c, chosen),
        // By default, animations that animate the same thing are
        // alternatives (a walk and a run): the first is played.
        (Err(Clash::Same(_)), None) => {
            let first = vec![candidates[0].clone()];
            match read_channels(&first, &label, buffers, path) {
                Ok(c) => (c, first),
                Err(e) => return Err(e.into_error()),
            }
        }
        (Err(e), _) => return Err(e.into_error()),
    };
    let anim_name = played.iter().map(label).collect::<Vec<_>>().join(" + ");
    let left_out: Vec<String> = anims
        .iter()
        .filter(|a| played.iter().all(|p| p.index() != a.index()))
        .map(label)
        .collect();
    Ok(Played {
        channels,
        name: anim_name,
        left_out,
    })
}

/// When the keys of what is read begin and end (s), the smallest interval
/// between them (s), and the rate to sample at (frames/s): `--fps`, or
/// the keys' own.
struct KeyTimes {
    t0: f64,
    t1: f64,
    duration: f64,
    key_step: f64,
    fps: f64,
    from_keys: bool,
}

fn key_times(
    channels: &HashMap<usize, NodeChannels>,
    moving: &HashSet<usize>,
    anim_name: &str,
    fps: Option<f64>,
    path: &Path,
) -> Result<KeyTimes, FormatError> {
    let all = || {
        channels
            .iter()
            .filter(|(n, _)| moving.contains(*n))
            .flat_map(|(_, c)| {
                [&c.translation, &c.rotation, &c.scale, &c.weights]
                    .into_iter()
                    .flatten()
            })
    };
    if all().next().is_none() {
        return Err(bad(
            path,
            format!("animation `{anim_name}` moves none of the meshes read, nor their joints"),
        ));
    }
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
    // The smallest interval between keys: a frame of the rate they were
    // keyed at.
    let key_step = all()
        .flat_map(|s| s.times.windows(2).map(|w| w[1] - w[0]))
        .fold(f64::INFINITY, f64::min);
    let (fps, from_keys) = match fps {
        Some(f) if f.is_finite() && f > 0.0 => (f, false),
        Some(f) => return Err(bad(path, format!("--fps must be positive, got {f:?}"))),
        None => (1.0 / key_step, true),
    };

    Ok(KeyTimes {
        t0,
        t1,
        duration,
        key_step,
        fps,
        from_keys,
    })
}

/// The parts' polygons one after another, each part a face group (reversed
/// with `flip`); and the vertex count.
fn joined_topology(
    parts: &[part::Part],
    group_names: &[String],
    flip: bool,
    path: &Path,
) -> Result<(Topology, u32), FormatError> {
    let mut polygons = Vec::new();
    let mut groups = Vec::new();
    let mut offset = 0u32;
    for (part, name) in parts.iter().zip(group_names) {
        let first = polygons.len() as u32;
        for t in &part.triangles {
            let mut f = vec![t[0] + offset, t[1] + offset, t[2] + offset];
            if flip {
                f.reverse();
            }
            polygons.push(f);
        }
        groups.push((name.clone(), (first..polygons.len() as u32).collect()));
        offset += part.base.len() as u32;
    }
    let topology = Topology::with_groups(offset as usize, &polygons, groups)
        .map_err(|e| FormatError::core(path, e))?;

    Ok((topology, offset))
}

/// The scene's nodes: each one's parent, the order they are met from the
/// roots (every node once), and each one's rest transform (translation,
/// rotation, scale).
struct SceneTree {
    parent: Vec<Option<usize>>,
    order: Vec<usize>,
    rest: Vec<(DVec3, DQuat, DVec3)>,
}

/// The default scene's (or the first scene's) node tree; a node met twice
/// is refused.
fn scene_tree(doc: &gltf::Document, path: &Path) -> Result<SceneTree, FormatError> {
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

    Ok(SceneTree {
        parent,
        order,
        rest,
    })
}

/// Every primitive of the meshes the scene's nodes place (in the order the
/// nodes are met), or of the one mesh or node `options` names, with its
/// face group's name `mesh/node` (`#i` for one of several primitives).
fn read_parts(
    doc: &gltf::Document,
    order: &[usize],
    buffers: &[Vec<u8>],
    path: &Path,
    options: &GltfOptions,
) -> Result<(Vec<part::Part>, Vec<String>), FormatError> {
    let mut parts = Vec::new();
    let mut group_names = Vec::new();
    for &ni in order {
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
            parts.push(read_part(&node, &mesh, prim, buffers, path, &label)?);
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

    Ok((parts, group_names))
}

/// The nodes whose animation moves what is read: the meshes' nodes, their
/// skins' joints, and their ancestors (a camera's longer animation, say,
/// does not stretch the wingbeat), which the time range and rate come from.
fn moving_nodes(parts: &[part::Part], parent: &[Option<usize>]) -> HashSet<usize> {
    let mut moving = HashSet::new();
    for part in parts {
        for mut n in part.nodes() {
            while moving.insert(n) {
                match parent[n] {
                    Some(p) => n = p,
                    None => break,
                }
            }
        }
    }
    moving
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
