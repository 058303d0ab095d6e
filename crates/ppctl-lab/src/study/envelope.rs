//! The envelope of $e(t)$ over a study's runs, in memory that does not grow with the runs.
//!
//! Each finished run is reduced to its error on a fixed time grid (linear interpolation
//! between its samples, nothing after it stopped) and added to one histogram per grid time.
//! The bins are symmetric-logarithmic: $\lvert e\rvert$ from $10^{-6}$ to $10^{3}$ in
//! [`BINS_PER_SIGN`] bins per sign, equal in $\ln\lvert e\rvert$ (2.2% wide), plus one bin for
//! $\lvert e\rvert < 10^{-6}$ and one per sign beyond $10^3$. A quantile is then known to
//! within half a bin, about 1.1% of its value (or $10^{-6}$ absolute); the minimum and maximum
//! are exact. Histograms add, so the envelope is the same for any order of the runs, thread count
//! or shard split.

use serde::{Deserialize, Serialize};

/// Bins per sign between $10^{-6}$ and $10^{3}$.
pub const BINS_PER_SIGN: usize = 960;
const LOG_LO: f64 = -6.0 * core::f64::consts::LN_10;
const LOG_HI: f64 = 3.0 * core::f64::consts::LN_10;
/// Negative overflow, the negative bins (large to small), the zero bin, the positive bins,
/// positive overflow.
const BINS: usize = 2 * BINS_PER_SIGN + 3;

/// Histograms of $e$ at the times of a grid.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Envelope {
    /// The grid's times.
    pub t: Vec<f64>,
    /// `counts[k][b]`: runs whose $e(t_k)$ fell in bin `b`.
    counts: Vec<Vec<u32>>,
    /// Exact minimum and maximum of $e(t_k)$ (`±inf` where no run reached $t_k$).
    min: Vec<f64>,
    max: Vec<f64>,
    /// Runs added.
    pub runs: u64,
}

/// The quantiles the envelope figure draws, at each time of the grid (NaN where no run
/// reached it).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct EnvelopeQuantiles {
    /// The grid's times.
    pub t: Vec<f64>,
    /// Minimum.
    pub min: Vec<f64>,
    /// 5%.
    pub p05: Vec<f64>,
    /// Median.
    pub p50: Vec<f64>,
    /// 95%.
    pub p95: Vec<f64>,
    /// Maximum.
    pub max: Vec<f64>,
}

impl Envelope {
    /// An empty envelope over `points` times from `t0` to `t_end`.
    pub fn new(t0: f64, t_end: f64, points: usize) -> Self {
        let points = points.max(2);
        let t = (0..points)
            .map(|k| t0 + (t_end - t0) * k as f64 / (points - 1) as f64)
            .collect();
        Self {
            t,
            counts: vec![vec![0; BINS]; points],
            min: vec![f64::INFINITY; points],
            max: vec![f64::NEG_INFINITY; points],
            runs: 0,
        }
    }

    /// A run's $e$ on the grid: linear interpolation of the samples `(ts, es)`, NaN outside them.
    pub fn on_grid(&self, ts: &[f64], es: &[f64]) -> Vec<f64> {
        let mut k = 0;
        self.t
            .iter()
            .map(|&t| {
                if ts.is_empty() || t < ts[0] || t > ts[ts.len() - 1] {
                    return f64::NAN;
                }
                while k + 1 < ts.len() && ts[k + 1] < t {
                    k += 1;
                }
                if k + 1 == ts.len() || ts[k + 1] == ts[k] {
                    return es[k];
                }
                let w = (t - ts[k]) / (ts[k + 1] - ts[k]);
                es[k] + w * (es[k + 1] - es[k])
            })
            .collect()
    }

    /// Adds one run given on the grid ([`on_grid`](Self::on_grid)); NaN entries are skipped.
    pub fn add(&mut self, e: &[f64]) {
        for (k, &v) in e.iter().enumerate().take(self.t.len()) {
            if v.is_nan() {
                continue;
            }
            self.counts[k][bin(v)] += 1;
            self.min[k] = self.min[k].min(v);
            self.max[k] = self.max[k].max(v);
        }
        self.runs += 1;
    }

    /// Adds another envelope over the same grid (a shard's).
    pub fn merge(&mut self, other: &Envelope) -> Result<(), String> {
        if self.t != other.t {
            return Err("the envelopes have different time grids".into());
        }
        for k in 0..self.t.len() {
            for b in 0..BINS {
                self.counts[k][b] += other.counts[k][b];
            }
            self.min[k] = self.min[k].min(other.min[k]);
            self.max[k] = self.max[k].max(other.max[k]);
        }
        self.runs += other.runs;
        Ok(())
    }

