//! A primitive instance: its triangles, morph targets and skin, with
//! vertices of identical inputs welded.

use std::collections::HashMap;
use std::path::Path;

use glam::{DMat4, DVec3, Vec3};

use super::bad;
use super::channels::NodeChannels;
use crate::error::FormatError;

/// One primitive instance, welded, ready to pose.
#[derive(Debug, Clone)]
pub(super) struct Part {
    node: usize,
    pub(super) base: Vec<DVec3>,
    /// Morph offsets per target, per vertex, as the file gives them (32-bit
    /// floats: half the memory of 64-bit ones, and exactly what they widen
    /// from).
    targets: Vec<Vec<Vec3>>,
    default_weights: Vec<f64>,
    /// Per vertex: (joint slot, weight) pairs, when skinned.
    skin: Option<Vec<Vec<(usize, f64)>>>,
    /// The skin's joints: node index and inverse bind matrix, by slot.
    joints: Vec<(usize, DMat4)>,
    pub(super) triangles: Vec<[u32; 3]>,
}

impl Part {
    /// The nodes whose transforms move the part: its own and its skin's
    /// joints.
    pub(super) fn nodes(&self) -> impl Iterator<Item = usize> + '_ {
        std::iter::once(self.node).chain(self.joints.iter().map(|&(n, _)| n))
    }
}

