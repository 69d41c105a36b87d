//! `analyze`'s mesh: which kind of file it is, and each reader with the
//! flags that apply to it and the notes it leaves for the summary.

use std::path::Path;

use anyhow::{bail, Result};
use wingbeat_core::{AnimatedMesh, MeshFrames, Timing, Topology};
use wingbeat_formats::cache::CacheFile;
use wingbeat_formats::period::PeriodEnd;
use wingbeat_formats::sequence::{open_obj_sequence, read_obj_sequence, LoadOptions, ObjFrames};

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

    /// A kind whose frames can be read from its files as the solver needs
    /// them (`--stream`): a point cache or an OBJ sequence.
    fn streams(self) -> bool {
        self.is_point_cache() || self == MeshKind::ObjSequence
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
    let (mesh, info) = crate::reader_process::read_usd(path, &options)?;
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

/// How to read an MDD cache, from the flags.
fn mdd_options(
    a: &MeshArgs,
    dt: Option<f64>,
    periodic: bool,
) -> Result<wingbeat_formats::mdd::MddOptions> {
    Ok(wingbeat_formats::mdd::MddOptions {
        scale: a.units.scale(),
        flip_normals: a.flip_normals,
        axes: axes(&a.axes, wingbeat_formats::mdd::mdd_axes())?,
        dt,
        periodic,
    })
}

/// What reading an MDD cache assumed, for the summary.
fn mdd_note(a: &MeshArgs, dt: Option<f64>, info: &wingbeat_formats::mdd::MddInfo) -> String {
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
    format!(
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
    )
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
    cut_to_groups(mesh, a, notes)
}

/// `mesh` cut to the face groups the flags name, if they name any.
fn cut_to_groups(
    mesh: AnimatedMesh,
    a: &MeshArgs,
    notes: &mut Vec<String>,
) -> Result<AnimatedMesh> {
    Ok(match kept_groups(&mesh.topology, a, notes)? {
        Some(part) => mesh.with_topology(part)?,
        None => mesh,
    })
}

/// The polygons of the face groups the flags name, noted, or `None` when
/// they name none.
fn kept_groups(
    topology: &Topology,
    a: &MeshArgs,
    notes: &mut Vec<String>,
) -> Result<Option<Topology>> {
    if a.groups.is_empty() {
        return Ok(None);
    }
    let part = topology.only_groups(&a.groups).map_err(flag_error)?;
    notes.push(format!(
        "Only the face groups {} were analysed ({} of the mesh's {} faces; per-face output numbers the kept faces from 0, in the mesh's order).",
        a.groups.join(", "),
        part.face_count(),
        topology.face_count(),
    ));
    Ok(Some(part))
}

/// Refuses the flags that do not apply to a mesh of this kind.
fn check_flags(path: &Path, kind: MeshKind, a: &MeshArgs) -> Result<()> {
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
    Ok(())
}

/// The frame interval (s) the flags give, or `None` for a file that can
/// give its own.
fn frame_interval(kind: MeshKind, a: &MeshArgs) -> Result<Option<f64>> {
    Ok(match (a.fps, a.dt) {
        (Some(fps), None) => Some(1.0 / positive(fps, "--fps", "frames per second")?),
        (None, Some(dt)) => Some(positive(dt, "--dt", "s")?),
        _ if matches!(kind, MeshKind::Gltf | MeshKind::Usd | MeshKind::Mdd) => None,
        _ => bail!("give the frame rate with --fps N or the frame interval with --dt S"),
    })
}

/// The kind of the mesh at `path`, once the flags are checked to apply to
/// it, and the frame interval (s) they give.
fn kind_and_interval(path: &Path, a: &MeshArgs) -> Result<(MeshKind, Option<f64>)> {
    let kind = mesh_kind(path);
    check_flags(path, kind, a)?;
    Ok((kind, frame_interval(kind, a)?))
}

/// Every face of the mesh at `path`, read as the flags say.
fn read_whole(
    path: &Path,
    a: &MeshArgs,
    periodic: bool,
    notes: &mut Vec<String>,
) -> Result<wingbeat_core::AnimatedMesh> {
    let (kind, dt) = kind_and_interval(path, a)?;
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
        MeshKind::Mdd | MeshKind::PointCache => {
            let (topology, cache, timing) = open_cache(path, a, dt, periodic, notes)?;
            cache.load(topology, timing)?
        }
        MeshKind::ObjSequence => read_obj_sequence(path, &load_options(a, dt, periodic)?)?,
    })
}

