//! The statistics a study reports: a rate with its Wilson interval, and quantiles.

use serde::Serialize;

/// A proportion $k/n$ with its 95% Wilson score interval.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Rate {
    /// $k$.
    pub count: u64,
    /// $n$.
    pub of: u64,
    /// $k/n$ (NaN for $n = 0$).
    pub rate: f64,
    /// Lower end of the interval.
    pub low: f64,
    /// Upper end of the interval.
    pub high: f64,
}

/// $k$ of $n$ with the Wilson interval at $z = 1.959964$ (95%):
/// $$\frac{\hat p + \frac{z^2}{2n} \pm z\sqrt{\frac{\hat p(1-\hat p)}{n} + \frac{z^2}{4n^2}}}{1 + \frac{z^2}{n}}$$
pub fn wilson(count: u64, of: u64) -> Rate {
    if of == 0 {
        return Rate {
            count,
            of,
            rate: f64::NAN,
            low: 0.0,
            high: 1.0,
        };
    }
    let z = 1.959_963_984_540_054_f64;
    let n = of as f64;
    let p = count as f64 / n;
    let denom = 1.0 + z * z / n;
    let centre = p + z * z / (2.0 * n);
    let half = z * (p * (1.0 - p) / n + z * z / (4.0 * n * n)).sqrt();
    Rate {
        count,
        of,
        rate: p,
        low: ((centre - half) / denom).max(0.0),
        high: ((centre + half) / denom).min(1.0),
    }
}

/// Min, 5%, 50%, 95%, max of the finite values, and how many were not finite or missing.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Quantiles {
    /// Finite values counted.
    pub n: usize,
    /// Values missing or not finite.
    pub missing: usize,
    /// Smallest.
    pub min: f64,
    /// 5% (linear interpolation between order statistics, as numpy's default).
    pub p05: f64,
    /// Median.
    pub p50: f64,
    /// 95%.
    pub p95: f64,
    /// Largest.
    pub max: f64,
}

/// The quantiles of `values` (`None` or non-finite counted as missing).
pub fn quantiles(values: impl IntoIterator<Item = Option<f64>>) -> Quantiles {
    let mut missing = 0;
    let mut v: Vec<f64> = Vec::new();
    for x in values {
        match x {
            Some(x) if x.is_finite() => v.push(x),
            _ => missing += 1,
        }
    }
    v.sort_by(f64::total_cmp);
    let q = |p: f64| -> f64 {
        if v.is_empty() {
            return f64::NAN;
        }
        let h = p * (v.len() - 1) as f64;
        let (lo, frac) = (h.floor() as usize, h - h.floor());
        let hi = (lo + 1).min(v.len() - 1);
        v[lo] + frac * (v[hi] - v[lo])
    };
    Quantiles {
        n: v.len(),
        missing,
        min: q(0.0),
        p05: q(0.05),
        p50: q(0.5),
        p95: q(0.95),
        max: q(1.0),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wilson_matches_a_hand_value_and_stays_in_0_1() {
        // 8 of 10: the textbook interval (0.4902, 0.9433).
        let r = wilson(8, 10);
        assert!(
            (r.low - 0.4902).abs() < 1e-4 && (r.high - 0.9433).abs() < 1e-4,
            "{r:?}"
        );
        let all = wilson(50, 50);
        assert_eq!(all.high, 1.0);
        assert!(all.low > 0.9 && all.low < 1.0);
        assert_eq!(wilson(0, 20).low, 0.0);
        assert!(wilson(0, 0).rate.is_nan());
    }

    #[test]
    fn quantiles_interpolate_like_numpy_and_count_missing() {
        let q = quantiles(
            (1..=11)
                .map(|k| Some(k as f64))
                .chain([None, Some(f64::NAN)]),
        );
        assert_eq!((q.n, q.missing), (11, 2));
        assert_eq!((q.min, q.p50, q.max), (1.0, 6.0, 11.0));
        // numpy.quantile(range(1, 12), 0.05) = 1.5
        assert!((q.p05 - 1.5).abs() < 1e-12 && (q.p95 - 10.5).abs() < 1e-12);
        assert!(quantiles([None]).p50.is_nan());
    }
}
