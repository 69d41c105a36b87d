//! The record of a study (`study.json`, `study.md`): each case's impulse,
//! mean force, lift ratio and shares beside the thesis's own figures, and
//! the notes that say what to keep in mind comparing them. Text only; the
//! formats crate writes the files.

use std::fmt::Write as _;

use serde::Serialize;
use wingbeat_core::summary::percent;

use crate::study::weight;
use crate::{Case, CaseResult, Scenario};

/// One case in `study.json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CaseRecord {
    /// Folder name.
    pub key: &'static str,
    /// Title.
    pub title: &'static str,
    /// Faces in the mesh.
    pub faces: usize,
    /// Vertical impulse of one wing (N s).
    pub impulse_y_one_wing_n_s: f64,
    /// Mean vertical force of one wing (N).
    pub mean_force_y_one_wing_n: f64,
    /// Lift ratio `2 I_y / (m g T)`.
    pub lift_ratio: f64,
    /// Shares of the vertical impulse: lift, drag, added mass, rotational.
    pub vertical_shares: Option<[f64; 4]>,
    /// Mean counted area (m^2).
    pub mean_counted_area_m2: f64,
    /// The thesis's figures for its blackbird.
    pub thesis: ThesisRecord,
}

impl CaseRecord {
    /// The study table's cells for this case: title, I_y, thesis I_y, mean
    /// F_y, thesis mean F_y, lift ratio, thesis lift ratio, and the four
    /// terms' shares of the vertical impulse.
    #[must_use]
    pub fn cells(&self) -> [String; 11] {
        let sh = self.vertical_shares.map_or(
            ["—".to_string(), "—".into(), "—".into(), "—".into()],
            |s| s.map(percent),
        );
        let [l, d, a, r] = sh;
        [
            self.title.to_string(),
            format!("{:.3e}", self.impulse_y_one_wing_n_s),
            opt(self.thesis.impulse_y_one_wing_n_s, |x| format!("{x:.3e}")),
            format!("{:.3}", self.mean_force_y_one_wing_n),
            opt(self.thesis.mean_force_y_one_wing_n, |x| format!("{x:.3}")),
            format!("{:.2}", self.lift_ratio),
            format!("{:.2}", self.thesis.lift_ratio),
            l,
            d,
            a,
            r,
        ]
    }
}

/// The thesis's figures for a case.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ThesisRecord {
    /// Vertical impulse of one wing (N s), if reported.
    pub impulse_y_one_wing_n_s: Option<f64>,
    /// Mean vertical force of one wing (N), if reported.
    pub mean_force_y_one_wing_n: Option<f64>,
    /// Lift ratio `2 I_y / (m g T)` (dimensionless).
    pub lift_ratio: f64,
}

/// `study.json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StudyRecord {
    /// Scenario name.
    pub scenario: String,
    /// Scenario description.
    pub description: String,
    /// Body mass (kg).
    pub mass_kg: f64,
    /// Where the mass comes from.
    pub mass_source: String,
    /// Flight velocity (m/s).
    pub flight_velocity_m_s: [f64; 3],
    /// Period (s).
    pub period_s: f64,
    /// `m g T` (N s).
    pub required_impulse_n_s: f64,
    /// The cases.
    pub cases: Vec<CaseRecord>,
    /// What to keep in mind when comparing with the thesis.
    pub notes: Vec<String>,
}

/// The notes every study carries.
#[must_use]
pub fn notes(s: &Scenario) -> Vec<String> {
    let mut n = vec![
        "The thesis column is Kaplan's result for a scanned Red-winged blackbird driven by Holt's motion capture (Tables 6.1, 6.3; Eqs. 6.1-6.4). That bird and those data are not available: our bird is a reconstruction from the published dimensions and the joint-angle curves the thesis describes, so the numbers are expected to differ, and the wingbeat was not tuned to match them.".to_string(),
        format!("Mass: {} kg ({}).", s.bird.mass_kg, s.bird.mass_source),
        "The thesis's required impulse 0.0356 N s implies g = 9.98 m/s^2; we use the scenario's g (9.81 by default), which gives 0.0350 N s for 43 g over 83 ms.".to_string(),
    ];
    if s.name != "blackbird" {
        n.insert(0, format!("This scenario ({}) is not the built-in blackbird; the thesis column still shows the blackbird's figures, for orientation only.", s.name));
    }
    n
}

