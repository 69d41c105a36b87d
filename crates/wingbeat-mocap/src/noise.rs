//! How marker noise moves the result (the thesis stresses that small
//! joint-angle changes move the forces a lot): Gaussian noise of a given
//! size added to every tracked coordinate, reproducibly from a seed.

use rand::rngs::StdRng;
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};

use crate::marker_set::MarkerSet;

/// A copy of `set` with Gaussian noise of standard deviation `sigma_m`
/// (m) on every tracked coordinate, drawn from `seed`.
#[must_use]
pub fn perturbed(set: &MarkerSet, sigma_m: f64, seed: u64) -> MarkerSet {
    let mut rng = StdRng::seed_from_u64(seed);
    let normal = Normal::new(0.0, sigma_m.max(0.0)).expect("a non-negative standard deviation");
    let mut out = set.clone();
    for p in &mut out.data {
        if p.is_finite() {
            p.x += normal.sample(&mut rng);
            p.y += normal.sample(&mut rng);
            p.z += normal.sample(&mut rng);
        }
    }
    out
}

/// Mean and sample standard deviation.
#[must_use]
pub fn mean_sd(x: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    if x.is_empty() {
        return (0.0, 0.0);
    }
    let mean = x.iter().sum::<f64>() / n;
    let var = if x.len() > 1 {
        x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0)
    } else {
        0.0
    };
    (mean, var.sqrt())
}
