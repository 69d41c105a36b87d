//! The sweep file as written (TOML, `version = 1`), its checks, and the
//! points of its sampling plan.

use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// The sweep file format's version.
pub const VERSION: u32 = 1;

/// The most cases one sweep may have (a grid's product or `samples`).
pub const MAX_CASES: usize = 10_000_000;

/// The sweep file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepFile {
    /// Format version (1).
    pub version: u32,
    /// `blackbird`, `hover`, a scenario file's path (relative to the
    /// sweep file), or `{ markers = { ... } }`: a markers run's options
    /// (those of `wingbeat.markers`).
    pub base: toml::Value,
    /// For a markers base: each point run this many times with marker noise.
    #[serde(default)]
    pub replicates: Option<Replicates>,
    /// For a bird: the study case each point runs (`coarse_markers`,
    /// `fine_rigid`, `fine_bend`, `fine_twist`), or `scenario` (the
    /// scenario's own bend and twist).
    #[serde(default)]
    pub case: Option<String>,
    /// How the axes are combined.
    #[serde(default)]
    pub plan: Plan,
    /// Points of a `random` or `latin-hypercube` plan.
    #[serde(default)]
    pub samples: Option<usize>,
    /// Seed of a `random` or `latin-hypercube` plan (0 if not given).
    #[serde(default)]
    pub seed: Option<u64>,
    /// The fields varied.
    #[serde(default)]
    pub axis: Vec<toml::Spanned<AxisFile>>,
}

/// `replicates = { count, noise_mm, seed }`: every point of a markers
/// base run `count` times, each with Gaussian noise of `noise_mm` (mm,
/// standard deviation) added to every tracked marker coordinate, replicate
/// `r` drawn from seed `seed + r` (as `wingbeat markers --noise-mm`'s
/// samples are).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Replicates {
    /// Runs of each point (at least 1).
    pub count: usize,
    /// The noise (mm, standard deviation; 0 for none).
    pub noise_mm: f64,
    /// The first replicate's seed (default 1).
    #[serde(default = "one")]
    pub seed: u64,
}

fn one() -> u64 {
    1
}

/// A sampling plan.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Plan {
    /// Every combination of the axes' values (the first axis varies slowest).
    #[default]
    Grid,
    /// `samples` independent draws from the axes' distributions.
    Random,
    /// `samples` points, each axis's range cut into `samples` strata of
    /// equal probability and each stratum used once (McKay et al. 1979).
    LatinHypercube,
}

/// One `[[axis]]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AxisFile {
    /// The scenario field, dotted with indices: `flight.velocity_m_s[0]`,
    /// `bird.feathers[*].length_m` (every feather).
    pub field: String,
    /// The values multiply the base's (every field the path names keeps
    /// its proportions) instead of replacing them.
    #[serde(default)]
    pub scale: bool,
    /// The values, in the field's unit (or factors when `scale`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub values: Option<Vec<f64>>,
    /// Evenly spaced values from `start` to `stop`, both included.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub range: Option<Range>,
    /// For `random` and `latin-hypercube` plans.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub distribution: Option<Distribution>,
}

/// `range = { start, stop, num }`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Range {
    /// First value.
    pub start: f64,
    /// Last value.
    pub stop: f64,
    /// How many values (at least 1; 1 gives `start`).
    pub num: usize,
}

/// A distribution to sample an axis from.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum Distribution {
    /// Uniform between `low` and `high`.
    Uniform {
        /// Lower bound.
        low: f64,
        /// Upper bound.
        high: f64,
    },
    /// Uniform in the logarithm between `low` and `high` (both positive).
    LogUniform {
        /// Lower bound.
        low: f64,
        /// Upper bound.
        high: f64,
    },
    /// Normal (Gaussian) with `mean` and standard deviation `sd`,
    /// truncated to `low`..`high` where they are given (a mass that must
    /// stay positive, say).
    Normal {
        /// Mean.
        mean: f64,
        /// Standard deviation (positive).
        sd: f64,
        /// Lower bound, if any.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        low: Option<f64>,
        /// Upper bound, if any.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        high: Option<f64>,
    },
}

