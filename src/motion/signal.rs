//! Smoothing of sampled signals. Widths are given in samples; callers convert from
//! seconds so that a clip at 30 and at 120 frames per second is smoothed alike.

/// Gaussian smoothing of `values` (one per frame) with a standard deviation of
/// `sigma` frames. A loop's values continue past its ends by one `wrap` per cycle; other
/// values are reflected about their end points, which keeps the end values and slopes.
pub fn gaussian(values: &[f64], sigma: f64, wrap: Option<f64>) -> Vec<f64> {
    let n = values.len() as i64;
    // A deviation that is not a number (from a frame time of zero or next to it) smooths
    // nothing rather than everything.
    if n < 3 || sigma.is_nan() || sigma < 0.25 || sigma.is_infinite() {
        return values.to_vec();
    }
    // Beyond a few lengths of the signal the reflected or wrapped values only repeat.
    let radius = ((3.0 * sigma).ceil() as i64).min(4 * n);
    let weights: Vec<f64> = (-radius..=radius)
        .map(|d| (-0.5 * (d as f64 / sigma).powi(2)).exp())
        .collect();
    let total: f64 = weights.iter().sum();
    let at = |g: i64| -> f64 {
        match wrap {
            Some(w) => {
                let cycles = g.div_euclid(n);
                values[g.rem_euclid(n) as usize] + cycles as f64 * w
            }
            None if g < 0 => 2.0 * values[0] - values[(-g).min(n - 1) as usize],
            None if g >= n => {
                2.0 * values[(n - 1) as usize] - values[(2 * (n - 1) - g).max(0) as usize]
            }
            None => values[g as usize],
        }
    };
    (0..n)
        .map(|f| {
            (-radius..=radius)
                .zip(&weights)
                .map(|(d, w)| w * at(f + d))
                .sum::<f64>()
                / total
        })
        .collect()
}

/// The smoothstep of `x` over [0, 1] (0 below, 1 above): eases in and out with no jolt at
/// either end.
pub fn smoothstep(x: f64) -> f64 {
    let x = x.clamp(0.0, 1.0);
    x * x * (3.0 - 2.0 * x)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_straight_line_is_kept_to_its_ends() {
        let line: Vec<f64> = (0..20).map(|i| 3.0 + 0.5 * i as f64).collect();
        let smoothed = gaussian(&line, 2.5, None);
        for (a, b) in line.iter().zip(&smoothed) {
            assert!((a - b).abs() < 1e-9, "{a} {b}");
        }
    }

    #[test]
    fn a_kink_is_rounded() {
        let kink: Vec<f64> = (0..21).map(|i| (i as f64 - 10.0).abs()).collect();
        let smoothed = gaussian(&kink, 2.0, None);
        assert!(smoothed[10] > 0.5, "{}", smoothed[10]);
        assert!((smoothed[0] - 10.0).abs() < 1e-9);
    }

    #[test]
    fn a_loop_wraps_with_its_travel() {
        let ramp: Vec<f64> = (0..10).map(|i| i as f64).collect();
        let smoothed = gaussian(&ramp, 1.5, Some(10.0));
        for (a, b) in ramp.iter().zip(&smoothed) {
            assert!((a - b).abs() < 1e-9, "{a} {b}");
        }
    }

    #[test]
    fn narrow_or_short_signals_are_unchanged() {
        assert_eq!(gaussian(&[1.0, 5.0], 3.0, None), vec![1.0, 5.0]);
        assert_eq!(gaussian(&[1.0, 5.0, 2.0], 0.1, None), vec![1.0, 5.0, 2.0]);
        // Regression: a frame time of 5e-324 gave an infinite deviation and a radius that
        // could not be allocated.
        for sigma in [f64::INFINITY, f64::NAN] {
            assert_eq!(gaussian(&[1.0, 5.0, 2.0], sigma, None), vec![1.0, 5.0, 2.0]);
        }
    }
}
