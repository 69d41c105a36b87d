//! A USD read handed between processes ([`crate::wire`]): the options to a
//! reading process, and the mesh and what was read back from it.
//!
//! The `openusd` crate (0.6) sizes some buffers from counts in a crate file
//! without checking them; an allocation that fails ends the process, which
//! no guard in it can catch. So the command line reads a stage in a process
//! of its own (`wingbeat` run again) and gets the result as these bytes: a
//! damaged file then ends that process only. Everything is little-endian;
//! positions are the `f64`s themselves, so the mesh comes back to the bit.

use wingbeat_core::{AnimatedMesh, AxisMap, Timing, Topology};

use super::{UsdInfo, UsdOptions};
use crate::period::PeriodEnd;
use crate::wire::{Reader, Writer};

/// `options` as bytes.
#[must_use]
pub fn encode_options(options: &UsdOptions) -> Vec<u8> {
    let mut w = Writer::default();
    w.bool(options.mesh_name.is_some());
    w.str(options.mesh_name.as_deref().unwrap_or(""));
    w.opt_f64(options.fps);
    w.bool(options.periodic);
    w.opt_f64(options.scale);
    w.bool(options.flip_normals);
    w.bool(options.axes.is_some());
    for (axis, sign) in options.axes.unwrap_or(AxisMap::IDENTITY).from {
        w.len(axis);
        w.byte(sign as u8);
    }
    w.into_bytes()
}

/// The options [`encode_options`] wrote, or `None` for other bytes.
#[must_use]
pub fn decode_options(bytes: &[u8]) -> Option<UsdOptions> {
    let mut r = Reader::new(bytes);
    let named = r.bool()?;
    let name = r.str()?;
    let fps = r.opt_f64()?;
    let periodic = r.bool()?;
    let scale = r.opt_f64()?;
    let flip_normals = r.bool()?;
    let has_axes = r.bool()?;
    let mut from = [(0usize, 1i8); 3];
    for f in &mut from {
        let axis = usize::try_from(r.u64()?).ok().filter(|&a| a < 3)?;
        let sign = r.bytes(1)?[0] as i8;
        *f = (axis, sign);
    }
    r.done()?;
    Some(UsdOptions {
        mesh_name: named.then_some(name),
        fps,
        periodic,
        scale,
        flip_normals,
        axes: has_axes.then_some(AxisMap { from }),
    })
}

/// A read stage's mesh and what was read, as bytes.
#[must_use]
pub fn encode_result(mesh: &AnimatedMesh, info: &UsdInfo) -> Vec<u8> {
    let mut w = Writer::default();
    let t = &mesh.topology;
    w.len(t.vertex_count());
    w.len(t.face_count());
    for face in t.faces() {
        w.u32s(face);
    }
    w.len(t.groups().len());
    for g in t.groups() {
        w.str(&g.name);
        w.u32s(&g.faces);
    }
    w.f64(mesh.timing.dt);
    w.bool(mesh.timing.periodic);
    w.len(mesh.frame_count());
    for k in 0..mesh.frame_count() {
        w.points(mesh.positions(k));
    }
    w.strs(&info.meshes);
    for v in [
        info.start,
        info.end,
        info.time_codes_per_second,
        info.fps,
        info.meters_per_unit,
    ] {
        w.f64(v);
    }
    w.bool(info.fps_from_stage);
    w.bool(info.meters_from_stage);
    w.str(&info.up_axis);
    w.byte(match info.period_end {
        None => 0,
        Some(PeriodEnd::LastIsFirst) => 1,
        Some(PeriodEnd::LastBeforeFirst) => 2,
    });
    w.strs(&info.unskinned_outside_root);
    w.strs(&info.skinned);
    w.into_bytes()
}

/// The mesh and what was read that [`encode_result`] wrote, or `None` for
/// other bytes.
#[must_use]
pub fn decode_result(bytes: &[u8]) -> Option<(AnimatedMesh, UsdInfo)> {
    let mut r = Reader::new(bytes);
    let vertices = r.len(0)?;
    let nf = r.len(8)?;
    let faces: Vec<Vec<u32>> = (0..nf).map(|_| r.u32s()).collect::<Option<_>>()?;
    let ng = r.len(8)?;
    let groups: Vec<(String, Vec<u32>)> = (0..ng)
        .map(|_| Some((r.str()?, r.u32s()?)))
        .collect::<Option<_>>()?;
    let timing = Timing {
        dt: r.f64()?,
        periodic: r.bool()?,
    };
    let frames = r.len(0)?;
    let per_frame = vertices.checked_mul(24)?;
    let mut positions = Vec::with_capacity(frames.min(r.left() / per_frame.max(1)));
    for _ in 0..frames {
        positions.push(r.points(vertices)?);
    }
    let meshes = r.strs()?;
    let [start, end, time_codes_per_second, fps, meters_per_unit] =
        [r.f64()?, r.f64()?, r.f64()?, r.f64()?, r.f64()?];
    let fps_from_stage = r.bool()?;
    let meters_from_stage = r.bool()?;
    let up_axis = r.str()?;
    let period_end = match r.bytes(1)?[0] {
        0 => None,
        1 => Some(PeriodEnd::LastIsFirst),
        2 => Some(PeriodEnd::LastBeforeFirst),
        _ => return None,
    };
    let unskinned_outside_root = r.strs()?;
    let skinned = r.strs()?;
    r.done()?;
    let topology = Topology::with_groups(vertices, &faces, groups).ok()?;
    let mesh = AnimatedMesh::new(topology, positions, timing).ok()?;
    let info = UsdInfo {
        meshes,
        start,
        end,
        time_codes_per_second,
        fps,
        fps_from_stage,
        meters_per_unit,
        meters_from_stage,
        up_axis,
        period_end,
        unskinned_outside_root,
        skinned,
    };
    Some((mesh, info))
}
