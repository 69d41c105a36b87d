//! The short table printed on the terminal.

use std::fmt::Write as _;
use std::path::PathBuf;

use wingbeat_core::summary::Summary;

fn sci(x: f64) -> String {
    format!("{x:>11.3e}")
}

/// The summary as a few lines of text.
pub fn render(s: &Summary, written: &[PathBuf]) -> String {
    let mut o = String::new();
    let v = s.flight_velocity_m_s;
    let _ = writeln!(
        o,
        "{}: {} frames x {} faces, T = {:.1} ms ({}), flight velocity ({:.2}, {:.2}, {:.2}) m/s",
        s.source,
        s.frames,
        s.faces,
        s.period_s * 1e3,
        if s.periodic { "periodic" } else { "open clip" },
        v[0],
        v[1],
        v[2]
    );
    let _ = writeln!(o, "model: {}", s.model.describe());
    let _ = writeln!(o, "\nimpulse of one wing (N s; x forward, y up, z side)");
    let _ = writeln!(
        o,
        "{:<12}{:>11}{:>11}{:>11}   share of I_y",
        "term", "I_x", "I_y", "I_z"
    );
    let t = &s.terms;
    for (name, r) in [
        ("lift", &t.lift),
        ("drag", &t.drag),
        ("added mass", &t.added_mass),
        ("rotational", &t.rotational),
    ] {
        let i = r.impulse_one_wing_n_s;
        let share = r
            .vertical_share
            .map_or("-".to_string(), wingbeat_core::summary::percent);
        let _ = writeln!(
            o,
            "{name:<12}{}{}{}   {share:>10}",
            sci(i[0]),
            sci(i[1]),
            sci(i[2])
        );
    }
    let i = s.impulse_one_wing_n_s;
    let _ = writeln!(o, "{:<12}{}{}{}", "total", sci(i[0]), sci(i[1]), sci(i[2]));
    let b = s.impulse_both_wings_n_s;
    let f = s.mean_force_both_wings_n;
    let _ = writeln!(
        o,
        "\nboth wings: impulse ({:.3e}, {:.3e}, {:.1}) N s, mean force ({:.3e}, {:.3e}, {:.1}) N",
        b[0], b[1], b[2], f[0], f[1], f[2]
    );
    match (s.mass_kg, s.required_impulse_n_s, s.lift_ratio) {
        (Some(m), Some(req), Some(r)) => {
            let _ = writeln!(
                o,
                "weight: m = {m} kg, required impulse m g T = {req:.4e} N s, lift ratio 2 I_y / I* = {r:.3}"
            );
        }
        _ => {
            let _ = writeln!(o, "no mass given (--mass KG): lift ratio not computed");
        }
    }
    let _ = writeln!(
        o,
        "mean aerodynamic power: {:.4} W one wing, {:.4} W both wings",
        s.mean_power_w, s.mean_power_both_wings_w
    );
    if let Some(d) = &s.dimensionless {
        let _ = writeln!(o, "dimensionless: {}", d.describe());
    }
    for a in &s.assumptions {
        let _ = writeln!(o, "assumed: {a}");
    }
    for w in &s.warnings {
        let _ = writeln!(o, "warning: {w}");
    }
    if !written.is_empty() {
        let names: Vec<String> = written.iter().map(|p| p.display().to_string()).collect();
        let _ = writeln!(o, "wrote {}", names.join(", "));
    }
    o
}