/// The normal distribution's cumulative probability at `x`.
fn normal_cdf(x: f64, mean: f64, sd: f64) -> f64 {
    0.5 * puruspe::erfc(-(x - mean) / (sd * std::f64::consts::SQRT_2))
}

impl Distribution {
    /// The value at cumulative probability `u` in `[0, 1)`.
    #[must_use]
    pub fn at(self, u: f64) -> f64 {
        match self {
            Distribution::Uniform { low, high } => low + u * (high - low),
            Distribution::LogUniform { low, high } => (low.ln() + u * (high / low).ln()).exp(),
            Distribution::Normal {
                mean,
                sd,
                low,
                high,
            } => {
                let a = low.map_or(0.0, |l| normal_cdf(l, mean, sd));
                let b = high.map_or(1.0, |h| normal_cdf(h, mean, sd));
                // Keep away from 0 and 1, where the quantile is infinite.
                let p = (a + u * (b - a)).clamp(1e-15, 1.0 - 1e-15);
                let x = mean - sd * std::f64::consts::SQRT_2 * puruspe::inverfc(2.0 * p);
                x.clamp(low.unwrap_or(f64::MIN), high.unwrap_or(f64::MAX))
            }
        }
    }

    fn check(self) -> Result<(), String> {
        let (low, high) = match self {
            Distribution::Uniform { low, high } | Distribution::LogUniform { low, high } => {
                (low, high)
            }
            Distribution::Normal {
                mean,
                sd,
                low,
                high,
            } => {
                if !(mean.is_finite() && sd.is_finite() && sd > 0.0) {
                    return Err(format!("a normal distribution needs a finite mean and a positive sd, got {mean} and {sd}"));
                }
                let (l, h) = (low.unwrap_or(f64::MIN), high.unwrap_or(f64::MAX));
                if !(l.is_finite() && h.is_finite() && l < h) {
                    return Err(format!("a normal distribution's `low` and `high` must be finite with low < high, got {l} and {h}"));
                }
                if normal_cdf(h, mean, sd) - normal_cdf(l, mean, sd) < 1e-12 {
                    return Err(format!("`low` {l} and `high` {h} leave no probability to the normal distribution of mean {mean} and sd {sd}"));
                }
                return Ok(());
            }
        };
        if !(low.is_finite() && high.is_finite() && low < high) {
            return Err(format!(
                "the distribution's `low` and `high` must be finite numbers with low < high, got {low} and {high}"
            ));
        }
        if matches!(self, Distribution::LogUniform { .. }) && low <= 0.0 {
            return Err(format!(
                "a log-uniform distribution needs low > 0, got {low}"
            ));
        }
        Ok(())
    }
}

/// An axis's values, checked.
#[derive(Debug, Clone, PartialEq)]
pub enum Values {
    /// A list (from `values` or `range`).
    List(Vec<f64>),
    /// A distribution.
    Sampled(Distribution),
}

impl AxisFile {
    /// The axis's values, checked against the plan.
    pub fn values(&self, plan: Plan) -> Result<Values, String> {
        let given = [
            self.values.is_some(),
            self.range.is_some(),
            self.distribution.is_some(),
        ];
        if given.iter().filter(|g| **g).count() != 1 {
            return Err("give exactly one of `values`, `range` and `distribution`".into());
        }
        let list = match (&self.values, self.range) {
            (Some(v), _) => v.clone(),
            (None, Some(r)) => linspace(r)?,
            (None, None) => {
                let d = self.distribution.expect("one of the three is given");
                if plan == Plan::Grid {
                    return Err("a grid needs `values` or `range`; `distribution` is for `plan = \"random\"` or `\"latin-hypercube\"`".into());
                }
                d.check()?;
                return Ok(Values::Sampled(d));
            }
        };
        if list.is_empty() {
            return Err("`values` is empty: an axis needs at least one value".into());
        }
        if let Some(x) = list.iter().find(|x| !x.is_finite()) {
            return Err(format!("{x} is not a finite number"));
        }
        if plan == Plan::LatinHypercube {
            return Err("a latin-hypercube plan samples every axis from a `distribution`".into());
        }
        Ok(Values::List(list))
    }
}

