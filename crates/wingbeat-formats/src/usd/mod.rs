//! USD stages (`.usda` text, `.usdc` binary, `.usdz` packages), read with
//! the `openusd` crate, as Blender, Houdini, Maya and Omniverse export an
//! animated mesh: the points of every `Mesh` prim at each time code (time
//! samples interpolated linearly, as USD resolves them), under the
//! transforms of the prim and its `Xform` ancestors at that time.
//!
//! - A mesh bound to a skeleton (UsdSkel, as Blender writes an
//!   armature-driven mesh or shape keys) is posed from its skeleton's
//!   animation: blend shapes, then linear blend skinning (see `skin.rs`).
//! - Each mesh becomes a face group named by its prim path; meshes inside
//!   instances are read through their instance proxies.
//! - The polygons are read once; polygons time-sampled to other values are
//!   refused.
//! - A mesh whose `orientation` is `leftHanded` has its polygons' winding
//!   reversed, so that right-hand normals are the ones USD means.
//! - Units: the stage's `metersPerUnit` (USD's fallback, 0.01, when it is
//!   not authored) unless a scale is given.
//! - Axes: the stage's `upAxis`. `Y` maps as glTF does (y up, +z forward),
//!   `Z` as Blender's scene is laid out (z up, -y forward).
//! - Time: the stage's `startTimeCode..endTimeCode` (else the span of the
//!   points' and skeleton animations' time samples) at `timeCodesPerSecond` (24 when unauthored), or
//!   at a chosen frame rate. A periodic clip leaves out the end time code,
//!   which is the start one period on.

use std::path::Path;

use glam::DVec3;
use openusd::schemas::geom::{self, Gprim, PointBased};
use openusd::sdf;
use openusd::usd::{self, SchemaBase, Stage, TimeCode};
use wingbeat_core::{AnimatedMesh, AxisMap, Timing, Topology};

use crate::error::FormatError;
use crate::period::{Ends, PeriodEnd};

mod skin;
mod transforms;
pub mod wire;

use skin::{Binding, Skin};
use transforms::{transform_chain, world_transform, Transformed};

/// How to read a USD stage.
#[derive(Debug, Clone, PartialEq)]
pub struct UsdOptions {
    /// Only the meshes whose prim path, or last path element, is this.
    pub mesh_name: Option<String>,
    /// Frames per second to sample at; `None` for one frame per time code.
    pub fps: Option<f64>,
    /// The time range is one period (the end time code is the start one
    /// period on); otherwise an open clip whose last frame is the end.
    pub periodic: bool,
    /// Metres per file unit; `None` for the stage's `metersPerUnit`.
    pub scale: Option<f64>,
    /// Reverse every polygon's winding.
    pub flip_normals: bool,
    /// File axes to wingbeat's; `None` for the stage's `upAxis`.
    pub axes: Option<AxisMap>,
}

/// What was read, for the summary.
#[derive(Debug, Clone, PartialEq)]
pub struct UsdInfo {
    /// The meshes' prim paths (the face groups).
    pub meshes: Vec<String>,
    /// The first time code sampled (time codes).
    pub start: f64,
    /// The last time code sampled (time codes).
    pub end: f64,
    /// Time codes per second (1/s).
    pub time_codes_per_second: f64,
    /// Frames per second used (1/s).
    pub fps: f64,
    /// Whether the rate is one frame per time code rather than the user's.
    pub fps_from_stage: bool,
    /// Metres per file unit used (m).
    pub meters_per_unit: f64,
    /// Whether the stage authored `metersPerUnit` (else USD's fallback or
    /// the given scale was used).
    pub meters_from_stage: bool,
    /// The stage's up axis, `Y` or `Z`.
    pub up_axis: String,
    /// For a periodic stage, whether the pose at its end time code is its
    /// start's again, or the one before it (then the period is one time
    /// code longer than the range); `None` for an open clip.
    pub period_end: Option<PeriodEnd>,
    /// Meshes bound to a skeleton outside any `SkelRoot`, which UsdSkel
    /// does not skin: read as their points.
    pub unskinned_outside_root: Vec<String>,
    /// The meshes deformed by a skeleton (UsdSkel), each described as
    /// `mesh by skeleton (animation)`.
    pub skinned: Vec<String>,
}

/// More frames than this is taken for a mistake (a rate far too high).
const MAX_FRAMES: usize = 1_000_000;

