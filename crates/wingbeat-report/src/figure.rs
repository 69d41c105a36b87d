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
