//! `wingbeat markers`: marker trajectories to forces.

use std::path::Path;

use anyhow::{bail, Context, Result};
use glam::DVec3;
use serde_json::json;
use wingbeat_bird::markers::MARKER_NAMES;
use wingbeat_bird::Scenario;
use wingbeat_core::{analyze, analyze_with, AnimatedMesh, SolveOptions, Weight};
use wingbeat_formats::markers::{is_c3d, read, MarkerFormat};
use wingbeat_formats::results::RunInfo;
use wingbeat_mocap::pipeline::{self, Cleaning, GapPolicy, Selection};
use wingbeat_mocap::wingbeats::Wingbeat;
use wingbeat_mocap::{ik, noise, panels, AxisMap, MarkerSet};

use wingbeat::options::{option_error, positive};
use wingbeat::Units;

use crate::analyze::{write_report, write_summary};
use crate::args::{GapPolicyArg, MarkerFormatArg, MarkerPresetArg, MarkersArgs};

/// The pigeon trial's layout and the assumptions it needs (its README: mm;
/// x to the right, y forward, z up; no speed or mass in the file).
const PIGEON_PANELS: &str = "Right_Shoulder_Start,Right_Shoulder_Trailing_Edge,Right_Wrist_Trailing_Edge,Right_Wrist_Leading_Edge;Right_Wrist_Leading_Edge,Right_Wrist_Trailing_Edge,Right_Tip";
/// Assumed flight speed of the pigeon (m/s).
pub const PIGEON_SPEED: f64 = 6.0;
/// Assumed mass of the pigeon (kg).
pub const PIGEON_MASS: f64 = 0.45;

/// The checked settings of a markers run.
struct Settings {
    panels: Vec<Vec<String>>,
    scale: f64,
    axes: AxisMap,
    filter_hz: Option<f64>,
    max_gap: usize,
    tip: Option<String>,
    velocity: DVec3,
    weight: Option<Weight>,
    assumptions: Vec<String>,
}

fn settings(a: &MarkersArgs) -> Result<Settings> {
    let pigeon = a.preset == Some(MarkerPresetArg::Pigeon);
    let mut assumptions = Vec::new();
    let panels_spec = match (&a.panels, pigeon) {
        (Some(p), _) => p.clone(),
        (None, true) => PIGEON_PANELS.to_string(),
        (None, false) => {
            bail!("--panels: give the wing's panels as marker names, e.g. \"A,B,C,D;B,E,C\"")
        }
    };
    let units = a.units.unwrap_or(if pigeon { Units::Mm } else { Units::M });
    let axes = AxisMap::parse(
        a.axes
            .as_deref()
            .unwrap_or(if pigeon { "y,z,x" } else { "x,y,z" }),
    )
    .map_err(option_error)?;
    let mut fl = a.flight.clone();
    if pigeon {
        if fl.flight_velocity.is_none() {
            fl.flight_velocity = Some(format!("{PIGEON_SPEED},0,0"));
            assumptions.push(format!(
                "Flight velocity ({PIGEON_SPEED}, 0, 0) m/s is ASSUMED: the pigeon file does not give the flight speed; a pigeon flying a short corridor goes at roughly 5 to 9 m/s. Set --flight-velocity to change it."
            ));
        }
        if fl.mass.is_none() {
            fl.mass = Some(PIGEON_MASS);
            assumptions.push(format!(
                "Mass {PIGEON_MASS} kg is ASSUMED: the file does not give it; feral and homing pigeons weigh about 0.35 to 0.55 kg. Set --mass to change it."
            ));
        }
        assumptions.push("Units (mm) and axes (x right, y forward, z up) of the pigeon file are inferred from its data, as its README explains; the source does not state them.".into());
    }
    let f = fl.flight(None)?;
    assumptions.extend(f.assumptions.iter().cloned());
    if let Some(hz) = a.filter_hz {
        positive(hz, "--filter-hz", "Hz")?;
    }
    if let Some(f) = a.fps {
        positive(f, "--fps", "frames per second")?;
    }
    Ok(Settings {
        panels: panels::parse(&panels_spec)?,
        scale: units.scale(),
        axes,
        filter_hz: a.filter_hz.or(if pigeon { Some(20.0) } else { None }),
        max_gap: a.max_gap.unwrap_or(10),
        tip: a.tip.clone().or(if pigeon {
            Some("Right_Tip".into())
        } else {
            None
        }),
        velocity: f.velocity,
        weight: f.weight,
        assumptions,
    })
}

