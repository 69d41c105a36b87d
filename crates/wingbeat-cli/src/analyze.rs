//! `wingbeat analyze`: flags checked into a configuration, then run.

use std::path::Path;

use anyhow::{bail, Context, Result};
use glam::DVec3;
use wingbeat_core::{
    analyze, Air, Analysis, CoefficientModel, DimensionlessInputs, ElementRule, FitCoefficients,
    ForceModel, Preset, SolveOptions, Terms, Timing, Weight,
};
use wingbeat_formats::results::{RunInfo, Summary};
use wingbeat_formats::sequence::{read_obj_sequence, LoadOptions};

use crate::args::{AnalyzeArgs, ElementArg, FlightArgs, ModelArg, ModelArgs, OutputArgs, UnitsArg};
use crate::table;

/// Parses `X,Y,Z` (three finite numbers) for parameter `name`.
pub fn parse_vec3(s: &str, name: &str) -> Result<DVec3> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    if parts.len() != 3 {
        bail!("{name}: expected three comma-separated numbers X,Y,Z, got `{s}`");
    }
    let mut v = [0.0; 3];
    for (slot, p) in v.iter_mut().zip(&parts) {
        *slot = p
            .parse::<f64>()
            .ok()
            .filter(|x| x.is_finite())
            .with_context(|| format!("{name}: `{p}` is not a finite number"))?;
    }
    Ok(DVec3::from_array(v))
}

/// A core parameter error, worded with the flag's name.
pub fn flag_error(e: wingbeat_core::CoreError) -> anyhow::Error {
    match e {
        wingbeat_core::CoreError::BadParameter { name, message } => {
            anyhow::anyhow!("--{name}: {message}")
        }
        other => anyhow::anyhow!(other),
    }
}

/// Wings, even a large drone's, span a few metres at most. A mesh read as
/// metres that spans more than 20 m across is more likely in millimetres
/// or centimetres: a sentence saying so, for the assumptions.
fn units_hint(positions: &[DVec3]) -> Option<String> {
    let (lo, hi) = positions.iter().fold(
        (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
        |(lo, hi), p| (lo.min(*p), hi.max(*p)),
    );
    let across = (hi - lo).length();
    (across > 20.0).then(|| {
        format!(
            "the mesh's coordinates were taken as metres (--units m), and it spans {across:.0} m across; if they are millimetres or centimetres, give --units mm or --units cm"
        )
    })
}

/// [`wingbeat_formats::memory::per_face_fits`], with what to leave out.
pub(crate) fn per_face_fits(faces: usize, frames: usize) -> Result<()> {
    wingbeat_formats::memory::per_face_fits(faces, frames).map_err(|e| {
        anyhow::anyhow!("{e}; analyse fewer frames or faces, or leave out --per-face (with --export-glb, its face colours: --color-by none)")
    })
}

pub(crate) fn positive(value: f64, name: &str, unit: &str) -> Result<f64> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        // `{value:?}`: 1e300 as `1e300`, not three hundred digits.
        bail!("{name} must be a positive number ({unit}), got {value:?}")
    }
}

/// The force model the flags describe.
pub fn force_model(m: &ModelArgs) -> Result<ForceModel> {
    let mut coefficients = match m.coefficients.as_str() {
        "thesis" => CoefficientModel::thesis(),
        "dickinson-1999" | "dickinson" => CoefficientModel::Fit(FitCoefficients::dickinson_1999()),
        "stalled-plate" => CoefficientModel::StalledPlate,
        "attached-plate" => CoefficientModel::AttachedPlate,
        path => {
            let p = Path::new(path);
            if !p.exists() {
                bail!(
                    "--coefficients: `{path}` is neither a model name (thesis, dickinson-1999, stalled-plate, attached-plate) nor an existing CSV file"
                );
            }
            CoefficientModel::Table(wingbeat_formats::coefficients::read_table(p)?)
        }
    };
    if m.thesis_a.is_some() || m.thesis_b.is_some() {
        match &mut coefficients {
            CoefficientModel::Thesis {
                lift_max,
                drag_half_max,
            } => {
                if let Some(a) = m.thesis_a {
                    *lift_max = a;
                }
                if let Some(b) = m.thesis_b {
                    *drag_half_max = b;
                }
            }
            _ => bail!(
                "--thesis-a and --thesis-b set the thesis curves; they need --coefficients thesis"
            ),
        }
    }
    let mut terms = Terms {
        lift: false,
        drag: false,
        added_mass: false,
        rotational: false,
    };
    for t in m.terms.split(',').map(str::trim).filter(|t| !t.is_empty()) {
        match t {
            "lift" => terms.lift = true,
            "drag" => terms.drag = true,
            "added-mass" | "added_mass" => terms.added_mass = true,
            "rotational" => terms.rotational = true,
            other => {
                bail!("--terms: unknown term `{other}` (use lift, drag, added-mass, rotational)")
            }
        }
    }
    let model = ForceModel {
        preset: match m.model {
            ModelArg::Thesis => Preset::Thesis,
            ModelArg::ThinPlate => Preset::ThinPlate,
        },
        coefficients,
        terms,
        element: match m.element {
            ElementArg::Square => ElementRule::Square,
            ElementArg::Strip => ElementRule::Strip,
        },
        pitch_axis: m.pitch_axis,
        air: Air {
            density: m.rho,
            viscosity: m.mu,
        },
    };
    model.validate().map_err(flag_error)?;
    Ok(model)
}

