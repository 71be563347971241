//! Smoothing of sampled signals. Widths are given in samples; callers convert from
//! seconds so that a clip at 30 and at 120 frames per second is smoothed alike.

/// Gaussian smoothing of `values` (one per frame) with a standard deviation of
/// `sigma` frames. A loop's values continue past its ends by one `wrap` per cycle; other
/// values are reflected about their end points, which keeps the end values and slopes.
pub fn gaussian(values: &[f64], sigma: f64, wrap: Option<f64>) -> Vec<f64> {
    let Some(kernel) = Kernel::new(sigma, values.len(), wrap.is_some()) else {
        return values.to_vec();
    };
    let samples: Vec<[f64; 1]> = values.iter().map(|&v| [v]).collect();
    let travel = [wrap.unwrap_or(0.0)];
    (0..values.len())
        .map(|f| kernel.apply(&kernel.taps(f), &samples, travel)[0])
        .collect()
}

/// A Gaussian smoothing kernel over `len` samples, as [`gaussian`] smooths: a loop's
/// samples go round (moved on by a travel per cycle), others are reflected about their end
/// points. For signals of several components, or many signals over the same frames, work
/// out each frame's [`Kernel::taps`] once and [`Kernel::apply`] them to each.
#[derive(Clone, Debug)]
pub struct Kernel {
    weights: Vec<f64>,
    radius: i64,
    len: i64,
    periodic: bool,
}

/// Where one tap of a [`Kernel`] takes its value from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Tap {
    /// A sample as it is.
    Sample(usize),
    /// Twice the sample `about` (an end) less `sample`: the signal reflected about its end.
    Reflected { sample: usize, about: usize },
    /// A sample of a loop `cycles` cycles on (or back): its value plus that many travels.
    Wrapped { sample: usize, cycles: i64 },
}

impl Kernel {
    /// A kernel of `sigma` samples over `len` of them; `None` where it would smooth
    /// nothing: fewer than three samples, or a deviation under a quarter of a sample or
    /// not finite (from a frame time of zero or next to it).
    pub fn new(sigma: f64, len: usize, periodic: bool) -> Option<Kernel> {
        if len < 3 || sigma.is_nan() || sigma < 0.25 || sigma.is_infinite() {
            return None;
        }
        let len = len as i64;
        // Beyond a few lengths of the signal the reflected or wrapped values only repeat.
        let radius = ((3.0 * sigma).ceil() as i64).min(4 * len);
        let raw: Vec<f64> = (-radius..=radius)
            .map(|d| (-0.5 * (d as f64 / sigma).powi(2)).exp())
            .collect();
        let total: f64 = raw.iter().sum();
        Some(Kernel {
            weights: raw.iter().map(|w| w / total).collect(),
            radius,
            len,
            periodic,
        })
    }

    /// How many samples the kernel smooths over.
    pub fn samples(&self) -> usize {
        self.len as usize
    }

    /// Whether the samples go round (a loop).
    pub fn is_periodic(&self) -> bool {
        self.periodic
    }

    /// The weights and taps that make sample `f`'s smoothed value.
    pub fn taps(&self, f: usize) -> Vec<(f64, Tap)> {
        let n = self.len;
        (-self.radius..=self.radius)
            .zip(&self.weights)
            .map(|(d, &w)| {
                let g = f as i64 + d;
                let tap = if self.periodic {
                    Tap::Wrapped {
                        sample: g.rem_euclid(n) as usize,
                        cycles: g.div_euclid(n),
                    }
                } else if g < 0 {
                    Tap::Reflected {
                        sample: (-g).min(n - 1) as usize,
                        about: 0,
                    }
                } else if g >= n {
                    Tap::Reflected {
                        sample: (2 * (n - 1) - g).max(0) as usize,
                        about: (n - 1) as usize,
                    }
                } else {
                    Tap::Sample(g as usize)
                };
                (w, tap)
            })
            .collect()
    }

    /// The smoothed value over `taps` of `values` (one per sample, `N` components each), a
    /// loop's moving on by `travel` per cycle.
    pub fn apply<const N: usize>(
        &self,
        taps: &[(f64, Tap)],
        values: &[[f64; N]],
        travel: [f64; N],
    ) -> [f64; N] {
        let mut out = [0.0; N];
        for &(w, tap) in taps {
            match tap {
                Tap::Sample(g) => (0..N).for_each(|c| out[c] += w * values[g][c]),
                Tap::Reflected { sample, about } => (0..N).for_each(|c| {
                    out[c] += w * (2.0 * values[about][c] - values[sample][c]);
                }),
                Tap::Wrapped { sample, cycles } => (0..N).for_each(|c| {
                    out[c] += w * (values[sample][c] + cycles as f64 * travel[c]);
                }),
            }
        }
        out
    }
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

    #[test]
    fn a_kernel_smooths_each_component_as_gaussian_smooths_it() {
        let xs: Vec<f64> = (0..17)
            .map(|i| (i as f64 * 0.7).sin() + 0.1 * i as f64)
            .collect();
        let ys: Vec<f64> = (0..17).map(|i| ((i * i) % 7) as f64).collect();
        let both: Vec<[f64; 2]> = xs.iter().zip(&ys).map(|(&x, &y)| [x, y]).collect();
        for (periodic, travel) in [(false, [0.0, 0.0]), (true, [1.7, -0.4])] {
            // Wide enough to reach past both ends, and past a whole loop.
            for sigma in [1.3, 9.0] {
                let kernel = Kernel::new(sigma, 17, periodic).unwrap();
                let wrap = |t: f64| periodic.then_some(t);
                let (gx, gy) = (
                    gaussian(&xs, sigma, wrap(travel[0])),
                    gaussian(&ys, sigma, wrap(travel[1])),
                );
                for f in 0..17 {
                    let v = kernel.apply(&kernel.taps(f), &both, travel);
                    assert!((v[0] - gx[f]).abs() < 1e-12 && (v[1] - gy[f]).abs() < 1e-12);
                }
            }
        }
        assert!(Kernel::new(0.2, 17, false).is_none());
        assert!(Kernel::new(2.0, 2, false).is_none());
    }
}
