//! Drawing figures with plotters, to SVG text and PNG bytes. The font
//! (DejaVu Sans, `assets/`) is compiled in, so PNGs render on a machine
//! without system fonts.

use std::sync::Once;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use wingbeat_core::summary::without_negative_zero;

use crate::figure::{Figure, Kind, Stroke};

/// An axis label as the plotting crate prints it, except that a tick a
/// rounding error from zero reads `0.0`, not `-0.0`.
fn tick(v: &f64) -> String {
    use plotters::coord::ranged1d::ValueFormatter;
    without_negative_zero(plotters::coord::types::RangedCoordf64::format(v))
}

/// A bar's value as printed at its end: three significant figures at most,
/// without trailing zeros (the thesis's 0.76 is not printed as 0.760), and
/// `0` for a value that rounds to zero (never `-0.00`).
fn bar_value(v: f64) -> String {
    let digits = if v == 0.0 || !v.is_finite() {
        0
    } else {
        (2 - v.abs().log10().floor() as i64).clamp(0, 6) as usize
    };
    let s = format!("{v:.digits$}");
    without_negative_zero(if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    })
}

static FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");
static REGISTER: Once = Once::new();

/// Width and height of a plot (pixels).
pub const SIZE: (u32, u32) = (900, 520);

pub(crate) fn register_font() {
    REGISTER.call_once(|| {
        // The font is ours and valid; registering it cannot fail.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
        let _ = plotters::style::register_font("sans-serif", FontStyle::Bold, FONT);
    });
}

/// Colours of successive series (colour-blind-safe, after Okabe & Ito).
pub const PALETTE: [RGBColor; 8] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
    RGBColor(120, 120, 120),
    RGBColor(0, 0, 0),
];

/// Fill of the downstroke bands.
const BAND: RGBColor = RGBColor(228, 228, 228);

type DrawResult = Result<(), String>;

fn err<E: std::fmt::Debug>(e: E) -> String {
    format!("{e:?}")
}

fn draw<DB: DrawingBackend>(fig: &Figure, root: DrawingArea<DB, Shift>) -> DrawResult {
    root.fill(&WHITE).map_err(err)?;
    let (y0, y1) = fig.y_range();
    let mut chart = match &fig.kind {
        Kind::Lines => lines(fig, &root, y0, y1, false)?,
        Kind::Points => lines(fig, &root, y0, y1, true)?,
        Kind::Bars { categories } => bars(fig, categories, &root, y0, y1)?,
        Kind::Heatmap(h) => {
            heatmap(fig, h, &root)?;
            root.present().map_err(err)?;
            return Ok(());
        }
    };
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(180, 180, 180))
        .label_font(("sans-serif", 15))
        .position(SeriesLabelPosition::UpperRight)
        .draw()
        .map_err(err)?;
    root.present().map_err(err)?;
    Ok(())
}

/// A chart with both axes in f64.
type Chart<'a, DB> = ChartContext<
    'a,
    DB,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

/// A chart over `x` and `y` with the figure's title, axis labels and
/// ticks, and a light grid when `grid`.
fn framed<'a, DB: DrawingBackend>(
    fig: &Figure,
    area: &'a DrawingArea<DB, Shift>,
    x: (f64, f64),
    y: (f64, f64),
    grid: bool,
) -> Result<Chart<'a, DB>, String> {
    let mut chart = ChartBuilder::on(area)
        .caption(&fig.title, ("sans-serif", 22))
        .margin(14)
        .x_label_area_size(48)
        .y_label_area_size(80)
        .build_cartesian_2d(x.0..x.1, y.0..y.1)
        .map_err(err)?;
    let mut mesh = chart.configure_mesh();
    mesh.x_desc(&fig.x_label)
        .y_desc(&fig.y_label)
        .x_label_formatter(&tick)
        .y_label_formatter(&tick)
        .label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 17));
    if grid {
        mesh.light_line_style(RGBColor(240, 240, 240));
    } else {
        mesh.disable_mesh();
    }
    mesh.draw().map_err(err)?;
    Ok(chart)
}