/// The flight condition: velocity, weight, dimensionless inputs, and what was assumed.
pub struct Flight {
    pub velocity: DVec3,
    pub weight: Option<Weight>,
    pub dimensionless: DimensionlessInputs,
    pub assumptions: Vec<String>,
}

pub fn flight(f: &FlightArgs, default_velocity: Option<(DVec3, &str)>) -> Result<Flight> {
    let mut assumptions = Vec::new();
    let velocity = match (&f.flight_velocity, default_velocity) {
        (Some(s), _) => parse_vec3(s, "--flight-velocity")?,
        (None, Some((v, why))) => {
            assumptions.push(format!(
                "flight velocity assumed ({:.3}, {:.3}, {:.3}) m/s: {why}",
                v.x, v.y, v.z
            ));
            v
        }
        (None, None) => {
            assumptions.push(
                "no flight velocity given: taken as 0 (right for a lab-frame mesh, whose forward motion is in the positions, or for hover; give --flight-velocity for a body-frame mesh)"
                    .into(),
            );
            DVec3::ZERO
        }
    };
    // Checked even without a mass, which is what uses it: a bad value is
    // a mistake either way.
    let g = positive(f.g, "--g", "m/s^2")?;
    let weight = match f.mass {
        Some(m) => Some(Weight {
            mass: positive(m, "--mass", "kg")?,
            g,
        }),
        None => None,
    };
    for (v, name) in [
        (f.chord, "--chord"),
        (f.amplitude, "--amplitude"),
        (f.frequency, "--frequency"),
    ] {
        if let Some(x) = v {
            positive(x, name, "SI")?;
        }
    }
    let speed = velocity.length();
    Ok(Flight {
        velocity,
        weight,
        dimensionless: DimensionlessInputs {
            speed: (speed > 0.0).then_some(speed),
            chord: f.chord,
            amplitude: f.amplitude,
            frequency: f.frequency,
        },
        assumptions,
    })
}

/// Writes the files and prints the summary as the output flags ask.
pub fn report(
    analysis: &Analysis,
    model: &ForceModel,
    info: RunInfo,
    mesh: &wingbeat_core::AnimatedMesh,
    mask: Option<&wingbeat_core::FaceMask>,
    out: &OutputArgs,
    progress: &crate::progress::Progress,
) -> Result<Summary> {
    let weight = info.weight;
    let (summary, mut written) = write_summary(&out.out, analysis, model, info, mesh, out)?;
    if !out.no_plots {
        let plots = wingbeat_report::analysis_plots(
            analysis,
            &mesh.topology,
            weight,
            Some(mesh),
            mask,
            analysis.flight_velocity,
        )
        .map_err(|e| anyhow::anyhow!("drawing the plots: {e}"))?;
        written.extend(write_report(
            &out.out,
            &summary.source.clone(),
            Some(&summary),
            None,
            &plots,
        )?);
    }
    progress.finish();
    if out.json {
        println!("{}", summary.to_json());
    } else if !out.quiet {
        print!("{}", table::render(&summary, &written));
    }
    Ok(summary)
}

