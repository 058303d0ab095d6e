//! The sample count of a certificate, and the interval of an observed violation rate.
//!
//! With $N$ independent samples of which at most $k$ violate, the statement "with confidence
//! $1 - \beta$, a sample violates with probability at most $\varepsilon$" holds when
//!
//! $$\sum_{i=0}^{k} \binom{N}{i} \varepsilon^i (1-\varepsilon)^{N-i} \le \beta$$
//!
//! (Tempo, Calafiore and Dabbene, *Randomized Algorithms for Analysis and Control of
//! Uncertain Systems*, Springer 2013; Campi and Garatti, SIAM J. Optim. 19(3), 2008): were
//! the violation probability above $\varepsilon$, seeing $k$ or fewer violations would have
//! probability below $\beta$. For $k = 0$ the smallest such $N$ is
//! $\lceil \ln\beta / \ln(1-\varepsilon) \rceil$.

use statrs::distribution::{Beta, Binomial, ContinuousCDF, DiscreteCDF};

/// The largest sample count [`sample_count`] searches: beyond it the statement asks for more
/// runs than any study holds.
pub const MAX_SAMPLES: u64 = 1_000_000_000;

/// $P(X \le k)$ for $X \sim \mathrm{Binomial}(N, \varepsilon)$.
pub fn binomial_tail(k: u64, n: u64, epsilon: f64) -> f64 {
    if k >= n {
        return 1.0;
    }
    Binomial::new(epsilon, n).map_or(f64::NAN, |b| b.cdf(k))
}

/// The smallest $N$ with [`binomial_tail`]$(k, N, \varepsilon) \le \beta$; `None` past
/// [`MAX_SAMPLES`]. `epsilon` and `beta` lie in $(0, 1)$.
pub fn sample_count(epsilon: f64, beta: f64, k: u64) -> Option<u64> {
    // The tail falls as N grows: double to an N that meets it, then bisect.
    let meets = |n: u64| binomial_tail(k, n, epsilon) <= beta;
    let mut high = (k + 1).max(1);
    while !meets(high) {
        if high >= MAX_SAMPLES {
            return None;
        }
        high = (high * 2).min(MAX_SAMPLES);
    }
    let mut low = k; // binomial_tail(k, k, ·) = 1 > β: never meets
    while high - low > 1 {
        let mid = low + (high - low) / 2;
        if meets(mid) {
            high = mid;
        } else {
            low = mid;
        }
    }
    Some(high)
}

/// The Clopper–Pearson interval of a probability, at confidence `confidence`, from `count`
/// of `n` samples: the exact (conservative) binomial interval, from the quantiles of
/// $\mathrm{Beta}(x, n - x + 1)$ and $\mathrm{Beta}(x + 1, n - x)$.
pub fn clopper_pearson(count: u64, n: u64, confidence: f64) -> (f64, f64) {
    let alpha = 1.0 - confidence;
    let (x, n) = (count as f64, n as f64);
    let low = if count == 0 {
        0.0
    } else {
        Beta::new(x, n - x + 1.0).map_or(f64::NAN, |b| b.inverse_cdf(alpha / 2.0))
    };
    let high = if count as f64 >= n {
        1.0
    } else {
        Beta::new(x + 1.0, n - x).map_or(f64::NAN, |b| b.inverse_cdf(1.0 - alpha / 2.0))
    };
    (low, high)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_counts_without_violations_are_the_closed_form() {
        // ⌈ln β / ln(1 − ε)⌉, by hand: ln(1e-3)/ln(0.95) = 134.67; ln(1e-6)/ln(0.99) = 1374.6;
        // ln(1e-9)/ln(1 − 1e-4) = 207 222.3.
        assert_eq!(sample_count(0.05, 1e-3, 0), Some(135));
        assert_eq!(sample_count(0.01, 1e-6, 0), Some(1375));
        assert_eq!(sample_count(1e-4, 1e-9, 0), Some(207_223));
        for (eps, beta) in [(0.05f64, 1e-3f64), (0.01, 1e-6), (0.2, 0.1), (1e-3, 1e-12)] {
            let closed = (beta.ln() / (1.0f64 - eps).ln()).ceil() as u64;
            assert_eq!(sample_count(eps, beta, 0), Some(closed), "{eps} {beta}");
        }
    }

    #[test]
    fn a_count_with_violations_allowed_is_the_smallest_that_meets_the_tail() {
        // ε = 0.05, β = 1e-3, k = 2, by hand: P(X ≤ 2) = (1−ε)^N [1 + Nε/(1−ε)
        // + N(N−1)ε²/(2(1−ε)²)], 0.0010403 at N = 219 and 0.0009966 at N = 220.
        let tail = |n: u64| {
            let (e, q) = (0.05f64, 0.95f64);
            let n = n as f64;
            q.powf(n) * (1.0 + n * e / q + n * (n - 1.0) * e * e / (2.0 * q * q))
        };
        assert!(tail(219) > 1e-3 && tail(220) <= 1e-3);
        assert_eq!(sample_count(0.05, 1e-3, 2), Some(220));
        assert!((binomial_tail(2, 220, 0.05) - tail(220)).abs() < 1e-12);
        // More violations allowed need more samples.
        let n: Vec<u64> = (0..5)
            .map(|k| sample_count(0.01, 1e-6, k).unwrap())
            .collect();
        assert!(n.windows(2).all(|w| w[0] < w[1]), "{n:?}");
    }

    #[test]
    fn the_clopper_pearson_interval_matches_published_values() {
        // 5 of 100 at 95 %: (0.016432, 0.112838), the exact interval in every table.
        let (lo, hi) = clopper_pearson(5, 100, 0.95);
        assert!(
            (lo - 0.016432).abs() < 1e-5 && (hi - 0.112838).abs() < 1e-5,
            "{lo} {hi}"
        );
        // None of n: the upper end is 1 − (α/2)^{1/n}, the rule of three's exact form.
        let (lo, hi) = clopper_pearson(0, 1375, 0.95);
        assert_eq!(lo, 0.0);
        assert!((hi - (1.0 - 0.025f64.powf(1.0 / 1375.0))).abs() < 1e-12);
        // All of n.
        assert_eq!(clopper_pearson(10, 10, 0.95).1, 1.0);
    }
}