pub(super) fn read_part(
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
    // Positions must be three floats (quantized positions, from
    // KHR_mesh_quantization, are not read), in the base and every target.
    let float3 = |a: gltf::Accessor| {
        a.data_type() == gltf::accessor::DataType::F32
            && a.dimensions() == gltf::accessor::Dimensions::Vec3
    };
    let mut position_accessors: Vec<gltf::Accessor> =
        prim.get(&gltf::Semantic::Positions).into_iter().collect();
    for t in prim.morph_targets() {
        position_accessors.extend(t.positions());
    }
    if let Some(a) = position_accessors.into_iter().find(|a| !float3(a.clone())) {
        return Err(at(&format!(
            "positions (accessor {}) are {:?} {:?}; wingbeat reads three 32-bit floats (not quantized positions)",
            a.index(),
            a.dimensions(),
            a.data_type()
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
    if !indices.len().is_multiple_of(3) {
        return Err(at(&format!(
            "{} indices do not make whole triangles",
            indices.len()
        )));
    }
    if let Some(&i) = indices.iter().find(|&&i| i as usize >= n) {
        return Err(at(&format!("index {i} is past its {n} vertices")));
    }
    let mut targets: Vec<Vec<Vec3>> = Vec::new();
    for (ti, (pos, _, _)) in r.read_morph_targets().enumerate() {
        let d: Vec<Vec3> = match pos {
            Some(it) => it.map(Vec3::from_array).collect(),
            None => vec![Vec3::ZERO; n],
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
    let (skin, joint_list) = read_skin(node, &r, buffers, n, &at)?;
    let (remap, keep) = weld(&raw, &targets, skin.as_deref());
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
        // Nothing welded (each vertex kept, in order): the targets as they are.
        targets: if keep.len() == n {
            targets
        } else {
            targets
                .iter()
                .map(|t| keep.iter().map(|&v| t[v]).collect())
                .collect()
        },
        default_weights,
        skin: skin.map(|s| keep.iter().map(|&v| s[v].clone()).collect()),
        joints: joint_list,
        triangles,
    })
}

/// Per vertex (joint slot, weight) pairs, normalised, and the skin's joints
/// with their inverse bind matrices; nothing for a node without a skin.
#[allow(clippy::type_complexity)]
fn read_skin<'a, 's, F>(
    node: &gltf::Node,
    r: &gltf::mesh::Reader<'a, 's, F>,
    buffers: &'s [Vec<u8>],
    n: usize,
    at: &impl Fn(&str) -> FormatError,
) -> Result<(Option<Vec<Vec<(usize, f64)>>>, Vec<(usize, DMat4)>), FormatError>
where
    F: Clone + Fn(gltf::Buffer<'a>) -> Option<&'s [u8]>,
{
    let Some(sk) = node.skin() else {
        return Ok((None, Vec::new()));
    };
    let get = |b: gltf::Buffer| buffers.get(b.index()).map(Vec::as_slice);
    let joints: Vec<usize> = sk.joints().map(|j| j.index()).collect();
    if let Some(a) = sk.inverse_bind_matrices() {
        if a.data_type() != gltf::accessor::DataType::F32
            || a.dimensions() != gltf::accessor::Dimensions::Mat4
        {
            return Err(at(&format!(
                "the skin's inverse bind matrices (accessor {}) are not 4x4 32-bit floats",
                a.index()
            )));
        }
    }
    let ibms: Vec<DMat4> = match sk.reader(get).read_inverse_bind_matrices() {
        Some(it) => it
            .map(|m| DMat4::from_cols_array_2d(&m.map(|c| c.map(f64::from))))
            .collect(),
        None => vec![DMat4::IDENTITY; joints.len()],
    };
    if ibms.len() < joints.len() {
        return Err(at("the skin has fewer inverse bind matrices than joints"));
    }
    let joint_list = joints.iter().copied().zip(ibms.iter().copied()).collect();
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
                let slot = j[c] as usize;
                if slot >= joints.len() {
                    return Err(at(&format!(
                        "vertex {v} names joint {slot} of a skin with {}",
                        joints.len()
                    )));
                }
                if !w.is_finite() || w < 0.0 {
                    return Err(at(&format!("vertex {v} has weight {w}")));
                }
                per_vertex[v].push((slot, w));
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
    Ok((Some(per_vertex), joint_list))
}

/// Welds vertices whose inputs (position, every target's offset, skin)
/// are identical, bit for bit: each vertex's welded index, and the vertex
/// kept for each welded one. Vertices are bucketed by a hash of those bits
/// and compared within a bucket, rather than keyed by the bits themselves:
/// with hundreds of targets a key is kilobytes a vertex.
fn weld(
    raw: &[DVec3],
    targets: &[Vec<Vec3>],
    skin: Option<&[Vec<(usize, f64)>]>,
) -> (Vec<u32>, Vec<usize>) {
    let n = raw.len();
    let bits = |v: usize| {
        let p = raw[v].to_array().map(f64::to_bits);
        let offsets = targets
            .iter()
            .flat_map(move |t| t[v].to_array().map(f32::to_bits));
        let weights = skin
            .iter()
            .flat_map(move |s| s[v].iter().map(|&(j, w)| (j, w.to_bits())));
        (p, offsets, weights)
    };
    let same = |a: usize, b: usize| {
        let ((pa, oa, wa), (pb, ob, wb)) = (bits(a), bits(b));
        pa == pb && oa.eq(ob) && wa.eq(wb)
    };
    let hash = |v: usize| {
        use std::hash::Hasher;
        let mut h = std::hash::DefaultHasher::new();
        let (p, o, w) = bits(v);
        p.iter().for_each(|&x| h.write_u64(x));
        o.for_each(|x| h.write_u32(x));
        w.for_each(|(j, x)| {
            h.write_usize(j);
            h.write_u64(x);
        });
        h.finish()
    };
    let mut buckets: HashMap<u64, Vec<u32>> = HashMap::new();
    let mut remap = Vec::with_capacity(n);
    let mut keep: Vec<usize> = Vec::new();
    for v in 0..n {
        let bucket = buckets.entry(hash(v)).or_default();
        let id = match bucket.iter().find(|&&k| same(keep[k as usize], v)) {
            Some(&k) => k,
            None => {
                let k = keep.len() as u32;
                keep.push(v);
                bucket.push(k);
                k
            }
        };
        remap.push(id);
    }
    (remap, keep)
}

/// Appends the part's vertices posed at time `t` (s): morph targets, then
/// the skin's joints or the node's own matrix.
pub(super) fn pose_part(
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
    let joint_mats: Vec<DMat4> = part
        .joints
        .iter()
        .map(|&(node, ib)| global[node] * ib)
        .collect();
    // Only the targets that are on at this time (an exported animation turns
    // on one target per frame out of hundreds).
    let active: Vec<(&Vec<Vec3>, f64)> = part
        .targets
        .iter()
        .zip(weights.iter().copied())
        .filter(|&(_, w)| w != 0.0)
        .collect();
    for (v, &b) in part.base.iter().enumerate() {
        let mut p = b;
        for &(target, w) in &active {
            p += target[v].as_dvec3() * w;
        }
        let q = match &part.skin {
            Some(skin) => {
                let mut m = DMat4::ZERO;
                for &(j, w) in &skin[v] {
                    m += joint_mats[j] * w;
                }
                m.transform_point3(p)
            }
            None => global[part.node].transform_point3(p),
        };
        out.push(q);
    }
}
