//! `analyze`'s mesh: which kind of file it is, and each reader with the
//! flags that apply to it and the notes it leaves for the summary.

use std::path::Path;

use anyhow::{bail, Result};
use wingbeat_core::Timing;
use wingbeat_formats::period::PeriodEnd;
use wingbeat_formats::sequence::{read_obj_sequence, LoadOptions};

use crate::analyze::{flag_error, positive};
use crate::args::{MeshArgs, UnitsArg};

/// The mesh's file kind, from its extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum MeshKind {
    ObjSequence,
    PointCache,
    Mdd,
    Gltf,
    Usd,
}

pub(crate) fn mesh_kind(p: &Path) -> MeshKind {
    let ext = p
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase());
    match ext.as_deref() {
        Some("pc2") => MeshKind::PointCache,
        Some("mdd") => MeshKind::Mdd,
        Some("gltf" | "glb") => MeshKind::Gltf,
        Some("usd" | "usda" | "usdc" | "usdz") => MeshKind::Usd,
        _ => MeshKind::ObjSequence,
    }
}

impl MeshKind {
    /// A point cache (.pc2 or .mdd), whose polygons come from `--base`.
    pub(crate) fn is_point_cache(self) -> bool {
        matches!(self, MeshKind::PointCache | MeshKind::Mdd)
    }
}

/// Refuses `--base` for a mesh that is not a point cache.
pub(crate) fn check_base(mesh: &Path, base: Option<&Path>) -> Result<()> {
    if base.is_some() && !mesh_kind(mesh).is_point_cache() {
        bail!(
            "--base gives the polygons of a point cache (.pc2 or .mdd); {} is not one",
            mesh.display()
        );
    }
    Ok(())
}

/// The `--base` OBJ a point cache `mesh` needs for its polygons.
pub(crate) fn base_obj<'a>(mesh: &Path, base: Option<&'a Path>) -> Result<&'a Path> {
    match base {
        Some(b) => Ok(b),
        None => bail!(
            "{}: a point cache needs the OBJ that gives its polygons: --base wing.obj",
            mesh.display()
        ),
    }
}

/// How to read a USD stage, from the flags `analyze` and `serve` share: the
/// stage's own units unless `--units cm|mm`, its own axes unless
/// `--up/--forward` or `--axes`.
pub(crate) fn usd_options(
    fps: Option<f64>,
    units: UnitsArg,
    axes_args: &crate::args::AxesArgs,
) -> Result<wingbeat_formats::usd::UsdOptions> {
    Ok(wingbeat_formats::usd::UsdOptions {
        mesh_name: None,
        fps,
        periodic: true,
        scale: (units != UnitsArg::M).then(|| units.scale()),
        flip_normals: false,
        axes: if axes_args.given() {
            Some(axes(axes_args, wingbeat_core::AxisMap::IDENTITY)?)
        } else {
            None
        },
    })
}

/// Reads a USD stage as the flags say, noting what it assumed.
fn read_usd(
    path: &Path,
    a: &MeshArgs,
    periodic: bool,
    notes: &mut Vec<String>,
) -> Result<wingbeat_core::AnimatedMesh> {
    let options = wingbeat_formats::usd::UsdOptions {
        mesh_name: a.mesh_name.clone(),
        periodic,
        flip_normals: a.flip_normals,
        ..usd_options(a.fps, a.units, &a.axes)?
    };
    let given_axes = options.axes.is_some();
    let (mesh, info) = wingbeat_formats::usd::read(path, &options)?;
    notes.push(format!(
        "USD stage: meshes {}{}{}; time codes {}..{}{} at {} per second, sampled at {:.3} frames/s{}; {} m per unit{}; upAxis {}{}.",
        info.meshes.join(", "),
        if info.skinned.is_empty() {
            String::new()
        } else {
            format!(
                "; posed by their skeletons (UsdSkel): {}",
                info.skinned.join(", ")
            )
        },
        if info.unskinned_outside_root.is_empty() {
            String::new()
        } else {
            format!(
                "; bound to a skeleton but under no SkelRoot, so not skinned (as USD does not) and read as their points: {}",
                info.unskinned_outside_root.join(", ")
            )
        },
        info.start,
        info.end,
        if info.period_end == Some(PeriodEnd::LastBeforeFirst) {
            " (the pose at the last is not the first's again, so the period was taken one time code longer, as Blender exports a frame range)"
        } else {
            ""
        },
        info.time_codes_per_second,
        info.fps,
        if info.fps_from_stage { " (one per time code; --fps sets another)" } else { "" },
        info.meters_per_unit,
        if info.meters_from_stage {
            " (the stage's metersPerUnit)"
        } else if options.scale.is_some() {
            " (--units)"
        } else {
            " (USD's fallback: the stage does not author metersPerUnit)"
        },
        info.up_axis,
        if given_axes {
            " (axes as the flags give them)"
        } else if info.up_axis == "Z" {
            " (mapped as z up, -y forward; --up/--forward set others)"
        } else {
            " (mapped as y up, +z forward; --up/--forward set others)"
        },
    ));
    Ok(mesh)
}