    /// Min, 5%, 50%, 95%, max at each time.
    pub fn quantiles(&self) -> EnvelopeQuantiles {
        let pick = |k: usize, q: f64| -> f64 {
            let total: u64 = self.counts[k].iter().map(|&c| u64::from(c)).sum();
            if total == 0 {
                return f64::NAN;
            }
            // The smallest bin whose cumulative count reaches q of the total.
            let target = (q * total as f64).ceil().max(1.0) as u64;
            let mut seen = 0;
            for (b, &c) in self.counts[k].iter().enumerate() {
                seen += u64::from(c);
                if seen >= target {
                    return centre(b).clamp(self.min[k], self.max[k]);
                }
            }
            self.max[k]
        };
        let n = self.t.len();
        let finite = |v: f64| if v.is_finite() { v } else { f64::NAN };
        EnvelopeQuantiles {
            t: self.t.clone(),
            min: (0..n).map(|k| finite(self.min[k])).collect(),
            p05: (0..n).map(|k| pick(k, 0.05)).collect(),
            p50: (0..n).map(|k| pick(k, 0.5)).collect(),
            p95: (0..n).map(|k| pick(k, 0.95)).collect(),
            max: (0..n).map(|k| finite(self.max[k])).collect(),
        }
    }
}

/// The bin of `v`: ordered from the most negative to the most positive.
fn bin(v: f64) -> usize {
    let zero = BINS_PER_SIGN + 1;
    let a = v.abs();
    if a < 1e-6 {
        return zero;
    }
    let step = ((a.ln() - LOG_LO) / (LOG_HI - LOG_LO) * BINS_PER_SIGN as f64).floor();
    let off = if step >= BINS_PER_SIGN as f64 {
        BINS_PER_SIGN + 1
    } else {
        step as usize + 1
    };
    if v > 0.0 {
        zero + off
    } else {
        zero - off
    }
}

/// A representative value of bin `b`: its geometric centre (0 for the zero bin, the edge for
/// the overflow bins).
fn centre(b: usize) -> f64 {
    let zero = BINS_PER_SIGN + 1;
    if b == zero {
        return 0.0;
    }
    let (sign, off) = if b > zero {
        (1.0, b - zero)
    } else {
        (-1.0, zero - b)
    };
    let step = (LOG_HI - LOG_LO) / BINS_PER_SIGN as f64;
    let log = if off > BINS_PER_SIGN {
        LOG_HI
    } else {
        LOG_LO + (off as f64 - 0.5) * step
    };
    sign * log.exp()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bins_are_ordered_and_their_centres_inside_them() {
        let values = [
            -2e3, -1.0, -0.3, -1e-5, 0.0, 1e-7, 2e-6, 0.01, 0.5, 7.0, 5e3,
        ];
        let bins: Vec<usize> = values.iter().map(|&v| bin(v)).collect();
        assert!(bins.windows(2).all(|w| w[0] <= w[1]), "{bins:?}");
        for &v in &[0.5_f64, -0.3, 0.01, 7.0] {
            let c = centre(bin(v));
            assert!((c / v - 1.0).abs() < 0.012, "{v} -> {c}");
        }
        assert_eq!(centre(bin(1e-9)), 0.0);
    }

    #[test]
    fn quantiles_of_known_runs_within_one_bin() {
        let mut env = Envelope::new(0.0, 1.0, 3);
        // 100 runs: e = (j + 1) / 100 at every time.
        for j in 0..100 {
            let e = (j + 1) as f64 / 100.0;
            env.add(&[e, e, e]);
        }
        let q = env.quantiles();
        assert_eq!((q.min[0], q.max[0]), (0.01, 1.0));
        assert!((q.p50[1] / 0.5 - 1.0).abs() < 0.012, "{}", q.p50[1]);
        assert!((q.p05[1] / 0.05 - 1.0).abs() < 0.012, "{}", q.p05[1]);
        assert!((q.p95[2] / 0.95 - 1.0).abs() < 0.012, "{}", q.p95[2]);
    }

    #[test]
    fn merging_halves_equals_adding_all_and_gaps_stay_nan() {
        let run = |j: usize| -> Vec<f64> {
            let e = (j as f64 - 5.0) * 0.1;
            // Runs with odd j stop before the last time.
            vec![e, -e, if j % 2 == 1 { f64::NAN } else { e * 2.0 }]
        };
        let mut all = Envelope::new(0.0, 2.0, 3);
        let (mut a, mut b) = (all.clone(), all.clone());
        for j in 0..10 {
            all.add(&run(j));
            if j < 4 {
                a.add(&run(j))
            } else {
                b.add(&run(j))
            }
        }
        a.merge(&b).unwrap();
        assert_eq!(a, all);
        let mut lonely = Envelope::new(0.0, 2.0, 3);
        lonely.add(&[0.1, f64::NAN, f64::NAN]);
        let q = lonely.quantiles();
        assert!(q.p50[1].is_nan() && q.min[2].is_nan());
        assert!(Envelope::new(0.0, 3.0, 3).merge(&all).is_err());
    }

    #[test]
    fn on_grid_interpolates_and_stops_where_the_run_stopped() {
        let env = Envelope::new(0.0, 2.0, 5);
        let e = env.on_grid(&[0.0, 1.0, 1.2], &[0.0, 1.0, 3.0]);
        assert_eq!(e[..3], [0.0, 0.5, 1.0]);
        assert!(e[3].is_nan() && e[4].is_nan());
    }
}
