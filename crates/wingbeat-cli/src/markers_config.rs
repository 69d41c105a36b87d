//! `wingbeat markers --config FILE.toml`: the markers run's settings in a
//! file, so that a study can be rerun and shared. Options on the command
//! line win over the file.

use std::path::{Path, PathBuf};

use anyhow::Result;
use serde::Deserialize;
use wingbeat_formats::input_file;

use wingbeat::Units;

use wingbeat::motion_capture::{Gaps, MarkerPreset};

use crate::args::MarkersArgs;

/// The file's content; every key is optional.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct Config {
    file: Option<PathBuf>,
    preset: Option<String>,
    names: Option<Vec<String>>,
    panels: Option<String>,
    subdivide: Option<usize>,
    units: Option<String>,
    axes: Option<String>,
    mirror: Option<bool>,
    fps: Option<f64>,
    filter_hz: Option<f64>,
    max_gap: Option<usize>,
    gaps: Option<String>,
    wingbeats: Option<String>,
    tip: Option<String>,
    ik: Option<String>,
    noise_mm: Option<f64>,
    samples: Option<usize>,
    seed: Option<u64>,
    flight_velocity: Option<[f64; 3]>,
    mass_kg: Option<f64>,
}

fn bad(path: &Path, field: &str, value: &str, allowed: &str) -> anyhow::Error {
    anyhow::anyhow!(
        "{}: `{field}`: `{value}` is not one of {allowed}",
        path.display()
    )
}

/// Fills `a` from the config file where the command line left a setting at its default.
pub fn apply(a: &mut MarkersArgs) -> Result<()> {
    let Some(path) = a.config.clone() else {
        if a.file.is_none() {
            anyhow::bail!("give the marker file, or --config FILE.toml naming it");
        }
        return Ok(());
    };
    let text = input_file::read_text(&path, input_file::Kind::Markers)?;
    let c: Config =
        toml::from_str(&text).map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
    // The file's numbers are checked here, so that the error names the file
    // and the key rather than the option they stand in for.
    for (key, v) in [
        ("fps", c.fps),
        ("filter_hz", c.filter_hz),
        ("noise_mm", c.noise_mm),
        ("mass_kg", c.mass_kg),
    ] {
        if let Some(x) = v.filter(|x| !(x.is_finite() && *x > 0.0)) {
            anyhow::bail!(
                "{}: `{key}` must be a positive number, got {x:?}",
                path.display()
            );
        }
    }
    if let Some(v) = c
        .flight_velocity
        .filter(|v| !v.iter().all(|x| x.is_finite()))
    {
        anyhow::bail!(
            "{}: `flight_velocity` must be three finite numbers (m/s), got {v:?}",
            path.display()
        );
    }
    let base = path.parent().unwrap_or(Path::new("."));
    if a.file.is_none() {
        a.file = Some(base.join(c.file.ok_or_else(|| {
            anyhow::anyhow!(
                "{}: no `file` key, and no marker file on the command line",
                path.display()
            )
        })?));
    }
    if a.preset.is_none() {
        a.preset = match c.preset.as_deref() {
            None => None,
            Some("pigeon") => Some(MarkerPreset::Pigeon),
            Some(v) => return Err(bad(&path, "preset", v, "pigeon")),
        };
    }
    if a.names.is_empty() {
        a.names = c.names.unwrap_or_default();
    }
    a.panels = a.panels.take().or(c.panels);
    if a.subdivide == 1 {
        a.subdivide = c.subdivide.unwrap_or(1);
    }
    if a.units.is_none() {
        a.units = match c.units.as_deref() {
            None => None,
            Some("m") => Some(Units::M),
            Some("cm") => Some(Units::Cm),
            Some("mm") => Some(Units::Mm),
            Some(v) => return Err(bad(&path, "units", v, "m, cm, mm")),
        };
    }
    // The file's map applies only when the command line gives no axes.
    if a.axes.up.is_none() && a.axes.axes.is_none() {
        a.axes.axes = c.axes;
    }
    a.mirror |= c.mirror.unwrap_or(false);
    a.fps = a.fps.or(c.fps);
    a.filter_hz = a.filter_hz.or(c.filter_hz);
    a.max_gap = a.max_gap.or(c.max_gap);
    if a.gaps == Gaps::Drop {
        a.gaps = match c.gaps.as_deref() {
            None | Some("drop") => Gaps::Drop,
            Some("refuse") => Gaps::Refuse,
            Some(v) => return Err(bad(&path, "gaps", v, "drop, refuse")),
        };
    }
    if a.wingbeats == "auto" {
        if let Some(w) = c.wingbeats {
            a.wingbeats = w;
        }
    }
    a.tip = a.tip.take().or(c.tip);
    a.ik = a.ik.take().or(c.ik);
    a.noise_mm = a.noise_mm.or(c.noise_mm);
    if a.samples == 20 {
        a.samples = c.samples.unwrap_or(20);
    }
    if a.seed == 1 {
        a.seed = c.seed.unwrap_or(1);
    }
    if a.flight.flight_velocity.is_none() {
        a.flight.flight_velocity = c
            .flight_velocity
            .map(|v| format!("{},{},{}", v[0], v[1], v[2]));
    }
    a.flight.mass = a.flight.mass.or(c.mass_kg);
    Ok(())
}