fn file_name(a: &MarkersArgs) -> String {
    a.file
        .as_deref()
        .map(|p| p.display().to_string())
        .unwrap_or_default()
}

fn load(a: &MarkersArgs, st: &Settings) -> Result<MarkerSet> {
    let format = match a.format {
        MarkerFormatArg::Auto => None,
        MarkerFormatArg::Csv => Some(MarkerFormat::Csv),
        MarkerFormatArg::Dltdv => Some(MarkerFormat::Dltdv),
        MarkerFormatArg::C3d => Some(MarkerFormat::C3d),
    };
    let file = a
        .file
        .as_deref()
        .expect("markers_config::apply sets the file");
    // C3D files are read in a process of their own (see reader_process).
    let raw = if is_c3d(file, format) {
        crate::reader_process::read_c3d(file)?
    } else {
        read(file, format, &a.names, a.fps)?
    };
    let set = raw.to_analysis(st.scale, st.axes);
    Ok(if a.mirror { set.mirrored() } else { set })
}

/// The markers the run needs, by index.
fn needed(set: &MarkerSet, st: &Settings, ik_names: &[String]) -> Result<Vec<usize>> {
    let mut v = Vec::new();
    for name in st
        .panels
        .iter()
        .flatten()
        .chain(ik_names)
        .chain(st.tip.iter())
    {
        let i = set.index(name)?;
        if !v.contains(&i) {
            v.push(i);
        }
    }
    Ok(v)
}

fn cleaning(a: &MarkersArgs, st: &Settings) -> Cleaning {
    Cleaning {
        max_gap: st.max_gap,
        filter_hz: st.filter_hz,
        policy: match a.gaps {
            GapPolicyArg::Drop => GapPolicy::Drop,
            GapPolicyArg::Refuse => GapPolicy::Refuse,
        },
    }
}

/// The blackbird scaled to the markers: lengths by `scale`, then the
/// humerus and ulna from the markers where both ends are mapped.
fn fitted_bird(set: &MarkerSet, map: &ik::MarkerMap) -> Result<(Scenario, f64)> {
    let mut s = Scenario::blackbird();
    let get = |name: &str| {
        map.iter()
            .find(|(m, _)| MARKER_NAMES[*m] == name)
            .map(|&(_, d)| d)
    };
    let median = |a: usize, b: usize| -> Option<f64> {
        let mut d: Vec<f64> = (0..set.frames())
            .filter_map(|k| Some((set.get(k, a)? - set.get(k, b)?).length()))
            .collect();
        d.sort_by(f64::total_cmp);
        (!d.is_empty()).then(|| d[d.len() / 2])
    };
    let wing = s.wing(&[])?;
    let reach = wing
        .extended()
        .iter()
        .map(|p| (*p - wing.model.shoulder).length())
        .fold(0.0, f64::max);
    let scale = match (get("shoulder"), get("wingtip")) {
        (Some(sh), Some(tip)) => {
            let mut d: Vec<f64> = (0..set.frames())
                .filter_map(|k| Some((set.get(k, tip)? - set.get(k, sh)?).length()))
                .collect();
            d.sort_by(f64::total_cmp);
            d.get(d.len() * 95 / 100).copied().unwrap_or(reach) / reach
        }
        _ => 1.0,
    };
    let b = &mut s.bird;
    b.bones.humerus_m *= scale;
    b.bones.ulna_m *= scale;
    b.bones.manus_m *= scale;
    b.shoulder_offset_m *= scale;
    let arm = &mut b.arm;
    for v in [
        &mut arm.leading_edge_shoulder_m,
        &mut arm.leading_edge_wrist_m,
        &mut arm.trailing_edge_shoulder_m,
        &mut arm.trailing_edge_elbow_m,
        &mut arm.trailing_edge_wrist_m,
        &mut arm.layer_m,
    ] {
        *v *= scale;
    }
    for f in &mut b.feathers {
        f.shape.length_m *= scale;
        f.shape.width_m *= scale;
        f.layer_m *= scale;
    }
    if let (Some(sh), Some(el), Some(wr)) = (get("shoulder"), get("elbow"), get("wrist")) {
        if let (Some(h), Some(u)) = (median(sh, el), median(el, wr)) {
            b.bones.humerus_m = h;
            b.bones.ulna_m = u;
        }
    }
    s.name = "blackbird rig scaled to the markers".into();
    Ok((s, scale))
}