fn bad(path: &Path, message: impl Into<String>) -> FormatError {
    FormatError::content(path, message)
}

/// The axis map a USD stage's `upAxis` implies.
#[must_use]
pub fn usd_axes(up_axis: &str) -> AxisMap {
    if up_axis == "Z" {
        AxisMap::from_up_forward("z", "-y").expect("a valid axis pair")
    } else {
        AxisMap::from_up_forward("y", "z").expect("a valid axis pair")
    }
}

/// Reads a USD stage's animated meshes.
pub fn read(path: &Path, options: &UsdOptions) -> Result<(AnimatedMesh, UsdInfo), FormatError> {
    crate::input_file::check(path, crate::input_file::Kind::Usd)?;
    crate::guard::guarded(
        path,
        "not a USD stage that could be read (the USD reader failed on it)",
        || read_checked(path, options),
    )
}

/// One mesh prim's fixed part.
struct Part {
    mesh: geom::Mesh,
    polygons: Vec<Vec<u32>>,
    points: usize,
    /// The prims whose transforms place the points, innermost first: the
    /// mesh and its ancestors, or for a skinned mesh its skeleton and the
    /// skeleton's ancestors.
    chain: Vec<Transformed>,
    /// The skeleton that deforms the mesh, if one does.
    skin: Option<Skin>,
    /// The mesh is bound to a skeleton but not under a SkelRoot, so USD
    /// (and this reader) does not skin it.
    outside_root: bool,
}

impl Part {
    /// The mesh's prim path.
    fn path(&self) -> &sdf::Path {
        self.mesh.prim().path()
    }
}

fn read_checked(path: &Path, options: &UsdOptions) -> Result<(AnimatedMesh, UsdInfo), FormatError> {
    let stage = Stage::open(&path.to_string_lossy()).map_err(|e| {
        bad(
            path,
            format!("is not a USD stage that could be read: {e:#}"),
        )
    })?;
    let (up_axis, meters, meters_from_stage) = stage_units(&stage);
    let mut all = Vec::new();
    stage
        .traverse(usd::PrimPredicate::DEFAULT_PROXIES, |p| all.push(p.clone()))
        .map_err(|e| bad(path, format!("its prims could not be read: {e:#}")))?;
    let mut meshes = Vec::new();
    for p in all {
        if let Some(m) = geom::Mesh::get(&stage, p.clone())
            .map_err(|e| bad(path, format!("prim {}: {e:#}", p.as_str())))?
        {
            meshes.push(m);
        }
    }
    if meshes.is_empty() {
        return Err(bad(path, "has no Mesh prims"));
    }
    if let Some(name) = &options.mesh_name {
        let names: Vec<String> = meshes
            .iter()
            .map(|m| m.prim().path().as_str().to_string())
            .collect();
        meshes.retain(|m| {
            let p = m.prim().path();
            p.as_str() == name || p.name() == Some(name.as_str())
        });
        if meshes.is_empty() {
            return Err(bad(
                path,
                format!(
                    "has no Mesh prim named `{name}`; its meshes are: {}",
                    names.join(", ")
                ),
            ));
        }
    }
    let parts = meshes
        .into_iter()
        .map(|m| part(&stage, m, path))
        .collect::<Result<Vec<_>, _>>()?;
    let (start, end) = time_range(&stage, &parts, path)?;
    // A periodic stage's period: its time range, or one time code (a frame,
    // as Blender, Houdini and Maya write them) more when the pose at its end
    // is not the pose at its start again. A range of less than two time
    // codes is taken as the period.
    let ends = (options.periodic && end - start >= 2.0)
        .then(|| Ends::find(start, end, 1.0, |t| pose(&parts, t, path)))
        .transpose()?;
    let period_end = options
        .periodic
        .then(|| ends.as_ref().map_or(PeriodEnd::LastIsFirst, |e| e.kind));
    let range_end = ends.as_ref().map_or(end, |e| start + e.period());
    let (times, fps, tcps) = sample_times(&stage, (start, range_end), options, path)?;
    let scale = options.scale.unwrap_or(meters);
    let axes = options.axes.unwrap_or_else(|| usd_axes(&up_axis));
    let positions = sample(&parts, &times, ends.as_ref(), scale, axes, path)?;
    let topology = topology(&parts, path)?;
    let topology = if options.flip_normals {
        topology.flipped()
    } else {
        topology
    };
    let timing = Timing {
        dt: 1.0 / fps,
        periodic: options.periodic,
    };
    let mesh = AnimatedMesh::from_flat(topology, positions, times.len(), timing)
        .map_err(|e| FormatError::core(path, e))?;
    let info = UsdInfo {
        meshes: parts
            .iter()
            .map(|p| p.path().as_str().to_string())
            .collect(),
        start: times[0],
        end: times[times.len() - 1],
        time_codes_per_second: tcps,
        fps,
        fps_from_stage: options.fps.is_none(),
        meters_per_unit: scale,
        meters_from_stage: meters_from_stage && options.scale.is_none(),
        up_axis,
        period_end,
        unskinned_outside_root: parts
            .iter()
            .filter(|p| p.outside_root)
            .map(|p| p.path().as_str().to_string())
            .collect(),
        skinned: parts
            .iter()
            .filter_map(|p| {
                Some(format!(
                    "{} by {}",
                    p.path().as_str(),
                    p.skin.as_ref()?.describe()
                ))
            })
            .collect(),
    };
    Ok((mesh, info))
}

