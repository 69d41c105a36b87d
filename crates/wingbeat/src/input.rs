//! Opening a mesh file: which kind it is (from its extension), each
//! reader with the options that apply to it (the others refused by name),
//! and the notes each leaves for the summary (what it assumed). The command
//! line, Python and the viewer all open files through [`Opener`].

use std::path::Path;

use anyhow::{bail, Result};
use wingbeat_core::{AnimatedMesh, MeshFrames, Timing, Topology};
use wingbeat_formats::cache::CacheFile;
#[cfg(any(feature = "gltf", feature = "usd"))]
use wingbeat_formats::period::PeriodEnd;
use wingbeat_formats::sequence::{open_obj_sequence, LoadOptions, ObjFrames};
#[cfg(feature = "usd")]
use wingbeat_formats::usd::{UsdInfo, UsdOptions};

#[cfg(feature = "usd")]
use crate::options::Units;
use crate::options::{option_error, positive, InputOptions};

/// Reads a USD stage: in this process by default ([`read_usd_here`]); the
/// command line gives one that reads it in a process of its own, since a
/// damaged crate file can make the USD library ask for more memory than
/// there is, which ends the process.
#[cfg(feature = "usd")]
pub type UsdReader = fn(&Path, &UsdOptions) -> Result<(AnimatedMesh, UsdInfo)>;

/// Reads a USD stage in this process.
#[cfg(feature = "usd")]
pub fn read_usd_here(path: &Path, options: &UsdOptions) -> Result<(AnimatedMesh, UsdInfo)> {
    Ok(wingbeat_formats::usd::read(path, options)?)
}

/// Opens mesh files of every supported kind.
#[derive(Debug, Clone, Copy)]
pub struct Opener {
    /// How USD stages are read.
    #[cfg(feature = "usd")]
    pub usd: UsdReader,
}

// Derivable only where the `usd` feature, and with it the reader, is off.
#[allow(clippy::derivable_impls)]
impl Default for Opener {
    fn default() -> Self {
        Opener {
            #[cfg(feature = "usd")]
            usd: read_usd_here,
        }
    }
}

/// The error for a file whose reader this build leaves out (`feature`).
#[cfg(not(all(feature = "gltf", feature = "usd")))]
fn not_built(path: &Path, what: &str, feature: &str) -> anyhow::Error {
    anyhow::anyhow!(
        "{}: this build of wingbeat reads no {what} (its `{feature}` feature is off)",
        path.display()
    )
}

/// The mesh's file kind, from its extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MeshKind {
    /// A directory or pattern of OBJ frames (anything not named below).
    ObjSequence,
    /// A `.pc2` point cache.
    PointCache,
    /// An `.mdd` point cache.
    Mdd,
    /// A glTF animation (`.gltf`, `.glb`).
    Gltf,
    /// A USD stage (`.usd`, `.usda`, `.usdc`, `.usdz`).
    Usd,
}

/// The kind of the mesh file at `p`, from its extension.
#[must_use]
pub fn mesh_kind(p: &Path) -> MeshKind {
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
    #[must_use]
    pub fn is_point_cache(self) -> bool {
        matches!(self, MeshKind::PointCache | MeshKind::Mdd)
    }

    /// A kind whose frames can be read from its files as the solver needs
    /// them (`--stream`): a point cache or an OBJ sequence.
    fn streams(self) -> bool {
        self.is_point_cache() || self == MeshKind::ObjSequence
    }
}

/// Refuses `--base` for a mesh that is not a point cache.
pub fn check_base(mesh: &Path, base: Option<&Path>) -> Result<()> {
    if base.is_some() && !mesh_kind(mesh).is_point_cache() {
        bail!(
            "--base gives the polygons of a point cache (.pc2 or .mdd); {} is not one",
            mesh.display()
        );
    }
    Ok(())
}

/// The `--base` OBJ a point cache `mesh` needs for its polygons.
fn base_obj<'a>(mesh: &Path, base: Option<&'a Path>) -> Result<&'a Path> {
    match base {
        Some(b) => Ok(b),
        None => bail!(
            "{}: a point cache needs the OBJ that gives its polygons: --base wing.obj",
            mesh.display()
        ),
    }
}

