//! A sweep's figures: how each output responds to the axes (lines over
//! one axis, heat maps over two, the mean over the other axes for more,
//! points for sampled plans) and the first-order sensitivity indices.

use crate::figure::{Figure, Heatmap, Kind, Series, Stroke};
use crate::Plot;

/// An axis of the sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepAxis {
    /// The field, as the sweep file names it (the column's header).
    pub name: String,
    /// The axis label, with the unit.
    pub label: String,
    /// The value of every case, in case order.
    pub values: Vec<f64>,
    /// A grid axis's own values, in order.
    pub levels: Option<Vec<f64>>,
}

/// An output of the sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepOutput {
    /// Column name (`lift_ratio`).
    pub name: String,
    /// Axis label with unit.
    pub label: String,
    /// Every case's value (`None` where the case failed).
    pub values: Vec<Option<f64>>,
}

/// What the figures are drawn from.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepData {
    /// The axes; for a grid, the first varies slowest.
    pub axes: Vec<SweepAxis>,
    /// The outputs; the first is the one drawn against every axis.
    pub outputs: Vec<SweepOutput>,
    /// For sampled plans: each output's first-order index on each axis.
    pub sensitivity: Option<Vec<Vec<Option<f64>>>>,
}

fn figure(
    key: String,
    title: String,
    x: &str,
    y: &str,
    series: Vec<Series>,
    kind: Kind,
    caption: String,
) -> Figure {
    Figure {
        key,
        title,
        x_label: x.to_string(),
        y_label: y.to_string(),
        series,
        bands: Vec::new(),
        kind,
        caption,
    }
}

/// `out` against `axis`: one series of `points`.
fn against(o: &SweepOutput, a: &SweepAxis, series: Series, kind: Kind, caption: String) -> Figure {
    figure(
        format!("sweep_{}_by_{}", o.name, key(&a.name)),
        format!("{} against {}", o.name, a.name),
        &a.label,
        &o.label,
        vec![series],
        kind,
        caption,
    )
}

/// The mean of `out` at each of `axis`'s levels, over the other axes.
fn main_effect(axis: &SweepAxis, levels: &[f64], out: &SweepOutput) -> Vec<(f64, f64)> {
    levels
        .iter()
        .filter_map(|&l| {
            let v: Vec<f64> = axis
                .values
                .iter()
                .zip(&out.values)
                .filter(|(x, _)| **x == l)
                .filter_map(|(_, y)| *y)
                .collect();
            (!v.is_empty()).then(|| (l, v.iter().sum::<f64>() / v.len() as f64))
        })
        .collect()
}

fn grid_figures(d: &SweepData, figs: &mut Vec<Figure>) {
    let levels: Vec<&[f64]> = d
        .axes
        .iter()
        .map(|a| a.levels.as_deref().unwrap_or(&[]))
        .collect();
    if d.axes.len() == 2 && levels.iter().all(|l| l.len() > 1) {
        for o in &d.outputs {
            figs.push(figure(
                format!("sweep_{}", o.name),
                format!("{} over {} and {}", o.name, d.axes[0].name, d.axes[1].name),
                &d.axes[0].label,
                &d.axes[1].label,
                Vec::new(),
                Kind::Heatmap(Heatmap {
                    x: levels[0].to_vec(),
                    y: levels[1].to_vec(),
                    z: o.values.clone(),
                    z_label: o.label.clone(),
                }),
                format!(
                    "{} at every point of the grid (grey: the case failed).",
                    o.label
                ),
            ));
        }
        return;
    }
    for (a, lv) in d.axes.iter().zip(&levels) {
        if lv.len() < 2 {
            continue;
        }
        // More cases than levels with one axis: replicates of each point.
        let others = d.axes.len() > 1 || a.values.len() > lv.len();
        let outputs = if others {
            &d.outputs[..1]
        } else {
            &d.outputs[..]
        };
        for o in outputs {
            let series = Series {
                name: if others {
                    "mean over the other cases".into()
                } else {
                    o.name.clone()
                },
                points: main_effect(a, lv, o),
                stroke: Stroke::Bold,
            };
            let caption = if others {
                format!(
                    "{} at each value of {}, averaged over the cases with that value (the other axes' values and any replicates).",
                    o.label, a.name
                )
            } else {
                format!("{} at each value of {}.", o.label, a.name)
            };
            figs.push(against(o, a, series, Kind::Lines, caption));
        }
    }
}

