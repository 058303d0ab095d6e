//! The sampled loop's sensor: the true state plus seeded white Gaussian noise,
//! $\tilde\xi_{k,i} = \xi_i(t_k) + \eta_{k,i}$, $\eta_{k,i} \sim \mathcal N(0, \varsigma_i^2)$.

use super::SampledSettings;
use crate::integrate::invalid;
use crate::SimError;
use rand_chacha::rand_core::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

/// The seeded sensor: $\tilde\xi = \xi + \eta$.
pub(super) struct Sensor {
    rng: ChaCha8Rng,
    /// One distribution per state, or none for exact measurements.
    noise: Vec<Normal<f64>>,
}

impl Sensor {
    pub(super) fn new(sampled: &SampledSettings) -> Result<Self, SimError> {
        let noise = sampled
            .noise_std
            .iter()
            .map(|&s| {
                Normal::new(0.0, s)
                    .map_err(|_| invalid("noise_std", s, "entries must be finite and >= 0"))
            })
            .collect::<Result<_, _>>()?;
        Ok(Self {
            rng: ChaCha8Rng::seed_from_u64(sampled.seed),
            noise,
        })
    }

    /// Writes the measurement of `x` into `out`, drawing one value per state.
    pub(super) fn measure(&mut self, x: &[f64], out: &mut [f64]) {
        out.copy_from_slice(x);
        for (o, dist) in out.iter_mut().zip(&self.noise) {
            let eta = dist.sample(&mut self.rng);
            // A zero deviation adds nothing, not even a -0.0.
            if dist.std_dev() > 0.0 {
                *o += eta;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sensor(noise_std: Vec<f64>, seed: u64) -> Sensor {
        Sensor::new(&SampledSettings {
            rate_hz: 1000.0,
            noise_std,
            seed,
        })
        .unwrap()
    }

    /// `draws` measurements of `x`, the noise of state `i` as a column.
    fn noise(s: &mut Sensor, x: &[f64], draws: usize) -> Vec<Vec<f64>> {
        let mut cols = vec![Vec::new(); x.len()];
        let mut out = vec![0.0; x.len()];
        for _ in 0..draws {
            s.measure(x, &mut out);
            for (c, (m, x)) in cols.iter_mut().zip(out.iter().zip(x)) {
                c.push(m - x);
            }
        }
        cols
    }

    #[test]
    fn the_same_seed_repeats_and_another_differs() {
        let x = [0.3, -1.2];
        let a = noise(&mut sensor(vec![1e-3, 1e-2], 7), &x, 50);
        assert_eq!(a, noise(&mut sensor(vec![1e-3, 1e-2], 7), &x, 50));
        assert_ne!(a, noise(&mut sensor(vec![1e-3, 1e-2], 8), &x, 50));
    }

    /// Each state draws its own value every time, so silencing one state's noise leaves the
    /// other's sequence as it was; a zero deviation adds exactly nothing.
    #[test]
    fn the_noise_on_one_state_does_not_depend_on_the_others() {
        let x = [0.3, -1.2];
        let both = noise(&mut sensor(vec![1e-3, 1e-2], 5), &x, 2001);
        let first_only = noise(&mut sensor(vec![1e-3, 0.0], 5), &x, 2001);
        assert_eq!(both[0], first_only[0]);
        assert!(first_only[1].iter().all(|&v| v.to_bits() == 0));
        // Mean ~ 0 and the deviation as asked, within sampling error.
        for (v, std) in both.iter().zip([1e-3, 1e-2]) {
            let mean = v.iter().sum::<f64>() / v.len() as f64;
            let sd = (v.iter().map(|e| (e - mean).powi(2)).sum::<f64>() / v.len() as f64).sqrt();
            assert!(mean.abs() < 0.1 * std, "mean {mean}");
            assert!((sd / std - 1.0).abs() < 0.1, "sd {sd}");
        }
    }

    #[test]
    fn a_bad_deviation_is_refused() {
        let bad = SampledSettings {
            rate_hz: 1000.0,
            noise_std: vec![1e-3, f64::NAN],
            seed: 0,
        };
        assert!(Sensor::new(&bad).is_err());
    }
}