/// The time codes to sample (at least three), the frame rate and the
/// stage's time codes per second.
fn sample_times(
    stage: &Stage,
    (start, end): (f64, f64),
    options: &UsdOptions,
    path: &Path,
) -> Result<(Vec<f64>, f64, f64), FormatError> {
    let tcps = stage.root_layer().time_codes_per_second();
    if !(tcps.is_finite() && tcps > 0.0) {
        return Err(bad(
            path,
            format!("timeCodesPerSecond is {tcps:?}; it must be positive"),
        ));
    }
    let fps = options.fps.unwrap_or(tcps);
    let step = tcps / fps;
    // A whole number of steps, allowing for rounding in the rate.
    let whole = ((end - start) / step + 1e-9).floor();
    let frames = if options.periodic { whole } else { whole + 1.0 };
    if !(frames >= 3.0) {
        return Err(bad(
            path,
            format!(
                "time codes {start}..{end} at {fps} frames/s give {} frames; at least 3 are needed",
                frames.max(0.0)
            ),
        ));
    }
    if frames > MAX_FRAMES as f64 {
        return Err(bad(
            path,
            format!("time codes {start}..{end} at {fps} frames/s give {frames} frames, more than {MAX_FRAMES}"),
        ));
    }
    let times = (0..frames as usize)
        .map(|k| start + k as f64 * step)
        .collect();
    Ok((times, fps, tcps))
}

/// Every part's points at time code `t`, placed in the stage (in its units
/// and axes), part after part.
fn pose(parts: &[Part], t: f64, path: &Path) -> Result<Vec<DVec3>, FormatError> {
    let mut out = Vec::new();
    for p in parts {
        let world = world_transform(p, t, path)?;
        let mut points = points_at(&p.mesh, TimeCode::new(t), path)?;
        if points.len() != p.points {
            return Err(bad(
                path,
                format!(
                    "mesh {} has {} points at time code {t}, but {} at the first",
                    p.path().as_str(),
                    points.len(),
                    p.points
                ),
            ));
        }
        if let Some(s) = &p.skin {
            points = s.posed(&points, t, path)?;
        }
        for (i, q) in points.into_iter().enumerate() {
            let w = world.transform_point3(q);
            if !w.is_finite() {
                return Err(bad(
                    path,
                    format!(
                        "mesh {}, point {i} at time code {t}: not finite ({}, {}, {})",
                        p.path().as_str(),
                        w.x,
                        w.y,
                        w.z
                    ),
                ));
            }
            out.push(w);
        }
    }
    Ok(out)
}

/// Every part's points at each of `times`, placed in the stage, scaled to
/// metres and mapped to wingbeat's axes: `[frame][part][point]` flattened.
fn sample(
    parts: &[Part],
    times: &[f64],
    ends: Option<&Ends>,
    scale: f64,
    axes: AxisMap,
    path: &Path,
) -> Result<Vec<DVec3>, FormatError> {
    let vertices: usize = parts.iter().map(|p| p.points).sum();
    crate::memory::positions_fit(vertices, times.len()).map_err(|e| bad(path, e))?;
    let mut positions = Vec::with_capacity(times.len() * vertices);
    for &t in times {
        let posed = match ends.and_then(|e| e.past_last(t)) {
            Some(p) => p,
            None => pose(parts, t, path)?,
        };
        let scaled = posed.into_iter().map(|w| axes.apply(w * scale));
        // Scaling may overflow what was finite.
        for (i, w) in scaled.enumerate() {
            if !w.is_finite() {
                return Err(bad(
                    path,
                    format!("point {i} at time code {t}: not finite once scaled to metres"),
                ));
            }
            positions.push(w);
        }
    }
    Ok(positions)
}