/// A line figure: its axes, downstroke bands, zero line and series.
fn lines<'a, DB: DrawingBackend>(
    fig: &Figure,
    root: &'a DrawingArea<DB, Shift>,
    y0: f64,
    y1: f64,
    points: bool,
) -> Result<Chart<'a, DB>, String> {
    let (x0, x1) = fig.x_range();
    // Points at the very edge would be cut in half.
    let (x0, x1) = if points {
        let pad = 0.03 * (x1 - x0);
        (x0 - pad, x1 + pad)
    } else {
        (x0, x1)
    };
    let mut chart = framed(fig, root, (x0, x1), (y0, y1), true)?;
    for (i, &(a, b)) in fig.bands.iter().enumerate() {
        let drawn = chart
            .draw_series(std::iter::once(Rectangle::new(
                [(a, y0), (b, y1)],
                BAND.filled(),
            )))
            .map_err(err)?;
        // One legend entry for all the bands.
        if i == 0 {
            drawn
                .label("downstroke")
                .legend(|(x, y)| Rectangle::new([(x, y - 6), (x + 18, y + 6)], BAND.filled()));
        }
    }
    // The zero line, where the axis shows zero (a point far off the
    // chart would overflow the plotting crate's integer pixels).
    if (y0..=y1).contains(&0.0) {
        chart
            .draw_series(LineSeries::new(
                vec![(x0, 0.0), (x1, 0.0)],
                RGBColor(150, 150, 150).stroke_width(1),
            ))
            .map_err(err)?;
    }
    for (i, s) in fig.series.iter().enumerate() {
        let color = PALETTE[i % PALETTE.len()];
        let width = if s.stroke == Stroke::Bold { 3 } else { 2 };
        let style = color.stroke_width(width);
        if points {
            chart
                .draw_series(
                    s.points
                        .iter()
                        .map(|&p| Circle::new(p, 3, color.mix(0.75).filled())),
                )
                .map_err(err)?
                .label(&s.name)
                .legend(move |(x, y)| Circle::new((x + 9, y), 4, color.filled()));
            continue;
        }
        let anno = match s.stroke {
            Stroke::Dashed => chart
                .draw_series(DashedLineSeries::new(
                    s.points.iter().copied(),
                    10,
                    6,
                    style,
                ))
                .map_err(err)?,
            _ => chart
                .draw_series(LineSeries::new(s.points.iter().copied(), style))
                .map_err(err)?,
        };
        anno.label(&s.name).legend(move |(x, y)| {
            PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(width))
        });
    }
    Ok(chart)
}

/// A heat map: coloured cells over the two axes (viridis, grey where a
/// case has no value) and a colour bar with the value's scale.
fn heatmap<DB: DrawingBackend>(
    fig: &Figure,
    h: &crate::figure::Heatmap,
    root: &DrawingArea<DB, Shift>,
) -> DrawResult {
    use plotters::style::colors::colormaps::{ColorMap, ViridisRGB};
    let (x0, x1) = fig.x_range();
    let (y0, y1) = fig.y_range();
    let (z0, z1) = h.z_range().unwrap_or((0.0, 1.0));
    let span = if z1 > z0 { z1 - z0 } else { 1.0 };
    let (left, right) = root.split_horizontally(SIZE.0 - 130);
    let mut chart = framed(fig, &left, (x0, x1), (y0, y1), false)?;
    let xs = crate::figure::cell_bounds(&h.x);
    let ys = crate::figure::cell_bounds(&h.y);
    let colour = |z: Option<f64>| match z {
        Some(z) => ViridisRGB.get_color_normalized(z, z0, z0 + span),
        None => RGBColor(200, 200, 200),
    };
    let cells = xs.iter().enumerate().flat_map(|(i, &(a, b))| {
        ys.iter()
            .enumerate()
            .map(move |(j, &(c, d))| (i, j, a, b, c, d))
    });
    chart
        .draw_series(cells.map(|(i, j, a, b, c, d)| {
            Rectangle::new([(a, c), (b, d)], colour(h.z[i * h.y.len() + j]).filled())
        }))
        .map_err(err)?;
    let mut bar = ChartBuilder::on(&right)
        .margin_top(50)
        .margin_bottom(62)
        .margin_right(10)
        .y_label_area_size(70)
        .build_cartesian_2d(0.0..1.0, z0..z0 + span)
        .map_err(err)?;
    bar.configure_mesh()
        .disable_x_axis()
        .disable_mesh()
        .y_desc(&h.z_label)
        .y_label_formatter(&tick)
        .label_style(("sans-serif", 13))
        .axis_desc_style(("sans-serif", 15))
        .draw()
        .map_err(err)?;
    let steps = 100;
    bar.draw_series((0..steps).map(|k| {
        let lo = z0 + span * k as f64 / steps as f64;
        let hi = z0 + span * (k + 1) as f64 / steps as f64;
        Rectangle::new(
            [(0.0, lo), (1.0, hi)],
            colour(Some(0.5 * (lo + hi))).filled(),
        )
    }))
    .map_err(err)?;
    Ok(())
}