/// Reads an MDD cache as the flags say, noting what it assumed.
fn read_mdd(
    path: &Path,
    a: &MeshArgs,
    dt: Option<f64>,
    periodic: bool,
    notes: &mut Vec<String>,
) -> Result<wingbeat_core::AnimatedMesh> {
    let base = base_obj(path, a.base.as_deref())?;
    let options = wingbeat_formats::mdd::MddOptions {
        scale: a.units.scale(),
        flip_normals: a.flip_normals,
        axes: axes(&a.axes, wingbeat_formats::mdd::mdd_axes())?,
        dt,
        periodic,
    };
    let (mesh, info) = wingbeat_formats::mdd::read(path, base, &options)?;
    let timing = match (dt, info.file_dt) {
        (None, Some(f)) => format!(
            "a frame interval of {f:.6} s from its frame times (Blender's exporter writes them at its own FPS setting, 25 unless set and at most 120: give --fps if the animation's rate was another)"
        ),
        (Some(d), Some(f)) if (d - f).abs() > 1e-3 * f => {
            format!("a frame interval of {d:.6} s from the flags (its frame times say {f:.6} s)")
        }
        (Some(d), _) => format!("a frame interval of {d:.6} s from the flags"),
        (None, None) => unreachable!("the reader refuses uneven times without a rate"),
    };
    notes.push(format!(
        "MDD cache: {} frames{}, {timing}; {}.",
        info.frames,
        if info.dropped_rest_frame {
            " (its first two sets of points were the same, as Blender's exporter writes them with its Rest Frame option, and the first was left out)"
        } else {
            ""
        },
        if a.axes.given() {
            "axes as the flags give them"
        } else {
            "Blender's scene axes (z up, facing -y), as its MDD exporter writes them; --up/--forward or --axes set others (--up y --forward z for Maya or Houdini)"
        },
    ));
    Ok(mesh)
}

/// The axis map the flags give, or `default` when they give none.
pub fn axes(
    a: &crate::args::AxesArgs,
    default: wingbeat_core::AxisMap,
) -> Result<wingbeat_core::AxisMap> {
    Ok(match (&a.up, &a.forward, &a.axes) {
        (Some(u), Some(f), _) => {
            wingbeat_core::AxisMap::from_up_forward(u, f).map_err(flag_error)?
        }
        (_, _, Some(m)) => wingbeat_core::AxisMap::parse(m).map_err(flag_error)?,
        _ => default,
    })
}

/// The mesh at `path`, read as the flags say (one period when `periodic`)
/// and cut to the face groups they name, with what was assumed in reading
/// it added to `notes`.
pub(crate) fn read_mesh(
    path: &Path,
    a: &MeshArgs,
    periodic: bool,
    notes: &mut Vec<String>,
) -> Result<wingbeat_core::AnimatedMesh> {
    let mesh = read_whole(path, a, periodic, notes)?;
    if a.groups.is_empty() {
        return Ok(mesh);
    }
    let all = mesh.topology.face_count();
    let part = mesh.topology.only_groups(&a.groups).map_err(flag_error)?;
    notes.push(format!(
        "Only the face groups {} were analysed ({} of the mesh's {all} faces; per-face output numbers the kept faces from 0, in the mesh's order).",
        a.groups.join(", "),
        part.face_count()
    ));
    Ok(mesh.with_topology(part)?)
}