/// The parts' polygons as one topology, their points numbered part after
/// part, each part a face group named by its prim path.
fn topology(parts: &[Part], path: &Path) -> Result<Topology, FormatError> {
    let (mut polygons, mut groups, mut base) = (Vec::new(), Vec::new(), 0u32);
    for p in parts {
        let first = polygons.len() as u32;
        polygons.extend(
            p.polygons
                .iter()
                .map(|f| f.iter().map(|&v| v + base).collect::<Vec<u32>>()),
        );
        groups.push((
            p.path().as_str().to_string(),
            (first..polygons.len() as u32).collect(),
        ));
        base += p.points as u32;
    }
    let vertices = base as usize;
    Topology::with_groups(vertices, &polygons, groups).map_err(|e| FormatError::core(path, e))
}

/// The stage's up axis (`Y` unless it says `Z`), metres per unit (USD's
/// fallback 0.01) and whether that was authored.
fn stage_units(stage: &Stage) -> (String, f64, bool) {
    let layer = stage.root_layer();
    let root = layer.pseudo_root();
    let field = |key: &str| root.as_ref().and_then(|r| r.field(key).ok().flatten());
    let up = match field("upAxis") {
        Some(sdf::Value::Token(t)) if t.as_str() == "Z" => "Z",
        Some(sdf::Value::String(s)) if s == "Z" => "Z",
        _ => "Y",
    };
    let meters = match field("metersPerUnit") {
        Some(sdf::Value::Double(m)) => Some(m),
        Some(sdf::Value::Float(m)) => Some(f64::from(m)),
        _ => None,
    };
    (up.to_string(), meters.unwrap_or(0.01), meters.is_some())
}

/// The mesh's polygons (checked), point count and transform chain.
fn part(stage: &Stage, mesh: geom::Mesh, path: &Path) -> Result<Part, FormatError> {
    let p = mesh.prim().path().clone();
    let name = p.as_str();
    // The polygons are read once: a mesh whose polygons are time-sampled
    // with different values (as Blender writes a mesh whose topology changes,
    // a remesh or a fluid) has no fixed topology to difference.
    let ints = |attr: usd::Attribute, what: &str| -> Result<Vec<i32>, FormatError> {
        let at = |e: anyhow::Error| bad(path, format!("mesh {name}: {what}: {e:#}"));
        let v = match attr.get_at::<sdf::Value>(TimeCode::EARLIEST).map_err(at)? {
            Some(sdf::Value::IntVec(v)) => v,
            Some(_) => return Err(bad(path, format!("mesh {name}: {what} is not an int[]"))),
            None => return Err(bad(path, format!("mesh {name} has no {what}"))),
        };
        let samples = attr.time_samples().map_err(at)?.unwrap_or_default();
        if let Some((t, _)) = samples
            .iter()
            .find(|(_, s)| !matches!(s, sdf::Value::IntVec(s) if *s == v))
        {
            return Err(bad(
                path,
                format!("mesh {name}: its {what} change over time (at time code {t}); the polygons must be the same at every frame"),
            ));
        }
        Ok(v)
    };
    let counts = ints(mesh.face_vertex_counts_attr(), "faceVertexCounts")?;
    let indices = ints(mesh.face_vertex_indices_attr(), "faceVertexIndices")?;
    let first = points_at(&mesh, TimeCode::EARLIEST, path)?;
    let points = first.len();
    let left = matches!(
        mesh.orientation_attr().get::<sdf::Value>(),
        Ok(Some(sdf::Value::Token(t))) if t.as_str() == "leftHanded"
    );
    let mut polygons = Vec::with_capacity(counts.len());
    let mut at = 0usize;
    for (f, &n) in counts.iter().enumerate() {
        if n < 3 {
            return Err(bad(
                path,
                format!("mesh {name}, face {f} has {n} vertices; a polygon needs at least 3"),
            ));
        }
        let n = n as usize;
        let Some(ids) = indices.get(at..at + n) else {
            return Err(bad(
                path,
                format!(
                    "mesh {name}: faceVertexCounts add up to more than the {} faceVertexIndices",
                    indices.len()
                ),
            ));
        };
        let mut poly = Vec::with_capacity(n);
        for &v in ids {
            if v < 0 || v as usize >= points {
                return Err(bad(
                    path,
                    format!(
                        "mesh {name}, face {f} refers to point {v}, but it has {points} points"
                    ),
                ));
            }
            poly.push(v as u32);
        }
        if left {
            poly.reverse();
        }
        polygons.push(poly);
        at += n;
    }
    if at != indices.len() {
        return Err(bad(
            path,
            format!(
                "mesh {name}: faceVertexCounts add up to {at}, but there are {} faceVertexIndices",
                indices.len()
            ),
        ));
    }
    if polygons.is_empty() {
        return Err(bad(path, format!("mesh {name} has no faces")));
    }
    // A skinned mesh's points are posed in its skeleton's space (UsdSkel
    // ignores the mesh's own transform); any other mesh's by its own
    // transform and its ancestors'.
    let (skin, outside_root) = match skin::skin(stage, &mesh, points, path)? {
        Binding::None => (None, false),
        Binding::Skin(s) => (Some(*s), false),
        Binding::OutsideSkelRoot => (None, true),
    };
    let first = match skin.as_ref().filter(|s| s.by_joints()) {
        Some(s) => Transformed::Skeleton(s.skeleton.clone()),
        None => Transformed::Mesh(mesh.clone()),
    };
    let chain = transform_chain(stage, first, path)?;
    Ok(Part {
        mesh,
        polygons,
        points,
        chain,
        skin,
        outside_root,
    })
}

