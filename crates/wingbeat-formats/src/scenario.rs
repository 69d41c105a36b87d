//! Scenario files of either kind, with the files they name: a bird
//! (`[bird]`, `[wingbeat]`) or a wing driven by angles (`[wing]`,
//! `[motion]`). Paths inside a scenario are relative to it.

use std::path::Path;

use wingbeat_bird::{Loaded, Scenario};
use wingbeat_core::planform::{OutlineStation, Planform};
use wingbeat_wing::{Angle, AngleSpec, PlanformKind, WingLoaded, WingScenario};

use crate::columns::numeric_columns;
use crate::error::FormatError;

/// A scenario of either kind and what its files hold.
#[derive(Debug, Clone)]
pub enum AnyScenario {
    /// The digital bird.
    Bird(Box<Scenario>, Loaded),
    /// A wing driven by stroke, deviation and pitch angles.
    Wing(Box<WingScenario>, WingLoaded),
}

/// Reads a scenario, telling the kinds apart by their sections: `[wing]`
/// or `[motion]` make an angle-driven wing, anything else a bird.
pub fn read_any(path: &Path) -> Result<AnyScenario, FormatError> {
    let text = crate::input_file::read_text(path, crate::input_file::Kind::Scenario)?;
    let table: toml::Table = toml::from_str(&text)
        .map_err(|e| FormatError::content(path, format!("not valid TOML: {e}")))?;
    if table.contains_key("wing") || table.contains_key("motion") {
        let (s, l) = wing_from_text(&text, path)?;
        Ok(AnyScenario::Wing(Box::new(s), l))
    } else {
        let (s, l) = crate::study::read_scenario(path)?;
        Ok(AnyScenario::Bird(Box::new(s), l))
    }
}

/// Reads an angle-driven wing scenario and the files it names.
pub fn read_wing_scenario(path: &Path) -> Result<(WingScenario, WingLoaded), FormatError> {
    let text = crate::input_file::read_text(path, crate::input_file::Kind::Scenario)?;
    wing_from_text(&text, path)
}

fn wing_from_text(text: &str, path: &Path) -> Result<(WingScenario, WingLoaded), FormatError> {
    let s = WingScenario::from_toml(text).map_err(|e| FormatError::content(path, e.to_string()))?;
    let loaded = load_wing_references(&s, path.parent().unwrap_or(Path::new(".")))?;
    // The series' own checks (phases, finite values) name the field and file.
    s.wing(&loaded)
        .map_err(|e| FormatError::content(path, e.to_string()))?;
    Ok((s, loaded))
}

/// Loads the outline, the angle time series and the coefficient table a
/// wing scenario names, relative to `base`.
pub fn load_wing_references(s: &WingScenario, base: &Path) -> Result<WingLoaded, FormatError> {
    let mut loaded = WingLoaded::default();
    if let (PlanformKind::Outline, Some(rel)) = (s.wing.planform, &s.wing.outline) {
        loaded.outline = Some(read_outline(&base.join(rel))?);
    }
    for (i, a) in Angle::ALL.into_iter().enumerate() {
        if let AngleSpec::Csv { file, column } = s.motion.spec(a) {
            let p = base.join(file);
            loaded.series[i] = Some(read_angle_series(&p, column)?);
        }
    }
    loaded.table = crate::coefficients::scenario_table(&s.model.coefficients, base)?;
    Ok(loaded)
}

/// Reads a planform outline: a CSV with columns `r_m`, `leading_edge_m`,
/// `trailing_edge_m` (m; r from the hinge, x forward of the pitch axis),
/// one row per station from root to tip.
pub fn read_outline(path: &Path) -> Result<Vec<OutlineStation>, FormatError> {
    let text = crate::input_file::read_text(path, crate::input_file::Kind::Scenario)?;
    parse_outline(&text, path)
}

/// Parses an outline's CSV text; `path` names it in errors.
pub fn parse_outline(text: &str, path: &Path) -> Result<Vec<OutlineStation>, FormatError> {
    let c = numeric_columns(text, path, &["r_m", "leading_edge_m", "trailing_edge_m"])?;
    let st: Vec<OutlineStation> = (0..c[0].len())
        .map(|i| OutlineStation {
            r: c[0][i],
            leading_edge: c[1][i],
            trailing_edge: c[2][i],
        })
        .collect();
    Planform::outline(st.clone()).map_err(|e| FormatError::core(path, e))?;
    Ok(st)
}

/// Reads one angle's time series: columns `time_s` and `column` (degrees).
pub fn read_angle_series(path: &Path, column: &str) -> Result<Vec<(f64, f64)>, FormatError> {
    let text = crate::input_file::read_text(path, crate::input_file::Kind::Scenario)?;
    let c = numeric_columns(&text, path, &["time_s", column])?;
    Ok(c[0].iter().copied().zip(c[1].iter().copied()).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn outlines_parse_and_bad_ones_name_file_line_and_column() {
        let p = Path::new("wing.csv");
        let st = parse_outline(
            "# a triangle\nr_m,leading_edge_m,trailing_edge_m\n0,0.01,-0.02\n0.09,0,0\n",
            p,
        )
        .unwrap();
        assert_eq!(st.len(), 2);
        assert_eq!(st[1].r, 0.09);
        let e = parse_outline("r_m,leading_edge_m\n0,1\n", p)
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("wing.csv:1:") && e.contains("trailing_edge_m"),
            "{e}"
        );
        let e = parse_outline(
            "r_m,leading_edge_m,trailing_edge_m\n0,0.01,-0.02\n0.1,x,0\n",
            p,
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.starts_with("wing.csv:3:") && e.contains("leading_edge_m"),
            "{e}"
        );
        let e = parse_outline(
            "r_m,leading_edge_m,trailing_edge_m\n0.1,0.01,-0.02\n0.05,0.01,0\n",
            p,
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("station 2"), "{e}");
    }
}