/// Every face of the mesh at `path`, read as the flags say.
fn read_whole(
    path: &Path,
    a: &MeshArgs,
    periodic: bool,
    notes: &mut Vec<String>,
) -> Result<wingbeat_core::AnimatedMesh> {
    let kind = mesh_kind(path);
    if kind != MeshKind::Gltf && a.animation.is_some() {
        bail!("--animation chooses within a glTF file (.gltf or .glb)");
    }
    if !matches!(kind, MeshKind::Gltf | MeshKind::Usd) && a.mesh_name.is_some() {
        bail!("--mesh-name chooses within a glTF file (.gltf or .glb) or a USD stage (.usd, .usda, .usdc, .usdz)");
    }
    check_base(path, a.base.as_deref())?;
    if kind == MeshKind::Gltf && a.dt.is_some() {
        bail!("a glTF animation is sampled at --fps N (default: the rate of its keys), not --dt");
    }
    if kind == MeshKind::Usd && a.dt.is_some() {
        bail!("a USD stage is sampled at --fps N (default: one frame per time code), not --dt");
    }
    let dt = match (a.fps, a.dt) {
        (Some(fps), None) => Some(1.0 / positive(fps, "--fps", "frames per second")?),
        (None, Some(dt)) => Some(positive(dt, "--dt", "s")?),
        _ if matches!(kind, MeshKind::Gltf | MeshKind::Usd | MeshKind::Mdd) => None,
        _ => bail!("give the frame rate with --fps N or the frame interval with --dt S"),
    };
    Ok(match kind {
        MeshKind::Gltf => {
            let options = wingbeat_formats::gltf::GltfOptions {
                animation: a
                    .animation
                    .as_deref()
                    .map(wingbeat_formats::gltf::AnimationChoice::parse),
                mesh_name: a.mesh_name.clone(),
                fps: a.fps,
                periodic,
                scale: a.units.scale(),
                flip_normals: a.flip_normals,
                axes: axes(&a.axes, wingbeat_formats::gltf::gltf_axes())?,
            };
            let (mesh, info) = wingbeat_formats::gltf::read(path, &options)?;
            let span = match info.period_end {
                Some(PeriodEnd::LastBeforeFirst) => format!(
                    "keys over {:.4} s; its last pose is not its first again, so the period was taken as {:.4} s, one key interval more, as Blender exports a frame range",
                    info.duration,
                    info.duration + info.key_step
                ),
                _ => format!("{:.4} s", info.duration),
            };
            let others = if info.left_out.is_empty() {
                String::new()
            } else {
                format!(
                    "; left out: {} (--animation NAME, INDEX or all chooses)",
                    info.left_out.join(", ")
                )
            };
            notes.push(format!(
                "glTF animation `{}` ({span}) sampled at {:.3} frames/s{}; face groups {}{others}.",
                info.animation,
                info.fps,
                if info.fps_from_keys {
                    " (the rate of its keys; --fps sets another)"
                } else {
                    ""
                },
                info.groups.join(", ")
            ));
            mesh
        }
        MeshKind::Usd => read_usd(path, a, periodic, notes)?,
        MeshKind::Mdd => read_mdd(path, a, dt, periodic, notes)?,
        _ => {
            let load = LoadOptions {
                scale: a.units.scale(),
                flip_normals: a.flip_normals,
                axes: axes(&a.axes, wingbeat_core::AxisMap::IDENTITY)?,
                timing: Timing {
                    dt: dt.expect("checked above for OBJ and PC2"),
                    periodic,
                },
            };
            if kind == MeshKind::PointCache {
                let base = base_obj(path, a.base.as_deref())?;
                wingbeat_formats::pc2::read(path, base, &load)?
            } else {
                read_obj_sequence(path, &load)?
            }
        }
    })
}