/// How to read a USD stage, from the options: the stage's own units unless
/// `cm` or `mm`, its own axes unless given.
#[cfg(feature = "usd")]
pub fn usd_options(a: &InputOptions) -> Result<UsdOptions> {
    Ok(UsdOptions {
        mesh_name: a.mesh_name.clone(),
        fps: a.fps,
        periodic: a.periodic,
        scale: (a.units != Units::M).then(|| a.units.scale()),
        flip_normals: a.flip_normals,
        axes: if a.axes.given() {
            Some(a.axes.map_or(wingbeat_core::AxisMap::IDENTITY)?)
        } else {
            None
        },
    })
}

impl Opener {
    /// Reads a USD stage: not in this build.
    #[cfg(not(feature = "usd"))]
    fn read_usd(&self, path: &Path, _: &InputOptions, _: &mut Vec<String>) -> Result<AnimatedMesh> {
        Err(not_built(path, "USD stages", "usd"))
    }

    /// Reads a USD stage as the options say, noting what it assumed.
    #[cfg(feature = "usd")]
    fn read_usd(
        &self,
        path: &Path,
        a: &InputOptions,
        notes: &mut Vec<String>,
    ) -> Result<wingbeat_core::AnimatedMesh> {
        let options = usd_options(a)?;
        let given_axes = options.axes.is_some();
        let (mesh, info) = (self.usd)(path, &options)?;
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
}

/// How to read an MDD cache, from the options.
fn mdd_options(a: &InputOptions, dt: Option<f64>) -> Result<wingbeat_formats::mdd::MddOptions> {
    Ok(wingbeat_formats::mdd::MddOptions {
        scale: a.units.scale(),
        flip_normals: a.flip_normals,
        axes: a.axes.map_or(wingbeat_formats::mdd::mdd_axes())?,
        dt,
        periodic: a.periodic,
    })
}

/// What reading an MDD cache assumed, for the summary.
fn mdd_note(a: &InputOptions, dt: Option<f64>, info: &wingbeat_formats::mdd::MddInfo) -> String {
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

impl Opener {
    /// The mesh at `path`, read as `a` says and cut to the face groups it
    /// names, with what was assumed in reading it added to `notes`.
    /// Positions come back in metres, in wingbeat's axes (x forward, y up,
    /// z side).
    ///
    /// ```
    /// use wingbeat::{InputOptions, Opener};
    ///
    /// // The example wing: 42 OBJ frames at 500 frames/s.
    /// let options = InputOptions {
    ///     fps: Some(500.0),
    ///     ..InputOptions::default()
    /// };
    /// let mut notes = Vec::new();
    /// let mesh = Opener::default().read_mesh(
    ///     std::path::Path::new("../../examples/flapping_wing"),
    ///     &options,
    ///     &mut notes,
    /// )?;
    /// assert_eq!(mesh.frame_count(), 42);
    /// assert!((mesh.timing.dt - 0.002).abs() < 1e-15);
    /// // Without a rate an OBJ sequence is refused, naming the options.
    /// let e = Opener::default()
    ///     .read_mesh(std::path::Path::new("../../examples/flapping_wing"), &InputOptions::default(), &mut notes)
    ///     .unwrap_err();
    /// assert!(e.to_string().contains("--fps"));
    /// # Ok::<(), anyhow::Error>(())
    /// ```
    pub fn read_mesh(
        &self,
        path: &Path,
        a: &InputOptions,
        notes: &mut Vec<String>,
    ) -> Result<AnimatedMesh> {
        let mesh = self.read_whole(path, a, notes)?;
        cut_to_groups(mesh, a, notes)
    }

    /// Every face of the mesh at `path`, read as `a` says.
    fn read_whole(
        &self,
        path: &Path,
        a: &InputOptions,
        notes: &mut Vec<String>,
    ) -> Result<AnimatedMesh> {
        let (kind, dt) = kind_and_interval(path, a)?;
        Ok(match kind {
            MeshKind::Gltf => read_gltf(path, a, notes)?,
            MeshKind::Usd => self.read_usd(path, a, notes)?,
            MeshKind::Mdd | MeshKind::PointCache => {
                let (topology, cache, timing) = open_cache(path, a, dt, notes)?;
                cache.load(topology, timing)?
            }
            MeshKind::ObjSequence => {
                let options = load_options(a, dt)?;
                let (topology, frames) = open_obj_sequence(path, &options)?;
                note_gaps(&frames, notes);
                frames.load(topology, options.timing)?
            }
        })
    }

    /// [`Opener::read_mesh`], except that a point cache or an OBJ sequence
    /// is left in its files and read frame by frame when `stream` says so.
    pub fn read_input(
        &self,
        path: &Path,
        a: &InputOptions,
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
            return Ok(Input::Held(self.read_mesh(path, a, notes)?));
        }
        let (_, dt) = kind_and_interval(path, a)?;
        let (topology, files, timing, what) = if kind.is_point_cache() {
            let (topology, cache, timing) = open_cache(path, a, dt, notes)?;
            let what = "The point cache's frames were read from the file";
            (topology, StreamedFiles::Cache(cache), timing, what)
        } else {
            let options = load_options(a, dt)?;
            let (topology, frames) = open_obj_sequence(path, &options)?;
            note_gaps(&frames, notes);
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
}

/// `mesh` cut to the face groups `a` names, if it names any.
fn cut_to_groups(
    mesh: AnimatedMesh,
    a: &InputOptions,
    notes: &mut Vec<String>,
) -> Result<AnimatedMesh> {
    Ok(match kept_groups(&mesh.topology, a, notes)? {
        Some(part) => mesh.with_topology(part)?,
        None => mesh,
    })
}

/// The polygons of the face groups `a` names, noted, or `None` when it
/// names none.
fn kept_groups(
    topology: &Topology,
    a: &InputOptions,
    notes: &mut Vec<String>,
) -> Result<Option<Topology>> {
    if a.groups.is_empty() {
        return Ok(None);
    }
    let part = topology.only_groups(&a.groups).map_err(option_error)?;
    notes.push(format!(
        "Only the face groups {} were analysed ({} of the mesh's {} faces; per-face output numbers the kept faces from 0, in the mesh's order).",
        a.groups.join(", "),
        part.face_count(),
        topology.face_count(),
    ));
    Ok(Some(part))
}

/// Refuses the options that do not apply to a mesh of this kind.
fn check_options(path: &Path, kind: MeshKind, a: &InputOptions) -> Result<()> {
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

/// The frame interval (s) `a` gives, or `None` for a file that can give
/// its own.
fn frame_interval(kind: MeshKind, a: &InputOptions) -> Result<Option<f64>> {
    Ok(match (a.fps, a.dt) {
        (Some(_), Some(_)) => {
            bail!("give the frame rate (--fps) or the frame interval (--dt), not both")
        }
        (Some(fps), None) => Some(1.0 / positive(fps, "--fps", "frames per second")?),
        (None, Some(dt)) => Some(positive(dt, "--dt", "s")?),
        _ if matches!(kind, MeshKind::Gltf | MeshKind::Usd | MeshKind::Mdd) => None,
        _ => bail!("give the frame rate with --fps N or the frame interval with --dt S"),
    })
}

/// The kind of the mesh at `path`, once the options are checked to apply
/// to it, and the frame interval (s) they give.
fn kind_and_interval(path: &Path, a: &InputOptions) -> Result<(MeshKind, Option<f64>)> {
    let kind = mesh_kind(path);
    check_options(path, kind, a)?;
    Ok((kind, frame_interval(kind, a)?))
}

/// Reads a glTF animation: not in this build.
#[cfg(not(feature = "gltf"))]
fn read_gltf(path: &Path, _: &InputOptions, _: &mut Vec<String>) -> Result<AnimatedMesh> {
    Err(not_built(path, "glTF animations", "gltf"))
}

/// Reads a glTF animation as `a` says, noting what it assumed.
#[cfg(feature = "gltf")]
fn read_gltf(path: &Path, a: &InputOptions, notes: &mut Vec<String>) -> Result<AnimatedMesh> {
    let options = wingbeat_formats::gltf::GltfOptions {
        animation: a
            .animation
            .as_deref()
            .map(wingbeat_formats::gltf::AnimationChoice::parse),
        mesh_name: a.mesh_name.clone(),
        fps: a.fps,
        periodic: a.periodic,
        scale: a.units.scale(),
        flip_normals: a.flip_normals,
        axes: a.axes.map_or(wingbeat_formats::gltf::gltf_axes())?,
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
    Ok(mesh)
}

/// How to read an OBJ sequence or a PC2 cache, from the options.
/// What `--allow-frame-gaps` let through, for the summary's assumptions.
fn note_gaps(frames: &ObjFrames, notes: &mut Vec<String>) {
    let gaps = frames.gaps();
    if !gaps.is_empty() {
        let n: u64 = gaps.iter().map(|g| g.len()).sum();
        notes.push(format!(
            "{n} frame(s) are missing from the OBJ sequence's numbering ({}); its {} files were analysed as consecutive frames (--allow-frame-gaps).",
            wingbeat_formats::sequence::describe_gaps(gaps),
            wingbeat_core::FrameSource::frame_count(frames)
        ));
    }
}

fn load_options(a: &InputOptions, dt: Option<f64>) -> Result<LoadOptions> {
    Ok(LoadOptions {
        scale: a.units.scale(),
        flip_normals: a.flip_normals,
        axes: a.axes.map_or(wingbeat_core::AxisMap::IDENTITY)?,
        timing: Timing {
            dt: dt.expect("checked for OBJ and PC2 before"),
            periodic: a.periodic,
        },
        allow_gaps: a.allow_frame_gaps,
    })
}

/// Opens the point cache at `path` (PC2 or MDD) as `a` says, noting what
/// it assumed; its frames are not read yet.
fn open_cache(
    path: &Path,
    a: &InputOptions,
    dt: Option<f64>,
    notes: &mut Vec<String>,
) -> Result<(Topology, CacheFile, Timing)> {
    let base = base_obj(path, a.base.as_deref())?;
    if mesh_kind(path) == MeshKind::Mdd {
        let options = mdd_options(a, dt)?;
        let (topology, cache, timing, info) = wingbeat_formats::mdd::open(path, base, &options)?;
        notes.push(mdd_note(a, dt, &info));
        Ok((topology, cache, timing))
    } else {
        let load = load_options(a, dt)?;
        let (topology, cache) = wingbeat_formats::pc2::open(path, base, &load)?;
        Ok((topology, cache, load.timing))
    }
}

/// Whether to read a point cache's or an OBJ sequence's frames from their
/// files as the solver needs them rather than hold them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stream {
    /// Always (`--stream`).
    Always,
    /// When every frame's positions would take more than [`STREAM_ABOVE`]
    /// bytes.
    Large,
    /// Every frame is needed in memory (exports, per-face output).
    Never,
}

/// Positions (bytes) above which a point cache or an OBJ sequence is read
/// frame by frame unless every frame is needed in memory: 1 GB.
pub const STREAM_ABOVE: u128 = 1_000_000_000;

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

/// A mesh read frame by frame: its polygons (cut to the groups the options
/// name), its open files and its time base.
pub struct Streamed {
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

/// A mesh that was read: held in memory, or streamed from its files.
pub enum Input {
    /// Every frame in memory.
    Held(AnimatedMesh),
    /// Frames read from the files as the solver asks for them.
    Streamed(Box<Streamed>),
}

/// The mesh an analysis was of: its frames, and the mesh itself when it is
/// held in memory (not when its frames were read on demand), which exports
/// need.
#[derive(Clone, Copy)]
pub struct AnalysedMesh<'a> {
    /// The frames, wherever they are.
    pub frames: MeshFrames<'a>,
    /// The mesh, when every frame is in memory.
    pub held: Option<&'a AnimatedMesh>,
}

impl<'a> From<&'a AnimatedMesh> for AnalysedMesh<'a> {
    fn from(mesh: &'a AnimatedMesh) -> Self {
        AnalysedMesh {
            frames: mesh.into(),
            held: Some(mesh),
        }
    }
}

impl Input {
    /// The frames, wherever they are.
    #[must_use]
    pub fn frames(&self) -> MeshFrames<'_> {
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
    #[must_use]
    pub fn analysed(&self) -> AnalysedMesh<'_> {
        AnalysedMesh {
            frames: self.frames(),
            held: match self {
                Input::Held(m) => Some(m),
                Input::Streamed(_) => None,
            },
        }
    }

    /// The lowest-numbered frame of a streamed mesh that could not be
    /// read, taken.
    #[must_use]
    pub fn take_failure(&self) -> Option<wingbeat_formats::FormatError> {
        match self {
            Input::Held(_) => None,
            Input::Streamed(s) => s.files.take_failure(),
        }
    }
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