fn angle_curve(name: &str, v: &[f64]) -> Result<wingbeat_bird::curves::Curve> {
    let n = v.len();
    let keys: Vec<(f64, f64)> = v
        .iter()
        .enumerate()
        .map(|(k, &a)| (k as f64 / n as f64, a))
        .collect();
    Ok(wingbeat_bird::curves::Curve::new(name, &keys)?)
}

pub fn run(mut a: MarkersArgs) -> Result<()> {
    crate::markers_config::apply(&mut a)?;
    let st = settings(&a)?;
    let model = a.model.force_model()?;
    let raw = load(&a, &st)?;
    let ik_names: Vec<String> =
        a.ik.as_deref()
            .map(|s| {
                s.split(',')
                    .filter_map(|p| p.split_once('=').map(|(_, d)| d.trim().to_string()))
                    .collect()
            })
            .unwrap_or_default();
    let used = needed(&raw, &st, &ik_names)?;
    let tip = match &st.tip {
        Some(t) => raw.index(t)?,
        None => pipeline::default_tip(&raw, &st.panels)?,
    };
    let cleaning = cleaning(&a, &st);
    let prepared = pipeline::prepare(&raw, &used, tip, cleaning, Selection::parse(&a.wingbeats)?)
        .map_err(|e| anyhow::anyhow!("{}: {e}", file_name(&a)))?;
    let pipeline::Prepared {
        set,
        gaps,
        kept,
        dropped,
    } = prepared;
    let out = &a.output;
    let progress = crate::progress::Progress::new(kept.len() as u64, out.quiet || out.json);
    let source = file_name(&a);
    let options = SolveOptions {
        model: model.clone(),
        flight_velocity: st.velocity,
        per_face: out.wants_per_face(),
    };
    let ik_map =
        a.ik.as_deref()
            .map(|s| ik::parse_map(s, &set))
            .transpose()?;
    let bird = ik_map.as_ref().map(|m| fitted_bird(&set, m)).transpose()?;
    let mut records = Vec::new();
    for (i, b) in kept.iter().enumerate() {
        progress.step(format!("wingbeat {} of {}", i + 1, kept.len()));
        let slice = set.slice(b.start, b.end);
        let (mesh, turned) =
            pipeline::wingbeat_mesh(&set, b, &st.panels, a.subdivide, !a.no_orient)?;
        let analysis = analyze(&mesh, &options).with_context(|| format!("wingbeat {}", i + 1))?;
        let dir = out.out.join(format!("wingbeat_{:02}", i + 1));
        let mut assumptions = st.assumptions.clone();
        if !turned.is_empty() {
            assumptions.push(format!(
                "panels {} were turned over so that their normals point dorsally (--no-orient keeps the winding as given)",
                turned.iter().map(|t| (t + 1).to_string()).collect::<Vec<_>>().join(", ")
            ));
        }
        let info = RunInfo {
            source: format!("{source}, frames {}..{} (marker panels)", b.start, b.end),
            weight: st.weight,
            dimensionless: Default::default(),
            assumptions: assumptions.clone(),
        };
        let (summary, _) = write_summary(&dir, &analysis, &model, info, (&mesh).into(), out)?;
        if !out.no_plots {
            let plots = wingbeat_report::analysis_plots(
                &analysis,
                (&mesh).into(),
                st.weight,
                None,
                st.velocity,
            )
            .map_err(|e| anyhow::anyhow!("drawing the plots: {e}"))?;
            write_report(
                &dir,
                &format!("{source}, wingbeat {}", i + 1),
                Some(&summary),
                None,
                &plots,
            )?;
        }
        let mut rec = json!({
            "wingbeat": i + 1,
            "frames": [b.start, b.end],
            "period_s": b.frames() as f64 * set.dt,
            "frequency_hz": 1.0 / (b.frames() as f64 * set.dt),
            "impulse_y_one_wing_n_s": analysis.total_impulse().y,
            "mean_force_y_one_wing_n": analysis.mean_force().total().y,
            "lift_ratio": st.weight.map(|w| analysis.lift_ratio(w)),
            "folder": dir.display().to_string(),
        });
        if let (Some(map), Some((scenario, scale))) = (&ik_map, &bird) {
            let wing = scenario.wing(&[])?;
            let fit = ik::fit(&wing, &slice, map)?;
            let col = |f: fn(&wingbeat_bird::rig::JointAngles) -> f64| {
                fit.angles.iter().map(f).collect::<Vec<f64>>()
            };
            let mut wb = wing.wingbeat.clone();
            wb.frames = b.frames();
            wb.period_s = b.frames() as f64 * set.dt;
            wb.shoulder_elevation =
                angle_curve("ik.shoulder_elevation", &col(|a| a.shoulder_elevation))?;
            wb.shoulder_protraction =
                angle_curve("ik.shoulder_protraction", &col(|a| a.shoulder_protraction))?;
            wb.shoulder_pronation =
                angle_curve("ik.shoulder_pronation", &col(|a| a.shoulder_pronation))?;
            wb.elbow = angle_curve("ik.elbow", &col(|a| a.elbow))?;
            wb.wrist_extension = angle_curve("ik.wrist_extension", &col(|a| a.wrist_extension))?;
            wb.wrist_elevation = angle_curve("ik.wrist_elevation", &col(|a| a.wrist_elevation))?;
            wb.wrist_pronation = angle_curve("ik.wrist_pronation", &col(|a| a.wrist_pronation))?;
            let driven = wingbeat_bird::BirdWing::new(wing.model.clone(), wb)?;
            let fine: AnimatedMesh = driven.to_mesh()?;
            let mask = wingbeat_bird::occlusion::mask(
                &fine.topology,
                &fine,
                scenario.occlusion.distance_m * scale,
            );
            let fa = analyze_with(&fine.topology, &fine, fine.timing, &options, Some(&mask))?;
            let fdir = dir.join("feathered");
            let mut fassume = assumptions.clone();
            let worst = fit.residual_rms_m.iter().map(|x| x.1).fold(0.0, f64::max);
            let reach = scenario
                .wing(&[])?
                .extended()
                .iter()
                .map(|p| (*p - wing.model.shoulder).length())
                .fold(0.0, f64::max);
            if worst > 0.1 * reach {
                fassume.push(format!(
                    "POOR FIT: the rig misses a marker by {:.0} mm RMS ({:.0} % of the wing's length); the reconstructed wing's proportions do not match these markers, so treat the feathered result with caution",
                    worst * 1e3,
                    100.0 * worst / reach
                ));
            }
            fassume.push(format!(
                "The feathered wing is wingbeat's built-in blackbird reconstruction scaled by {scale:.3} to the markers' shoulder-to-tip distance, with humerus and ulna lengths from the markers where both ends are mapped, driven by joint angles fitted to the markers."
            ));
            let finfo = RunInfo {
                source: format!(
                    "{source}, frames {}..{} (feathered wing by inverse kinematics)",
                    b.start, b.end
                ),
                weight: st.weight,
                dimensionless: Default::default(),
                assumptions: fassume,
            };
            let (fsummary, _) = write_summary(&fdir, &fa, &model, finfo, (&fine).into(), out)?;
            if !out.no_plots {
                let plots = wingbeat_report::analysis_plots(
                    &fa,
                    (&fine).into(),
                    st.weight,
                    Some(&mask),
                    st.velocity,
                )
                .map_err(|e| anyhow::anyhow!("drawing the plots: {e}"))?;
                write_report(
                    &fdir,
                    &format!("{source}, wingbeat {} (feathered)", i + 1),
                    Some(&fsummary),
                    None,
                    &plots,
                )?;
            }
            let ikrec = json!({
                "bird_scale": scale,
                "bones_m": [scenario.bird.bones.humerus_m, scenario.bird.bones.ulna_m, scenario.bird.bones.manus_m],
                "residual_rms_m": fit.residual_rms_m.iter().map(|(n, r)| json!({"marker": n, "rms_m": r})).collect::<Vec<_>>(),
                "frame_rms_m": fit.frame_rms_m,
                "angles_deg": fit.angles.iter().map(|x| ik::degrees(x).to_vec()).collect::<Vec<_>>(),
                "angle_order": ["shoulder_elevation", "shoulder_protraction", "shoulder_pronation", "elbow", "wrist_extension", "wrist_elevation", "wrist_pronation"],
            });
            std::fs::write(
                fdir.join("ik.json"),
                serde_json::to_string_pretty(&ikrec)? + "\n",
            )?;
            rec["feathered"] = json!({
                "impulse_y_one_wing_n_s": fa.total_impulse().y,
                "lift_ratio": st.weight.map(|w| fa.lift_ratio(w)),
                "worst_marker_rms_m": worst,
                "poor_fit": worst > 0.1 * reach,
            });
        }
        records.push(rec);
        progress.done_step();
    }
    progress.finish();
    let uncertainty = match a.noise_mm {
        Some(mm) => Some(uncertainty(&a, &st, &raw, &used, &kept, &options, mm)?),
        None => None,
    };
    let filled: Vec<_> = gaps
        .iter()
        .filter(|g| g.filled)
        .map(|g| json!({"marker": g.marker, "start": g.start, "frames": g.len}))
        .collect();
    let unfilled: Vec<_> = gaps
        .iter()
        .filter(|g| !g.filled)
        .map(|g| json!({"marker": g.marker, "start": g.start, "frames": g.len}))
        .collect();
    let periods: Vec<f64> = kept.iter().map(|b| b.frames() as f64 * set.dt).collect();
    let (mean_t, sd_t) = noise::mean_sd(&periods);
    let summary = json!({
        "file": source,
        "frames": raw.frames(),
        "frame_rate_hz": 1.0 / raw.dt,
        "markers_used": used.iter().map(|&m| set.names[m].clone()).collect::<Vec<_>>(),
        "cleaning": {
            "max_gap_frames": st.max_gap,
            "gaps_filled": filled,
            "gaps_left": unfilled,
            "lowpass_hz": st.filter_hz,
            "filter": st.filter_hz.map(|_| "2nd-order Butterworth, forward and backward (zero phase, 4th order overall), cutoff corrected for the two passes"),
        },
        "wingbeats": records,
        "wingbeats_left_out": dropped.iter().map(|(b, m, k)| json!({"frames": [b.start, b.end], "missing_marker": m, "at_frame": k})).collect::<Vec<_>>(),
        "period_s": {"mean": mean_t, "sd": sd_t},
        "frequency_hz": if mean_t > 0.0 { 1.0 / mean_t } else { 0.0 },
        "assumptions": st.assumptions,
        "uncertainty": uncertainty,
    });
    std::fs::create_dir_all(&out.out)?;
    let path = out.out.join("markers_summary.json");
    std::fs::write(&path, serde_json::to_string_pretty(&summary)? + "\n")
        .with_context(|| format!("writing {}", path.display()))?;
    if out.json {
        println!("{}", serde_json::to_string_pretty(&summary)?);
    } else if !out.quiet {
        print_table(&summary, &path);
    }
    Ok(())
}