fn linspace(r: Range) -> Result<Vec<f64>, String> {
    if !(r.start.is_finite() && r.stop.is_finite()) {
        return Err(format!(
            "`range` needs finite `start` and `stop`, got {} and {}",
            r.start, r.stop
        ));
    }
    match r.num {
        0 => Err("`range.num` must be at least 1".into()),
        1 => Ok(vec![r.start]),
        n if n > MAX_CASES => Err(format!("`range.num` = {n} is more than {MAX_CASES}")),
        n => Ok((0..n)
            .map(|i| {
                if i == n - 1 {
                    r.stop
                } else {
                    r.start + (r.stop - r.start) * i as f64 / (n - 1) as f64
                }
            })
            .collect()),
    }
}

/// The points of a plan: one value per axis for each case, in case order.
/// `samples` is checked by the caller for the sampled plans.
#[must_use]
pub fn points(plan: Plan, axes: &[Values], samples: usize, seed: u64) -> Vec<Vec<f64>> {
    match plan {
        Plan::Grid => grid(axes),
        Plan::Random => {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            (0..samples)
                .map(|_| axes.iter().map(|a| pick(a, rng.random::<f64>())).collect())
                .collect()
        }
        Plan::LatinHypercube => {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let mut columns = Vec::with_capacity(axes.len());
            for a in axes {
                let mut strata: Vec<usize> = (0..samples).collect();
                strata.shuffle(&mut rng);
                columns.push(
                    strata
                        .into_iter()
                        .map(|s| pick(a, (s as f64 + rng.random::<f64>()) / samples as f64))
                        .collect::<Vec<f64>>(),
                );
            }
            (0..samples)
                .map(|i| columns.iter().map(|c| c[i]).collect())
                .collect()
        }
    }
}

/// The value at cumulative probability `u`: a distribution's, or one of
/// a list's values, each with equal probability.
fn pick(a: &Values, u: f64) -> f64 {
    match a {
        Values::Sampled(d) => d.at(u),
        Values::List(v) => v[((u * v.len() as f64) as usize).min(v.len() - 1)],
    }
}

/// The number of a grid's points (saturating).
#[must_use]
pub fn grid_size(axes: &[Values]) -> usize {
    axes.iter()
        .map(|a| match a {
            Values::List(v) => v.len(),
            Values::Sampled(_) => 1,
        })
        .fold(1usize, usize::saturating_mul)
}