/// Writes the result files of one analysis into `dir`; returns the summary
/// and the files written.
pub fn write_summary(
    dir: &Path,
    analysis: &Analysis,
    model: &ForceModel,
    mut info: RunInfo,
    mesh: &wingbeat_core::AnimatedMesh,
    out: &OutputArgs,
) -> Result<(Summary, Vec<std::path::PathBuf>)> {
    if info.dimensionless.frequency.is_none()
        && (info.dimensionless.amplitude.is_some() || info.dimensionless.chord.is_some())
    {
        info.dimensionless.frequency = Some(1.0 / analysis.period());
    }
    let summary = Summary::new(analysis, model, &info);
    let mut written = wingbeat_formats::results::write_results_as(
        dir,
        analysis,
        &summary,
        &mesh.topology,
        out.per_face_format(),
    )?;
    if out.export_mesh {
        let files =
            wingbeat_formats::sequence::write_obj_sequence(mesh, &dir.join("mesh"), "wing")?;
        written.push(dir.join("mesh"));
        debug_assert_eq!(files.len(), mesh.frame_count());
    }
    if out.export_glb {
        let p = dir.join("wing.glb");
        let colouring = face_colouring(analysis, out.color_by);
        wingbeat_formats::glb::write_glb(mesh, colouring.as_ref(), &p)?;
        written.push(p);
    }
    Ok((summary, written))
}

/// The wingbeat mean per face of what colours an exported GLB: the total
/// force per area (N/m^2) or the size of the angle of attack (deg), over the
/// frames where the face counts.
fn face_colouring(
    a: &Analysis,
    by: crate::args::ColorBy,
) -> Option<wingbeat_formats::glb::FaceColouring> {
    let pf = a.per_face.as_ref()?;
    let (quantity, unit) = match by {
        crate::args::ColorBy::None => return None,
        crate::args::ColorBy::Force => ("wingbeat mean of |total force| per area", "N/m^2"),
        crate::args::ColorBy::Alpha => ("wingbeat mean of |angle of attack|", "deg"),
    };
    let values = (0..pf.faces)
        .map(|f| {
            let (mut sum, mut n) = (0.0, 0usize);
            for k in 0..pf.frames {
                let i = pf.index(k, f);
                if !pf.counted[i] || pf.area[i].is_nan() || pf.area[i] <= 0.0 {
                    continue;
                }
                sum += match by {
                    // Its magnitude: the sign follows which side is dorsal,
                    // which a hovering wing turns over every half-stroke.
                    crate::args::ColorBy::Alpha => pf.alpha[i].abs().to_degrees(),
                    _ => pf.forces[i].total().length() / pf.area[i],
                };
                n += 1;
            }
            if n == 0 {
                0.0
            } else {
                sum / n as f64
            }
        })
        .collect();
    Some(wingbeat_formats::glb::FaceColouring {
        quantity: quantity.into(),
        unit: unit.into(),
        values,
    })
}

/// Writes `plots/` and `report.html` into `dir`; returns the report's path.
pub fn write_report(
    dir: &Path,
    title: &str,
    summary: Option<&Summary>,
    study: Option<&wingbeat_formats::study::StudyRecord>,
    plots: &[wingbeat_report::Plot],
) -> Result<Vec<std::path::PathBuf>> {
    std::fs::create_dir_all(dir.join("plots"))
        .with_context(|| format!("creating {}", dir.join("plots").display()))?;
    for (name, bytes) in wingbeat_report::plot_files(plots) {
        let p = dir.join(&name);
        std::fs::write(&p, bytes).with_context(|| format!("writing {}", p.display()))?;
    }
    let p = dir.join("report.html");
    let html = wingbeat_report::html::report(&format!("wingbeat: {title}"), summary, study, plots);
    std::fs::write(&p, html).with_context(|| format!("writing {}", p.display()))?;
    Ok(vec![p])
}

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

/// How to read a USD stage, from the flags `analyze` and `serve` share: the
/// stage's own units unless `--units cm|mm`, its own axes unless
/// `--up/--forward` or `--axes`.
pub(crate) fn usd_options(
    fps: Option<f64>,
    units: UnitsArg,
    axes_args: &crate::args::AxesArgs,
) -> Result<wingbeat_formats::usd::UsdOptions> {
    let given = axes_args.up.is_some() || axes_args.axes.is_some();
    Ok(wingbeat_formats::usd::UsdOptions {
        mesh_name: None,
        fps,
        periodic: true,
        scale: (units != UnitsArg::M).then(|| units.scale()),
        flip_normals: false,
        axes: if given {
            Some(axes(axes_args, wingbeat_core::AxisMap::IDENTITY)?)
        } else {
            None
        },
    })
}