/// The study record from the analysed cases.
#[must_use]
pub fn record(s: &Scenario, results: &[CaseResult]) -> StudyRecord {
    let w = weight(s);
    let cases = results
        .iter()
        .map(|r| {
            let a = &r.analysis;
            let t = r.case.thesis();
            CaseRecord {
                key: r.case.key(),
                title: r.case.title(),
                faces: a.faces,
                impulse_y_one_wing_n_s: a.total_impulse().y,
                mean_force_y_one_wing_n: a.mean_force().total().y,
                lift_ratio: a.lift_ratio(w),
                vertical_shares: a.vertical_shares(),
                mean_counted_area_m2: a.frames.iter().map(|f| f.area).sum::<f64>()
                    / a.frames.len() as f64,
                thesis: ThesisRecord {
                    impulse_y_one_wing_n_s: t.impulse_y_n_s,
                    mean_force_y_one_wing_n: t.mean_force_y_n,
                    lift_ratio: t.lift_ratio,
                },
            }
        })
        .collect();
    StudyRecord {
        scenario: s.name.clone(),
        description: s.description.clone(),
        mass_kg: s.bird.mass_kg,
        mass_source: s.bird.mass_source.clone(),
        flight_velocity_m_s: s.flight.velocity_m_s,
        period_s: s.wingbeat.period_s,
        required_impulse_n_s: w.mass * w.g * s.wingbeat.period_s,
        cases,
        notes: notes(s),
    }
}

fn opt(x: Option<f64>, f: impl Fn(f64) -> String) -> String {
    x.map_or("—".into(), f)
}

/// `study.md`: the table a reader compares with the thesis.
#[must_use]
pub fn markdown(r: &StudyRecord) -> String {
    let mut o = String::new();
    let _ = writeln!(o, "# wingbeat study: {}\n\n{}\n", r.scenario, r.description);
    let _ = writeln!(
        o,
        "Flight velocity ({}, {}, {}) m/s, period {:.1} ms, mass {} kg, required impulse m g T = {:.4} N s (one wing carries half).\n",
        r.flight_velocity_m_s[0],
        r.flight_velocity_m_s[1],
        r.flight_velocity_m_s[2],
        r.period_s * 1e3,
        r.mass_kg,
        r.required_impulse_n_s
    );
    let _ = writeln!(o, "| case | I_y one wing (N s) | thesis | mean F_y one wing (N) | thesis | lift ratio | thesis | lift | drag | added mass | rotational |");
    let _ = writeln!(
        o,
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"
    );
    for c in &r.cases {
        let _ = writeln!(o, "| {} |", c.cells().join(" | "));
    }
    let _ = writeln!(o, "\nShares are of the vertical impulse of the case (thesis, coarse mesh: lift and drag about 90 %, unsteady terms about 10 %).\n");
    for c in &r.cases {
        let d = c.lift_ratio / c.thesis.lift_ratio - 1.0;
        if d.abs() > 0.05 {
            let _ = writeln!(
                o,
                "- {}: our lift ratio {:.2} differs from the thesis's {:.2} by {:+.0} %.",
                c.title,
                c.lift_ratio,
                c.thesis.lift_ratio,
                d * 100.0
            );
        }
    }
    let _ = writeln!(o);
    for n in &r.notes {
        let _ = writeln!(o, "- {n}");
    }
    o
}

/// The case list of a run: the four cases, or none when the study is off.
#[must_use]
pub fn cases(s: &Scenario) -> Vec<Case> {
    if s.study.enabled {
        Case::ALL.to_vec()
    } else {
        Vec::new()
    }
}

#[cfg(test)]
mod tests {
    use super::percent;

    #[test]
    fn a_share_that_rounds_to_zero_reads_zero() {
        assert_eq!(percent(-0.0003), "0.0 %");
        assert_eq!(percent(-0.0), "0.0 %");
        assert_eq!(percent(-0.003), "-0.3 %");
        assert_eq!(percent(0.8249), "82.5 %");
        assert_eq!(percent(-0.2), "-20.0 %");
    }
}