fn grid(axes: &[Values]) -> Vec<Vec<f64>> {
    let mut out: Vec<Vec<f64>> = vec![Vec::new()];
    for a in axes {
        let Values::List(v) = a else {
            unreachable!("a grid's axes are lists")
        };
        out = out
            .into_iter()
            .flat_map(|p| {
                v.iter().map(move |&x| {
                    let mut q = p.clone();
                    q.push(x);
                    q
                })
            })
            .collect();
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_grid_is_every_combination_first_axis_slowest() {
        let axes = [
            Values::List(vec![1.0, 2.0]),
            Values::List(vec![10.0, 20.0, 30.0]),
        ];
        assert_eq!(grid_size(&axes), 6);
        let p = points(Plan::Grid, &axes, 0, 0);
        assert_eq!(p.len(), 6);
        assert_eq!(p[0], [1.0, 10.0]);
        assert_eq!(p[2], [1.0, 30.0]);
        assert_eq!(p[3], [2.0, 10.0]);
    }

    #[test]
    fn a_range_includes_both_ends() {
        let v = linspace(Range {
            start: 2.0,
            stop: 6.0,
            num: 5,
        })
        .unwrap();
        assert_eq!(v, [2.0, 3.0, 4.0, 5.0, 6.0]);
        let v = linspace(Range {
            start: 0.1,
            stop: 0.7,
            num: 7,
        })
        .unwrap();
        assert_eq!(*v.last().unwrap(), 0.7);
        assert!(linspace(Range {
            start: 0.0,
            stop: 1.0,
            num: 0
        })
        .is_err());
    }

    #[test]
    fn latin_hypercube_uses_every_stratum_once_and_is_reproducible() {
        let n = 50;
        let axes = [
            Values::Sampled(Distribution::Uniform {
                low: 0.0,
                high: 1.0,
            }),
            Values::Sampled(Distribution::LogUniform {
                low: 1.0,
                high: 100.0,
            }),
        ];
        let p = points(Plan::LatinHypercube, &axes, n, 7);
        assert_eq!(p, points(Plan::LatinHypercube, &axes, n, 7));
        assert_ne!(p, points(Plan::LatinHypercube, &axes, n, 8));
        let mut seen = vec![false; n];
        let mut seen_log = vec![false; n];
        for q in &p {
            seen[(q[0] * n as f64) as usize] = true;
            seen_log[((q[1].log10() / 2.0) * n as f64) as usize] = true;
        }
        assert!(seen.iter().all(|s| *s) && seen_log.iter().all(|s| *s));
    }

    #[test]
    fn the_normal_distribution_has_its_quantiles_and_moments() {
        let d = Distribution::Normal {
            mean: 0.043,
            sd: 0.004,
            low: None,
            high: None,
        };
        let q = |u: f64| (d.at(u) - 0.043) / 0.004;
        assert!((q(0.975) - 1.959963984540054).abs() < 1e-9, "{}", q(0.975));
        assert!(q(0.5).abs() < 1e-12);
        assert!((q(0.001) + 3.090232306167813).abs() < 1e-9, "{}", q(0.001));
        assert!(d.at(0.0).is_finite() && d.at(1.0 - 1e-17).is_finite());
        // A Latin hypercube of it has the distribution's mean and sd.
        let p = points(Plan::LatinHypercube, &[Values::Sampled(d)], 2000, 3);
        let x: Vec<f64> = p.iter().map(|q| q[0]).collect();
        let m = x.iter().sum::<f64>() / 2000.0;
        let s = (x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / 1999.0).sqrt();
        assert!(
            (m - 0.043).abs() < 1e-5 && (s - 0.004).abs() < 1e-4,
            "{m} {s}"
        );
        // Truncated: every draw within its bounds.
        let t = Distribution::Normal {
            mean: 0.043,
            sd: 0.02,
            low: Some(0.03),
            high: Some(0.05),
        };
        assert!(t.check().is_ok());
        let p = points(Plan::Random, &[Values::Sampled(t)], 1000, 1);
        assert!(p.iter().all(|q| (0.03..=0.05).contains(&q[0])));
        assert!(Distribution::Normal {
            mean: 0.0,
            sd: 0.0,
            low: None,
            high: None
        }
        .check()
        .is_err());
        assert!(Distribution::Normal {
            mean: 0.0,
            sd: 1.0,
            low: Some(40.0),
            high: Some(41.0)
        }
        .check()
        .unwrap_err()
        .contains("leave no probability"));
    }

    #[test]
    fn random_draws_stay_within_bounds() {
        let axes = [
            Values::Sampled(Distribution::Uniform {
                low: 3.0,
                high: 5.0,
            }),
            Values::List(vec![1.0, 2.0]),
        ];
        let p = points(Plan::Random, &axes, 1000, 1);
        assert!(p
            .iter()
            .all(|q| (3.0..5.0).contains(&q[0]) && (q[1] == 1.0 || q[1] == 2.0)));
        // Both list values are drawn, about equally often.
        let ones = p.iter().filter(|q| q[1] == 1.0).count();
        assert!((400..600).contains(&ones), "{ones}");
    }
}