/// A mesh's points at time `t` ([`TimeCode::EARLIEST`]: its first
/// authored ones), as `point3f[]` or `point3d[]`.
fn points_at(mesh: &geom::Mesh, t: TimeCode, path: &Path) -> Result<Vec<DVec3>, FormatError> {
    let name = mesh.prim().path().as_str().to_string();
    let attr = mesh.points_attr();
    let err = |e: anyhow::Error| bad(path, format!("mesh {name}: points: {e:#}"));
    if let Ok(Some(v)) = attr.get_at::<Vec<openusd::gf::Vec3f>>(t) {
        return Ok(v
            .into_iter()
            .map(|q| DVec3::new(q.x.into(), q.y.into(), q.z.into()))
            .collect());
    }
    match attr.get_at::<Vec<openusd::gf::Vec3d>>(t).map_err(err)? {
        Some(v) => Ok(v.into_iter().map(|q| DVec3::new(q.x, q.y, q.z)).collect()),
        None => Err(bad(path, format!("mesh {name} has no points"))),
    }
}

/// The time codes to sample: the stage's start and end, else the span of
/// the meshes' points' and their skeletons' animations' time samples.
fn time_range(stage: &Stage, parts: &[Part], path: &Path) -> Result<(f64, f64), FormatError> {
    let layer = stage.root_layer();
    if layer.has_start_time_code() && layer.has_end_time_code() {
        let (s, e) = (layer.start_time_code(), layer.end_time_code());
        if !(s.is_finite() && e.is_finite() && e > s) {
            return Err(bad(
                path,
                format!("startTimeCode {s} and endTimeCode {e} give no time range"),
            ));
        }
        return Ok((s, e));
    }
    let mut range: Option<(f64, f64)> = None;
    for p in parts {
        let mut times = p
            .mesh
            .points_attr()
            .time_sample_times()
            .map_err(|e| bad(path, format!("mesh {}: points: {e:#}", p.path().as_str())))?;
        if let Some(s) = &p.skin {
            times.extend(s.sample_times(path)?);
        }
        for t in times {
            range = Some(range.map_or((t, t), |(a, b)| (a.min(t), b.max(t))));
        }
    }
    match range {
        Some((s, e)) if e > s => Ok((s, e)),
        _ => Err(bad(
            path,
            "gives no time range: no startTimeCode and endTimeCode, and neither its meshes' points nor their skeletons' animations have time samples",
        )),
    }
}
