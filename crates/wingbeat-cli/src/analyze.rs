//! `wingbeat analyze`: flags checked into a configuration, then run.

use std::path::Path;

use anyhow::{bail, Context, Result};
use glam::DVec3;
use wingbeat_core::{
    analyze_with, Air, Analysis, AnimatedMesh, CoefficientModel, DimensionlessInputs, ElementRule,
    FitCoefficients, ForceModel, MeshFrames, Preset, SolveOptions, Terms, Weight,
};
use wingbeat_formats::results::{RunInfo, Summary};

use crate::args::{AnalyzeArgs, ElementArg, FlightArgs, ModelArg, ModelArgs, OutputArgs, UnitsArg};
use crate::input::Stream;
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

/// The mesh an analysis was of: its frames, and the mesh itself when it is
/// held in memory (not when a point cache was read frame by frame), which
/// `--export-mesh` and `--export-glb` need.
#[derive(Clone, Copy)]
pub struct AnalysedMesh<'a> {
    pub frames: MeshFrames<'a>,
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

/// Writes the files and prints the summary as the output flags ask.
pub fn report(
    analysis: &Analysis,
    model: &ForceModel,
    info: RunInfo,
    mesh: AnalysedMesh<'_>,
    mask: Option<&wingbeat_core::FaceMask>,
    out: &OutputArgs,
    progress: &crate::progress::Progress,
) -> Result<Summary> {
    let weight = info.weight;
    let (summary, mut written) = write_summary(&out.out, analysis, model, info, mesh, out)?;
    if !out.no_plots {
        let plots = wingbeat_report::analysis_plots(
            analysis,
            mesh.frames,
            weight,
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
    mesh: AnalysedMesh<'_>,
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
        mesh.frames.topology,
        out.per_face_format(),
    )?;
    let held = || {
        mesh.held.context(
            "--export-mesh and --export-glb need every frame in memory, and this mesh was read frame by frame (--stream)",
        )
    };
    if out.export_mesh {
        let mesh = held()?;
        let files =
            wingbeat_formats::sequence::write_obj_sequence(mesh, &dir.join("mesh"), "wing")?;
        written.push(dir.join("mesh"));
        debug_assert_eq!(files.len(), mesh.frame_count());
    }
    if out.export_glb {
        let mesh = held()?;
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

pub fn run(a: AnalyzeArgs) -> Result<()> {
    let model = force_model(&a.model)?;
    let mut flight = flight(&a.flight, None)?;
    let progress = crate::progress::Progress::new(3, a.output.quiet || a.output.json);
    progress.step("reading frames");
    let periodic = !a.clip;
    let holds = a.output.export_mesh || a.output.export_glb || a.output.wants_per_face();
    if a.stream && holds {
        bail!("--stream reads the frames as the solver needs them; --export-mesh, --export-glb and --per-face need every frame in memory");
    }
    let stream = if a.stream {
        Stream::Always
    } else if holds {
        Stream::Never
    } else {
        Stream::Large
    };
    let input =
        crate::input::read_input(&a.mesh, &a.input, periodic, stream, &mut flight.assumptions)?;
    let frames = input.frames();
    if a.input.units == UnitsArg::M {
        if let Some(note) = units_hint(&frames.positions(0)) {
            flight.assumptions.push(note);
        }
    }
    let options = SolveOptions {
        model: model.clone(),
        flight_velocity: flight.velocity,
        per_face: a.output.wants_per_face(),
    };
    if options.per_face {
        per_face_fits(frames.topology.face_count(), frames.frame_count())?;
    }
    let solved = analyze_with(
        frames.topology,
        frames.source,
        frames.timing,
        &options,
        None,
    );
    if let Some(failure) = input.take_failure() {
        return Err(anyhow::anyhow!(failure));
    }
    let analysis = solved.with_context(|| format!("analysing {}", a.mesh.display()))?;
    let info = RunInfo {
        source: a.mesh.display().to_string(),
        weight: flight.weight,
        dimensionless: flight.dimensionless,
        assumptions: flight.assumptions,
    };
    let printed = report(
        &analysis,
        &model,
        info,
        input.analysed(),
        None,
        &a.output,
        &progress,
    );
    printed.map(|_| ())
}
