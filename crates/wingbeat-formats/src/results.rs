//! The files an analysis leaves behind:
//! - `summary.json`: totals, impulse, both wings, lift ratio, power, shares,
//!   dimensionless numbers, the model, assumptions and warnings;
//! - `forces.csv`: one row per frame, forces by term (N, one wing, x
//!   forward, y up, z side);
//! - `per_face.csv`: one row per face per frame (optional).

use std::fmt::Write as _;
use std::io::Write as _;
use std::path::Path;

use wingbeat_core::summary::Summary;
use wingbeat_core::{Analysis, Topology};

use crate::error::FormatError;

/// The header of `forces.csv`.
pub const FORCES_HEADER: &str = "frame,time_s,area_m2,mean_alpha_deg,mean_speed_m_s,lift_x,lift_y,lift_z,drag_x,drag_y,drag_z,added_mass_x,added_mass_y,added_mass_z,rotational_x,rotational_y,rotational_z,total_x,total_y,total_z,power_w,downstroke";

/// `forces.csv` text: one row per frame.
#[must_use]
pub fn forces_csv(a: &Analysis) -> String {
    let mut s = String::with_capacity(a.frames.len() * 300);
    s.push_str(FORCES_HEADER);
    s.push('\n');
    for f in &a.frames {
        let _ = write!(
            s,
            "{},{},{},{},{}",
            f.frame,
            f.time,
            f.area,
            f.mean_alpha.to_degrees(),
            f.mean_speed
        );
        let t = &f.forces;
        for v in [t.lift, t.drag, t.added_mass, t.rotational, t.total()] {
            let _ = write!(s, ",{},{},{}", v.x, v.y, v.z);
        }
        let _ = writeln!(s, ",{},{}", f.power, u8::from(f.downstroke));
    }
    s
}

/// The header of `per_face.csv`.
pub const PER_FACE_HEADER: &str = "frame,face,group,counted,area_m2,alpha_deg,speed_m_s,lift_x,lift_y,lift_z,drag_x,drag_y,drag_z,added_mass_x,added_mass_y,added_mass_z,rotational_x,rotational_y,rotational_z";

/// Writes `per_face.csv` (one row per face per frame) if the analysis kept
/// per-face fields; returns whether it wrote.
pub fn write_per_face_csv(
    a: &Analysis,
    topology: &Topology,
    path: &Path,
) -> Result<bool, FormatError> {
    let Some(pf) = &a.per_face else {
        return Ok(false);
    };
    let file = std::fs::File::create(path).map_err(|e| FormatError::io(path, e))?;
    let mut w = std::io::BufWriter::new(file);
    let groups = topology.groups();
    let mut line = String::new();
    writeln!(w, "{PER_FACE_HEADER}").map_err(|e| FormatError::io(path, e))?;
    for k in 0..pf.frames {
        for f in 0..pf.faces {
            let i = pf.index(k, f);
            line.clear();
            let _ = write!(
                line,
                "{k},{f},{},{},{},{},{}",
                groups[topology.group_of(f)].name.replace(',', ";"),
                u8::from(pf.counted[i]),
                pf.area[i],
                pf.alpha[i].to_degrees(),
                pf.speed[i]
            );
            let t = &pf.forces[i];
            for v in [t.lift, t.drag, t.added_mass, t.rotational] {
                let _ = write!(line, ",{},{},{}", v.x, v.y, v.z);
            }
            line.push('\n');
            w.write_all(line.as_bytes())
                .map_err(|e| FormatError::io(path, e))?;
        }
    }
    w.flush().map_err(|e| FormatError::io(path, e))?;
    Ok(true)
}

/// Per-face output format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum PerFaceFormat {
    /// `per_face.csv`, one row per face per frame.
    #[default]
    Csv,
    /// `per_face.npz`, NumPy arrays (see [`crate::npz`]).
    Npz,
    /// No per-face file, even when the analysis kept the fields.
    Nothing,
}

/// Writes `summary.json`, `forces.csv` and (if kept) `per_face.csv` into `dir`.
pub fn write_results(
    dir: &Path,
    a: &Analysis,
    summary: &Summary,
    topology: &Topology,
) -> Result<Vec<std::path::PathBuf>, FormatError> {
    write_results_as(dir, a, summary, topology, PerFaceFormat::Csv)
}

/// Writes `summary.json`, `forces.csv` and (if kept) the per-face file in `format`.
pub fn write_results_as(
    dir: &Path,
    a: &Analysis,
    summary: &Summary,
    topology: &Topology,
    format: PerFaceFormat,
) -> Result<Vec<std::path::PathBuf>, FormatError> {
    std::fs::create_dir_all(dir).map_err(|e| FormatError::io(dir, e))?;
    let mut written = Vec::new();
    let p = dir.join("summary.json");
    std::fs::write(&p, summary.to_json() + "\n").map_err(|e| FormatError::io(&p, e))?;
    written.push(p);
    let p = dir.join("forces.csv");
    std::fs::write(&p, forces_csv(a)).map_err(|e| FormatError::io(&p, e))?;
    written.push(p);
    let wrote = match format {
        PerFaceFormat::Csv => {
            let p = dir.join("per_face.csv");
            write_per_face_csv(a, topology, &p)?.then_some(p)
        }
        PerFaceFormat::Npz => {
            let p = dir.join("per_face.npz");
            crate::npz::write_per_face_npz(a, &p)?.then_some(p)
        }
        PerFaceFormat::Nothing => None,
    };
    written.extend(wrote);
    Ok(written)
}