fn sampled_figures(d: &SweepData, figs: &mut Vec<Figure>) {
    let o = &d.outputs[0];
    for a in &d.axes {
        let series = Series {
            name: "cases".into(),
            points: a
                .values
                .iter()
                .zip(&o.values)
                .filter_map(|(&x, y)| y.map(|y| (x, y)))
                .collect(),
            stroke: Stroke::Normal,
        };
        let caption = format!(
            "Every case's {} against its {}; the other axes vary too.",
            o.name, a.name
        );
        figs.push(against(o, a, series, Kind::Points, caption));
    }
    if let Some(s) = &d.sensitivity {
        let series = d
            .outputs
            .iter()
            .zip(s)
            .map(|(o, per_axis)| Series {
                name: o.name.clone(),
                points: per_axis
                    .iter()
                    .enumerate()
                    .filter_map(|(i, v)| v.map(|v| (i as f64, v)))
                    .collect(),
                stroke: Stroke::Normal,
            })
            .collect();
        figs.push(figure(
            "sweep_sensitivity".into(),
            "First-order sensitivity indices".into(),
            "axis",
            "S_i (share of the output's variance)",
            series,
            Kind::Bars {
                categories: d.axes.iter().map(|a| a.name.clone()).collect(),
            },
            "The share of each output's variance that each axis explains on its own (first-order index, estimated from the cases by the correlation ratio over equal-count bins of the axis); what the indices leave of 1 comes from interactions between axes.".into(),
        ));
    }
}

/// A file-stem-safe form of a field path.
fn key(field: &str) -> String {
    let mut k = String::new();
    for c in field.chars() {
        let c = if c.is_ascii_alphanumeric() { c } else { '_' };
        if !(c == '_' && (k.is_empty() || k.ends_with('_'))) {
            k.push(c);
        }
    }
    k.trim_end_matches('_').to_string()
}

/// The figures of a sweep.
#[must_use]
pub fn sweep_figures(d: &SweepData) -> Vec<Figure> {
    let mut figs = Vec::new();
    if d.outputs.is_empty() {
        return figs;
    }
    if d.axes.iter().all(|a| a.levels.is_some()) {
        grid_figures(d, &mut figs);
    } else {
        sampled_figures(d, &mut figs);
    }
    figs
}

/// The figures of a sweep, drawn.
pub fn sweep_plots(d: &SweepData) -> Result<Vec<Plot>, String> {
    sweep_figures(d).into_iter().map(crate::draw).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn axis(name: &str, values: Vec<f64>, levels: Option<Vec<f64>>) -> SweepAxis {
        SweepAxis {
            name: name.into(),
            label: name.into(),
            values,
            levels,
        }
    }

    #[test]
    fn file_names_of_fields_are_plain() {
        assert_eq!(key("bird.feathers[*].length_m"), "bird_feathers_length_m");
        assert_eq!(key("flight.velocity_m_s[0]"), "flight_velocity_m_s_0");
    }

    #[test]
    fn one_grid_axis_gives_a_line_per_output_and_two_a_heat_map() {
        let out = |v: Vec<f64>| SweepOutput {
            name: "lift_ratio".into(),
            label: "lift ratio".into(),
            values: v.into_iter().map(Some).collect(),
        };
        let d = SweepData {
            axes: vec![axis("a", vec![1.0, 2.0, 3.0], Some(vec![1.0, 2.0, 3.0]))],
            outputs: vec![out(vec![0.5, 0.7, 0.6])],
            sensitivity: None,
        };
        let f = sweep_figures(&d);
        assert_eq!(f.len(), 1);
        assert_eq!(f[0].series[0].points, [(1.0, 0.5), (2.0, 0.7), (3.0, 0.6)]);
        let d = SweepData {
            axes: vec![
                axis("a", vec![1.0, 1.0, 2.0, 2.0], Some(vec![1.0, 2.0])),
                axis("b", vec![5.0, 6.0, 5.0, 6.0], Some(vec![5.0, 6.0])),
            ],
            outputs: vec![out(vec![1.0, 2.0, 3.0, 4.0])],
            sensitivity: None,
        };
        let f = sweep_figures(&d);
        let Kind::Heatmap(h) = &f[0].kind else {
            panic!("{:?}", f[0].kind)
        };
        assert_eq!(h.z_range(), Some((1.0, 4.0)));
        assert!(crate::render::png(&f[0]).is_ok());
    }

    #[test]
    fn three_grid_axes_give_each_axis_its_mean_response() {
        let mut values = [Vec::new(), Vec::new(), Vec::new()];
        let mut y = Vec::new();
        for a in [0.0, 1.0] {
            for b in [0.0, 1.0] {
                for c in [0.0, 1.0, 2.0] {
                    values[0].push(a);
                    values[1].push(b);
                    values[2].push(c);
                    y.push(Some(10.0 * a + b + 0.1 * c));
                }
            }
        }
        let [va, vb, vc] = values;
        let d = SweepData {
            axes: vec![
                axis("a", va, Some(vec![0.0, 1.0])),
                axis("b", vb, Some(vec![0.0, 1.0])),
                axis("c", vc, Some(vec![0.0, 1.0, 2.0])),
            ],
            outputs: vec![SweepOutput {
                name: "y".into(),
                label: "y".into(),
                values: y,
            }],
            sensitivity: None,
        };
        let f = sweep_figures(&d);
        assert_eq!(f.len(), 3);
        let a = &f[0].series[0].points;
        assert!(
            (a[0].1 - 0.6).abs() < 1e-12 && (a[1].1 - 10.6).abs() < 1e-12,
            "{a:?}"
        );
        let c = &f[2].series[0].points;
        assert!((c[2].1 - c[0].1 - 0.2).abs() < 1e-12);
    }
}