/// A bar figure: one group of bars per category, each bar's value at its end.
fn bars<'a, DB: DrawingBackend>(
    fig: &Figure,
    categories: &[String],
    root: &'a DrawingArea<DB, Shift>,
    y0: f64,
    y1: f64,
) -> Result<Chart<'a, DB>, String> {
    let n = categories.len() as f64;
    let mut chart = ChartBuilder::on(root)
        .caption(&fig.title, ("sans-serif", 22))
        .margin(14)
        .x_label_area_size(48)
        .y_label_area_size(80)
        .build_cartesian_2d(-0.5..n - 0.5, y0..y1)
        .map_err(err)?;
    let cats = categories.to_vec();
    chart
        .configure_mesh()
        .x_desc(&fig.x_label)
        .y_desc(&fig.y_label)
        .y_label_formatter(&tick)
        .x_labels(categories.len())
        .x_label_formatter(&move |x| {
            let i = x.round();
            if (x - i).abs() < 1e-6 && i >= 0.0 && (i as usize) < cats.len() {
                cats[i as usize].clone()
            } else {
                String::new()
            }
        })
        .label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 17))
        .light_line_style(RGBColor(240, 240, 240))
        .disable_x_mesh()
        .draw()
        .map_err(err)?;
    let m = fig.series.len().max(1) as f64;
    let width = 0.7 / m;
    for (j, s) in fig.series.iter().enumerate() {
        let color = PALETTE[j % PALETTE.len()];
        let bars = s.points.iter().map(|&(i, v)| {
            let left = i - 0.35 + j as f64 * width;
            Rectangle::new([(left, 0.0), (left + width * 0.92, v)], color.filled())
        });
        chart
            .draw_series(bars)
            .map_err(err)?
            .label(&s.name)
            .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 18, y + 6)], color.filled()));
        // Each bar's value at its end: above a bar that rises, below
        // one that falls.
        let values = s.points.iter().map(|&(i, v)| {
            let centre = i - 0.35 + (j as f64 + 0.46) * width;
            let (vpos, dy) = if v < 0.0 {
                (VPos::Top, 3)
            } else {
                (VPos::Bottom, -3)
            };
            let style = ("sans-serif", 13)
                .into_font()
                .color(&RGBColor(60, 60, 60))
                .pos(Pos::new(HPos::Center, vpos));
            EmptyElement::at((centre, v)) + Text::new(bar_value(v), (0, dy), style)
        });
        chart.draw_series(values).map_err(err)?;
    }
    Ok(chart)
}

/// The figure as SVG text.
pub fn svg(fig: &Figure) -> Result<String, String> {
    register_font();
    let mut s = String::new();
    {
        let root = SVGBackend::with_string(&mut s, SIZE).into_drawing_area();
        draw(fig, root)?;
    }
    Ok(s)
}

/// An RGB pixel buffer as PNG bytes.
pub(crate) fn png_bytes(buf: Vec<u8>, (w, h): (u32, u32)) -> Result<Vec<u8>, String> {
    let img = image::RgbImage::from_raw(w, h, buf).ok_or("pixel buffer of the wrong size")?;
    let mut out = std::io::Cursor::new(Vec::new());
    img.write_to(&mut out, image::ImageFormat::Png)
        .map_err(err)?;
    Ok(out.into_inner())
}

/// The figure as PNG bytes.
pub fn png(fig: &Figure) -> Result<Vec<u8>, String> {
    register_font();
    let mut buf = vec![0u8; (SIZE.0 * SIZE.1 * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, SIZE).into_drawing_area();
        draw(fig, root)?;
    }
    png_bytes(buf, SIZE)
}

#[cfg(test)]
mod tests {
    #[test]
    fn a_tick_a_rounding_error_below_zero_reads_zero() {
        assert_eq!(super::tick(&-1e-17), "0.0");
        assert_eq!(super::tick(&-0.0), "0.0");
        assert_eq!(super::tick(&-0.1), "-0.1");
        assert_eq!(super::tick(&0.25), "0.25");
        assert_eq!(super::tick(&-20.0), "-20.0");
    }

    #[test]
    fn a_bar_value_has_three_significant_figures() {
        assert_eq!(super::bar_value(69.27), "69.3");
        assert_eq!(super::bar_value(0.5834), "0.583");
        assert_eq!(super::bar_value(-2.5), "-2.5");
        assert_eq!(super::bar_value(0.76), "0.76");
        assert_eq!(super::bar_value(1.0), "1");
        assert_eq!(super::bar_value(250.0), "250");
        assert_eq!(super::bar_value(-0.1017), "-0.102");
        assert_eq!(super::bar_value(1234.5), "1234");
        assert_eq!(super::bar_value(-1e-17), "0");
        assert_eq!(super::bar_value(-0.0), "0");
        assert_eq!(super::bar_value(0.0), "0");
    }
}