#[allow(clippy::too_many_arguments)]
fn uncertainty(
    a: &MarkersArgs,
    st: &Settings,
    raw: &MarkerSet,
    used: &[usize],
    kept: &[Wingbeat],
    options: &SolveOptions,
    mm: f64,
) -> Result<serde_json::Value> {
    if !(mm.is_finite() && mm > 0.0) || a.samples < 2 {
        bail!("--noise-mm must be positive and --samples at least 2");
    }
    let mut iy = Vec::new();
    let mut ratio = Vec::new();
    for s in 0..a.samples {
        let noisy = noise::perturbed(raw, mm * 1e-3, a.seed.wrapping_add(s as u64));
        let (set, _) = pipeline::clean(&noisy, used, cleaning(a, st));
        let mut total = 0.0;
        let mut r = 0.0;
        for b in kept {
            let (mesh, _) =
                pipeline::wingbeat_mesh(&set, b, &st.panels, a.subdivide, !a.no_orient)?;
            let an = analyze(&mesh, options)?;
            total += an.total_impulse().y;
            r += st.weight.map_or(0.0, |w| an.lift_ratio(w));
        }
        iy.push(total / kept.len() as f64);
        ratio.push(r / kept.len() as f64);
    }
    let (mi, si) = noise::mean_sd(&iy);
    let (mr, sr) = noise::mean_sd(&ratio);
    Ok(json!({
        "noise_mm": mm,
        "samples": a.samples,
        "seed": a.seed,
        "impulse_y_one_wing_n_s": {"mean": mi, "sd": si},
        "lift_ratio": st.weight.map(|_| json!({"mean": mr, "sd": sr})),
        "what": "Gaussian noise added to every tracked marker coordinate, then the same cleaning and the same wingbeats; means over the wingbeats of each sample",
    }))
}