/// How to read an OBJ sequence or a PC2 cache, from the flags.
fn load_options(a: &MeshArgs, dt: Option<f64>, periodic: bool) -> Result<LoadOptions> {
    Ok(LoadOptions {
        scale: a.units.scale(),
        flip_normals: a.flip_normals,
        axes: axes(&a.axes, wingbeat_core::AxisMap::IDENTITY)?,
        timing: Timing {
            dt: dt.expect("checked for OBJ and PC2 before"),
            periodic,
        },
    })
}

/// Opens the point cache at `path` (PC2 or MDD) as the flags say, noting
/// what it assumed; its frames are not read yet.
fn open_cache(
    path: &Path,
    a: &MeshArgs,
    dt: Option<f64>,
    periodic: bool,
    notes: &mut Vec<String>,
) -> Result<(Topology, CacheFile, Timing)> {
    let base = base_obj(path, a.base.as_deref())?;
    if mesh_kind(path) == MeshKind::Mdd {
        let options = mdd_options(a, dt, periodic)?;
        let (topology, cache, timing, info) = wingbeat_formats::mdd::open(path, base, &options)?;
        notes.push(mdd_note(a, dt, &info));
        Ok((topology, cache, timing))
    } else {
        let load = load_options(a, dt, periodic)?;
        let (topology, cache) = wingbeat_formats::pc2::open(path, base, &load)?;
        Ok((topology, cache, load.timing))
    }
}

/// Whether to read a point cache's or an OBJ sequence's frames from their
/// files as the solver needs them rather than hold them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Stream {
    /// `--stream`.
    Always,
    /// When every frame's positions would take more than [`STREAM_ABOVE`]
    /// bytes.
    Large,
    /// Every frame is needed in memory (exports, per-face output).
    Never,
}

/// Positions (bytes) above which a point cache or an OBJ sequence is read
/// frame by frame unless every frame is needed in memory: 1 GB.
const STREAM_ABOVE: u128 = 1_000_000_000;

impl Stream {
    /// Whether a mesh whose frames would take `held_bytes` in memory (as
    /// f64 positions) is read from its files frame by frame.
    fn reads_file(self, held_bytes: u128) -> bool {
        match self {
            Stream::Always => true,
            Stream::Large => held_bytes > STREAM_ABOVE,
            Stream::Never => false,
        }
    }
}

/// A mesh read frame by frame: its polygons (cut to the groups the flags
/// name), its open files and its time base.
pub(crate) struct Streamed {
    topology: Topology,
    files: StreamedFiles,
    timing: Timing,
}

/// Where a streamed mesh's frames are read from.
enum StreamedFiles {
    Cache(CacheFile),
    Obj(ObjFrames),
}

impl StreamedFiles {
    fn source(&self) -> &dyn wingbeat_core::FrameSource {
        match self {
            StreamedFiles::Cache(c) => c,
            StreamedFiles::Obj(o) => o,
        }
    }

    /// Bytes that every frame's positions would take held in memory.
    fn held_bytes(&self) -> u128 {
        match self {
            StreamedFiles::Cache(c) => c.held_bytes(),
            StreamedFiles::Obj(o) => o.held_bytes(),
        }
    }

    /// Every frame in memory after all.
    fn load(&self, topology: Topology, timing: Timing) -> Result<AnimatedMesh> {
        Ok(match self {
            StreamedFiles::Cache(c) => c.load(topology, timing)?,
            StreamedFiles::Obj(o) => o.load(topology, timing)?,
        })
    }