/// Reads a USD stage as the flags say, noting what it assumed.
fn read_usd(
    a: &AnalyzeArgs,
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
    let (mesh, info) = wingbeat_formats::usd::read(&a.mesh, &options)?;
    notes.push(format!(
        "USD stage: meshes {}{}; time codes {}..{} at {} per second, sampled at {:.3} frames/s{}; {} m per unit{}; upAxis {}{}.",
        info.meshes.join(", "),
        if info.skinned.is_empty() {
            String::new()
        } else {
            format!(
                "; posed by their skeletons (UsdSkel): {}",
                info.skinned.join(", ")
            )
        },
        info.start,
        info.end,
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
    a: &AnalyzeArgs,
    dt: Option<f64>,
    periodic: bool,
    notes: &mut Vec<String>,
) -> Result<wingbeat_core::AnimatedMesh> {
    let Some(base) = &a.base else {
        bail!(
            "{}: a point cache needs the OBJ that gives its polygons: --base wing.obj",
            a.mesh.display()
        );
    };
    let given_axes = a.axes.up.is_some() || a.axes.axes.is_some();
    let options = wingbeat_formats::mdd::MddOptions {
        scale: a.units.scale(),
        flip_normals: a.flip_normals,
        axes: axes(&a.axes, wingbeat_formats::mdd::mdd_axes())?,
        dt,
        periodic,
    };
    let (mesh, info) = wingbeat_formats::mdd::read(&a.mesh, base, &options)?;
    let timing = match (dt, info.file_dt) {
        (None, Some(f)) => format!("a frame interval of {f:.6} s from its frame times"),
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
            " (its first set of points, the extra first frame Blender's exporter writes, left out)"
        } else {
            ""
        },
        if given_axes {
            "axes as the flags give them"
        } else {
            "LightWave's axes (y up, facing -z, left-handed), as MDD files hold them; --up/--forward or --axes set others"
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

pub fn run(a: AnalyzeArgs) -> Result<()> {
    let kind = mesh_kind(&a.mesh);
    if kind != MeshKind::Gltf && a.animation.is_some() {
        bail!("--animation chooses within a glTF file (.gltf or .glb)");
    }
    if !matches!(kind, MeshKind::Gltf | MeshKind::Usd) && a.mesh_name.is_some() {
        bail!("--mesh-name chooses within a glTF file (.gltf or .glb) or a USD stage (.usd, .usda, .usdc, .usdz)");
    }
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
    let model = force_model(&a.model)?;
    let mut flight = flight(&a.flight, None)?;
    let progress = crate::progress::Progress::new(3, a.output.quiet || a.output.json);
    progress.step("reading frames");
    let periodic = !a.clip;
    let mesh = match kind {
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
            let (mesh, info) = wingbeat_formats::gltf::read(&a.mesh, &options)?;
            flight.assumptions.push(format!(
                "glTF animation `{}` ({:.4} s) sampled at {:.3} frames/s{}; face groups {}.",
                info.animation,
                info.duration,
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
        MeshKind::Usd => read_usd(&a, periodic, &mut flight.assumptions)?,
        MeshKind::Mdd => read_mdd(&a, dt, periodic, &mut flight.assumptions)?,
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
                let Some(base) = &a.base else {
                    bail!(
                        "{}: a point cache needs the OBJ that gives its polygons: --base wing.obj",
                        a.mesh.display()
                    );
                };
                wingbeat_formats::pc2::read(&a.mesh, base, &load)?
            } else {
                read_obj_sequence(&a.mesh, &load)?
            }
        }
    };
    let mesh = if a.groups.is_empty() {
        mesh
    } else {
        let all = mesh.topology.face_count();
        let part = mesh.topology.only_groups(&a.groups).map_err(flag_error)?;
        flight.assumptions.push(format!(
            "Only the face groups {} were analysed ({} of the mesh's {all} faces; per-face output numbers the kept faces from 0, in the mesh's order).",
            a.groups.join(", "),
            part.face_count()
        ));
        mesh.with_topology(part)?
    };
    if a.units == UnitsArg::M {
        if let Some(note) = units_hint(mesh.positions(0)) {
            flight.assumptions.push(note);
        }
    }
    let options = SolveOptions {
        model: model.clone(),
        flight_velocity: flight.velocity,
        per_face: a.output.wants_per_face(),
    };
    if options.per_face {
        per_face_fits(mesh.topology.face_count(), mesh.frame_count())?;
    }
    let analysis =
        analyze(&mesh, &options).with_context(|| format!("analysing {}", a.mesh.display()))?;
    let info = RunInfo {
        source: a.mesh.display().to_string(),
        weight: flight.weight,
        dimensionless: flight.dimensionless,
        assumptions: flight.assumptions,
    };
    let printed = report(&analysis, &model, info, &mesh, None, &a.output, &progress);
    printed.map(|_| ())
}
