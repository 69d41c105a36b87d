//! A primitive instance: its triangles, morph targets and skin, with
//! vertices of identical inputs welded.

use std::collections::HashMap;
use std::path::Path;

use glam::{DMat4, DVec3};

use super::bad;
use super::channels::NodeChannels;
use crate::error::FormatError;

/// One primitive instance, welded, ready to pose.
#[derive(Debug, Clone)]
pub(super) struct Part {
    node: usize,
    pub(super) base: Vec<DVec3>,
    /// Morph offsets per target, per vertex.
    targets: Vec<Vec<DVec3>>,
    default_weights: Vec<f64>,
    /// Per vertex: (joint slot, weight) pairs, when skinned.
    skin: Option<Vec<Vec<(usize, f64)>>>,
    /// The skin's joints: node index and inverse bind matrix, by slot.
    joints: Vec<(usize, DMat4)>,
    pub(super) triangles: Vec<[u32; 3]>,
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
    let mut joint_list = Vec::new();
    let skin = match node.skin() {
        None => None,
        Some(sk) => {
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
            joint_list = joints.iter().copied().zip(ibms.iter().copied()).collect();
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
        joints: joint_list,
        triangles,
    })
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
    let active: Vec<(&Vec<DVec3>, f64)> = part
        .targets
        .iter()
        .zip(weights.iter().copied())
        .filter(|&(_, w)| w != 0.0)
        .collect();
    for (v, &b) in part.base.iter().enumerate() {
        let mut p = b;
        for &(target, w) in &active {
            p += target[v] * w;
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