fn print_table(s: &serde_json::Value, path: &Path) {
    println!(
        "{}: {} frames at {} Hz",
        s["file"].as_str().unwrap_or(""),
        s["frames"],
        s["frame_rate_hz"]
    );
    println!(
        "cleaning: {} gaps filled, {} left; low-pass {}",
        s["cleaning"]["gaps_filled"].as_array().map_or(0, Vec::len),
        s["cleaning"]["gaps_left"].as_array().map_or(0, Vec::len),
        s["cleaning"]["lowpass_hz"]
            .as_f64()
            .map_or("off".to_string(), |h| format!("{h} Hz (zero phase)"))
    );
    println!("\nwingbeat  frames      period (ms)  I_y one wing (N s)  mean F_y (N)  lift ratio");
    for w in s["wingbeats"].as_array().into_iter().flatten() {
        println!(
            "{:>8}  {:>4}..{:<4}  {:>11.1}  {:>18.3e}  {:>12.3}  {}",
            w["wingbeat"],
            w["frames"][0],
            w["frames"][1],
            w["period_s"].as_f64().unwrap_or(0.0) * 1e3,
            w["impulse_y_one_wing_n_s"].as_f64().unwrap_or(0.0),
            w["mean_force_y_one_wing_n"].as_f64().unwrap_or(0.0),
            w["lift_ratio"]
                .as_f64()
                .map_or("-".into(), |r| format!("{r:.3}"))
        );
        if let Some(f) = w.get("feathered") {
            println!(
                "          feathered (IK): I_y {:.3e} N s, lift ratio {}, worst marker residual {:.1} mm{}",
                f["impulse_y_one_wing_n_s"].as_f64().unwrap_or(0.0),
                f["lift_ratio"].as_f64().map_or("-".into(), |r| format!("{r:.3}")),
                f["worst_marker_rms_m"].as_f64().unwrap_or(0.0) * 1e3,
                if f["poor_fit"].as_bool() == Some(true) { "  POOR FIT: see feathered/summary.json" } else { "" }
            );
        }
    }
    for d in s["wingbeats_left_out"].as_array().into_iter().flatten() {
        println!(
            "left out: frames {}..{} (marker {} missing at frame {})",
            d["frames"][0], d["frames"][1], d["missing_marker"], d["at_frame"]
        );
    }
    println!(
        "wingbeat frequency: {:.2} Hz",
        s["frequency_hz"].as_f64().unwrap_or(0.0)
    );
    if let Some(u) = s.get("uncertainty").filter(|u| !u.is_null()) {
        println!(
            "uncertainty ({} mm noise, {} samples, seed {}): I_y {:.3e} ± {:.1e} N s{}",
            u["noise_mm"],
            u["samples"],
            u["seed"],
            u["impulse_y_one_wing_n_s"]["mean"].as_f64().unwrap_or(0.0),
            u["impulse_y_one_wing_n_s"]["sd"].as_f64().unwrap_or(0.0),
            u["lift_ratio"]
                .get("mean")
                .map_or(String::new(), |m| format!(
                    ", lift ratio {:.3} ± {:.3}",
                    m.as_f64().unwrap_or(0.0),
                    u["lift_ratio"]["sd"].as_f64().unwrap_or(0.0)
                ))
        );
    }
    for a in s["assumptions"].as_array().into_iter().flatten() {
        println!("assumed: {}", a.as_str().unwrap_or(""));
    }
    println!("wrote {} and a folder per wingbeat", path.display());
}
