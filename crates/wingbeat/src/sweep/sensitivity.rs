//! First-order sensitivity indices from a sweep's sampled cases: the
//! share of an output's variance that one axis explains on its own,
//! `S_i = Var(E[Y | X_i]) / Var(Y)` (Sobol's first-order index), estimated
//! from the cases as they are (no special sampling design), by the
//! correlation ratio over equal-count bins of `X_i` with ANOVA's
//! correction for the bins' own scatter (an epsilon-squared).
//!
//! Written here rather than taken from a library: the Rust crates for
//! global sensitivity analysis are young (months old, one author) and
//! bring a linear-algebra and FFT stack the rest of wingbeat does not
//! need; this estimator is a few lines and is tested against the
//! analytic indices of two standard functions. SALib (Python) gives the
//! same kind of index from the Python package's DataFrame, for those who
//! want others (Sobol with Saltelli sampling, Morris, delta).

/// The first-order index of `y` on `x` (pairs with a missing `y` left
/// out), or `None` with fewer than 8 pairs or when `y` does not vary.
#[must_use]
pub fn first_order(x: &[f64], y: &[Option<f64>]) -> Option<f64> {
    let mut pairs: Vec<(f64, f64)> = x
        .iter()
        .zip(y)
        .filter_map(|(&x, &y)| y.map(|y| (x, y)))
        .collect();
    let n = pairs.len();
    if n < 8 {
        return None;
    }
    pairs.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mean = pairs.iter().map(|p| p.1).sum::<f64>() / n as f64;
    let total: f64 = pairs.iter().map(|p| (p.1 - mean).powi(2)).sum();
    if total.is_nan() || total <= 0.0 {
        return None;
    }
    let bins = ((n as f64).sqrt().floor() as usize).max(2);
    let (mut between, mut within) = (0.0, 0.0);
    for b in 0..bins {
        let part = &pairs[b * n / bins..(b + 1) * n / bins];
        let m = part.iter().map(|p| p.1).sum::<f64>() / part.len() as f64;
        between += part.len() as f64 * (m - mean).powi(2);
        within += part.iter().map(|p| (p.1 - m).powi(2)).sum::<f64>();
    }
    let mean_within = within / (n - bins) as f64;
    Some(((between - (bins - 1) as f64 * mean_within) / total).clamp(0.0, 1.0))
}

#[cfg(test)]
mod tests {
    use super::first_order;
    use rand::{Rng, SeedableRng};

    fn sample(n: usize, k: usize, lo: f64, hi: f64) -> Vec<Vec<f64>> {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        (0..n)
            .map(|_| {
                (0..k)
                    .map(|_| lo + (hi - lo) * rng.random::<f64>())
                    .collect()
            })
            .collect()
    }

    fn index(points: &[Vec<f64>], y: &[f64], i: usize) -> f64 {
        let x: Vec<f64> = points.iter().map(|p| p[i]).collect();
        let y: Vec<Option<f64>> = y.iter().map(|&v| Some(v)).collect();
        first_order(&x, &y).unwrap()
    }

    #[test]
    fn a_linear_function_gives_its_variance_shares() {
        // Y = X1 + X2 / 2 with uniform X: S1 = 1 / 1.25, S2 = 0.25 / 1.25,
        // and an axis Y ignores gets nothing.
        let p = sample(4000, 3, 0.0, 1.0);
        let y: Vec<f64> = p.iter().map(|x| x[0] + 0.5 * x[1]).collect();
        assert!(
            (index(&p, &y, 0) - 0.8).abs() < 0.03,
            "{}",
            index(&p, &y, 0)
        );
        assert!(
            (index(&p, &y, 1) - 0.2).abs() < 0.03,
            "{}",
            index(&p, &y, 1)
        );
        assert!(index(&p, &y, 2) < 0.02, "{}", index(&p, &y, 2));
    }

    #[test]
    fn the_ishigami_function_gives_its_published_indices() {
        // Ishigami & Homma (1990), a = 7, b = 0.1, X uniform on [-pi, pi]:
        // S1 = 0.3139, S2 = 0.4424, S3 = 0 (X3 acts only with X1).
        let pi = std::f64::consts::PI;
        let p = sample(8000, 3, -pi, pi);
        let y: Vec<f64> = p
            .iter()
            .map(|x| x[0].sin() + 7.0 * x[1].sin().powi(2) + 0.1 * x[2].powi(4) * x[0].sin())
            .collect();
        assert!(
            (index(&p, &y, 0) - 0.3139).abs() < 0.04,
            "{}",
            index(&p, &y, 0)
        );
        assert!(
            (index(&p, &y, 1) - 0.4424).abs() < 0.04,
            "{}",
            index(&p, &y, 1)
        );
        assert!(index(&p, &y, 2) < 0.04, "{}", index(&p, &y, 2));
    }

    #[test]
    fn too_few_or_constant_outputs_give_none() {
        let x = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0];
        assert_eq!(first_order(&x, &[Some(1.0); 9]), None);
        assert_eq!(
            first_order(
                &x[..7],
                &[
                    Some(1.0),
                    Some(2.0),
                    Some(3.0),
                    Some(4.0),
                    Some(5.0),
                    Some(6.0),
                    Some(7.0)
                ]
            ),
            None
        );
        let mut y: Vec<Option<f64>> = x.iter().map(|&v| Some(v)).collect();
        y[3] = None;
        // Two bins of four: the bins' own scatter makes it less than 1.
        assert!(first_order(&x, &y).unwrap() > 0.6);
    }
}