    /// The lowest-numbered frame that could not be read, taken.
    fn take_failure(&self) -> Option<wingbeat_formats::FormatError> {
        match self {
            StreamedFiles::Cache(c) => c.take_failure(),
            StreamedFiles::Obj(o) => o.take_failure(),
        }
    }
}

/// The mesh `analyze` reads: held in memory, or streamed from its files.
pub(crate) enum Input {
    Held(AnimatedMesh),
    Streamed(Box<Streamed>),
}

impl Input {
    /// The frames, wherever they are.
    pub(crate) fn frames(&self) -> MeshFrames<'_> {
        match self {
            Input::Held(m) => m.into(),
            Input::Streamed(s) => MeshFrames {
                topology: &s.topology,
                source: s.files.source(),
                timing: s.timing,
            },
        }
    }

    /// The frames, and the mesh when it is held.
    pub(crate) fn analysed(&self) -> crate::analyze::AnalysedMesh<'_> {
        crate::analyze::AnalysedMesh {
            frames: self.frames(),
            held: match self {
                Input::Held(m) => Some(m),
                Input::Streamed(_) => None,
            },
        }
    }

    /// The lowest-numbered frame of a streamed mesh that could not be
    /// read, taken.
    pub(crate) fn take_failure(&self) -> Option<wingbeat_formats::FormatError> {
        match self {
            Input::Held(_) => None,
            Input::Streamed(s) => s.files.take_failure(),
        }
    }
}

/// [`read_mesh`], except that a point cache or an OBJ sequence is left in
/// its files and read frame by frame when `stream` says so.
pub(crate) fn read_input(
    path: &Path,
    a: &MeshArgs,
    periodic: bool,
    stream: Stream,
    notes: &mut Vec<String>,
) -> Result<Input> {
    let kind = mesh_kind(path);
    if stream == Stream::Always && !kind.streams() {
        bail!(
            "--stream reads a point cache (.pc2 or .mdd) or an OBJ sequence frame by frame; {} is neither",
            path.display()
        );
    }
    if stream == Stream::Never || !kind.streams() {
        return Ok(Input::Held(read_mesh(path, a, periodic, notes)?));
    }
    let (_, dt) = kind_and_interval(path, a)?;
    let (topology, files, timing, what) = if kind.is_point_cache() {
        let (topology, cache, timing) = open_cache(path, a, dt, periodic, notes)?;
        let what = "The point cache's frames were read from the file";
        (topology, StreamedFiles::Cache(cache), timing, what)
    } else {
        let options = load_options(a, dt, periodic)?;
        let (topology, frames) = open_obj_sequence(path, &options)?;
        let what = "The OBJ sequence's frames were read from their files";
        (topology, StreamedFiles::Obj(frames), options.timing, what)
    };
    if !stream.reads_file(files.held_bytes()) {
        let mesh = files.load(topology, timing)?;
        return Ok(Input::Held(cut_to_groups(mesh, a, notes)?));
    }
    notes.push(format!(
        "{what} as the solver needed them ({:.1} GB of positions were not held in memory{}).",
        files.held_bytes() as f64 / 1e9,
        if stream == Stream::Always {
            "; --stream"
        } else {
            "; more than 1 GB, so automatically"
        }
    ));
    let topology = kept_groups(&topology, a, notes)?.unwrap_or(topology);
    Ok(Input::Streamed(Box::new(Streamed {
        topology,
        files,
        timing,
    })))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_cache_streams_above_a_gigabyte_unless_told() {
        // 200,000 vertices x 1,000 frames x 24 bytes: 4.8 GB.
        let big = 200_000u128 * 1_000 * 24;
        assert!(Stream::Large.reads_file(big));
        assert!(Stream::Large.reads_file(STREAM_ABOVE + 1));
        assert!(!Stream::Large.reads_file(STREAM_ABOVE));
        assert!(!Stream::Large.reads_file(240_000_000));
        assert!(Stream::Always.reads_file(24));
        assert!(!Stream::Never.reads_file(big));
    }
}
