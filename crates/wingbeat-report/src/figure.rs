//! A plot as data: what is drawn, built from typed results and nothing
//! else, so that tests can check a figure's content against the CSV files.

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Stroke {
    /// An ordinary line.
    #[default]
    Normal,
    /// A thick line (the vertical force in the thesis's figures).
    Bold,
    /// A dashed line (a reference, such as the weight to carry).
    Dashed,
}

/// One named series of `(x, y)` points.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend entry.
    pub name: String,
    /// Points in the figure's units.
    pub points: Vec<(f64, f64)>,
    /// Stroke.
    pub stroke: Stroke,
}

/// What kind of chart.
#[derive(Debug, Clone, PartialEq)]
pub enum Kind {
    /// Lines over a continuous x axis (time in ms).
    Lines,
    /// Grouped bars: one group per category, one bar per series; a series'
    /// point `(i, v)` is the bar of category `i`.
    Bars {
        /// Category names along the x axis.
        categories: Vec<String>,
    },
    /// Points, unjoined (a sampled sweep's cases against one axis).
    Points,
    /// A value over a grid of two axes, as coloured cells (the series are
    /// not used).
    Heatmap(Heatmap),
}

/// A heat map's data.
#[derive(Debug, Clone, PartialEq)]
pub struct Heatmap {
    /// The x values (increasing or not; each a column of cells).
    pub x: Vec<f64>,
    /// The y values (each a row of cells).
    pub y: Vec<f64>,
    /// The value of cell `(i, j)` at `i * y.len() + j`; `None` draws it grey.
    pub z: Vec<Option<f64>>,
    /// What the colour shows, with its unit.
    pub z_label: String,
}

impl Heatmap {
    /// The smallest and largest value, or `None` if there is none.
    #[must_use]
    pub fn z_range(&self) -> Option<(f64, f64)> {
        let mut it = self.z.iter().flatten().copied();
        let first = it.next()?;
        Some(it.fold((first, first), |(lo, hi), z| (lo.min(z), hi.max(z))))
    }
}

/// A figure.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// File stem (`vertical_force_by_term` for `plots/vertical_force_by_term.svg`).
    pub key: String,
    /// Title, naming the thesis figure it follows.
    pub title: String,
    /// X axis label with unit.
    pub x_label: String,
    /// Y axis label with unit.
    pub y_label: String,
    /// The series.
    pub series: Vec<Series>,
    /// Shaded x ranges (the downstroke), in x units.
    pub bands: Vec<(f64, f64)>,
    /// Chart kind.
    pub kind: Kind,
    /// A sentence under the figure in the report.
    pub caption: String,
}

impl Figure {
    /// The smallest and largest y over all series (and 0 for bars).
    #[must_use]
    pub fn y_range(&self) -> (f64, f64) {
        if let Kind::Heatmap(h) = &self.kind {
            return cell_edges(&h.y);
        }
        let mut lo = f64::INFINITY;
        let mut hi = f64::NEG_INFINITY;
        for s in &self.series {
            for &(_, y) in &s.points {
                if y.is_finite() {
                    lo = lo.min(y);
                    hi = hi.max(y);
                }
            }
        }
        if matches!(self.kind, Kind::Bars { .. }) {
            lo = lo.min(0.0);
            hi = hi.max(0.0);
        }
        if !lo.is_finite() {
            return (-1.0, 1.0);
        }
        // A flat series (a rigid wing's area, say) is padded by its own size.
        // Flat is relative: values that differ by rounding are flat too,
        // single precision's (a part in 1e7, from a point cache) included,
        // or the axis would magnify the rounding into a curve, and span so
        // little that the plotting crate's pixel arithmetic overflows.
        if hi - lo <= 1e-12_f64.max(1e-6 * lo.abs().max(hi.abs())) {
            let pad = lo.abs().max(hi.abs()).max(1e-6);
            return (lo - pad, hi + pad);
        }
        let pad = 0.06 * (hi - lo);
        // Bars leave room above them for the legend.
        let top = if matches!(self.kind, Kind::Bars { .. }) {
            0.3 * (hi - lo)
        } else {
            pad
        };
        (lo - pad, hi + top)
    }

    /// The smallest and largest x over all series.
    #[must_use]
    pub fn x_range(&self) -> (f64, f64) {
        if let Kind::Heatmap(h) = &self.kind {
            return cell_edges(&h.x);
        }
        let mut lo = f64::INFINITY;
        let mut hi = f64::NEG_INFINITY;
        for s in &self.series {
            for &(x, _) in &s.points {
                lo = lo.min(x);
                hi = hi.max(x);
            }
        }
        if !lo.is_finite() || hi <= lo {
            return (0.0, 1.0);
        }
        (lo, hi)
    }
}

/// The edges of cells centred on `v` (sorted or not): halfway between
/// neighbours, and as far again beyond the ends; a unit about a single value.
#[must_use]
pub fn cell_bounds(v: &[f64]) -> Vec<(f64, f64)> {
    let mut sorted: Vec<f64> = v.to_vec();
    sorted.sort_by(f64::total_cmp);
    sorted.dedup();
    v.iter()
        .map(|&x| {
            let i = sorted.partition_point(|&s| s < x);
            let below = if i > 0 { Some(sorted[i - 1]) } else { None };
            let above = sorted.get(i + 1).copied();
            let half = |o: Option<f64>| o.map(|o| (o - x).abs() / 2.0);
            let (lo, hi) = match (half(below), half(above)) {
                (Some(l), Some(h)) => (l, h),
                (Some(l), None) => (l, l),
                (None, Some(h)) => (h, h),
                (None, None) => (0.5 * x.abs().max(1.0), 0.5 * x.abs().max(1.0)),
            };
            (x - lo, x + hi)
        })
        .collect()
}

fn cell_edges(v: &[f64]) -> (f64, f64) {
    let b = cell_bounds(v);
    let lo = b.iter().map(|c| c.0).fold(f64::INFINITY, f64::min);
    let hi = b.iter().map(|c| c.1).fold(f64::NEG_INFINITY, f64::max);
    if lo.is_finite() && hi > lo {
        (lo, hi)
    } else {
        (0.0, 1.0)
    }
}
