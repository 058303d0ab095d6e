//! The fast path of [`GaussianBasis`](super::GaussianBasis) for evenly spaced sets: one
//! exponential for the whole basis instead of one per set.
//!
//! When every input's sets have one width and centres $c_{ij} = c_{i0} + j\Delta_i$ (the paper's
//! (4.4)), the exponent of rule $j$ (paired rules) is a concave quadratic in $j$,
//! $E_j = \sum_i a_i (\xi_i - c_{ij})^2 = E_{j^*} + k\,g + k(k-1)\,C$ at $j = j^* + k$, with
//! $a_i = -1/(2w_i^2)$ and $C = \sum_i a_i \Delta_i^2 < 0$. Relative to the rule $j^*$ nearest
//! to $\xi$ the weights are therefore products of ratios in geometric progression,
//! $$w_{j^*} = 1,\qquad w_{j^*+k+1} = w_{j^*+k}\, r_k,\qquad r_0 = e^{g},\quad r_{k+1} = q\,r_k,\quad q = e^{2C},$$
//! with $q$ precomputed. Upwards $g = E_{j^*+1} - E_{j^*}$, downwards
//! $g' = E_{j^*-1} - E_{j^*}$, and $g + g' = 2C$, so the downward $e^{g'} = q / e^{g}$: one
//! exponential and one division for the whole basis (two exponentials when $q$ or $e^g$ is
//! below the smallest normal number, where the division would lose the value). Every ratio
//! is at most one, so far from every centre weights underflow to zero one by one, but
//! $w_{j^*} = 1$ keeps the sum at least one: no overflow, no 0/0. The full grid does the same
//! per input. Other sets, or an input beyond the clamp distance, take the direct formula of
//! [`basis`](super::basis); the tests below hold the two equal.

use super::{MAX_INPUTS, MAX_SETS};
use crate::Real;

/// $\sum_j w_j$ and $\sum_j \theta_j w_j$ over a set of weights.
#[derive(Debug, Clone, Copy)]
pub(super) struct Sums<F> {
    pub(super) w: F,
    pub(super) theta_w: F,
}

/// The sets of one input when they are evenly spaced with one width: $c_j = c_0 + j\Delta$.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct EvenSets<F> {
    /// $c_0$.
    c0: F,
    /// $\Delta$.
    step: F,
    /// $a\Delta$, with $a = -1/(2w^2)$.
    a_step: F,
    /// $|a\Delta|(|\Delta| + 2d)$, $d$ the clamp distance: the largest term of a sum below.
    term_bound: F,
    /// The inputs within the clamp distance of every centre: $[c_{max} - d, c_{min} + d]$.
    within: (F, F),
}

/// What the one-exponential evaluation of a group of evenly spaced inputs precomputes.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Ladder<F> {
    /// $1/C$, with $C = \sum_i a_i \Delta_i^2 < 0$ the curvature of $E_j$ in $j$.
    inv_curvature: F,
    /// $q = e^{2C}$, the factor between consecutive ratios.
    q: F,
    /// $q$ is at least the smallest normal number, so $q / e^g$ keeps its precision.
    q_is_normal: bool,
}

/// The ladders a basis can take: all inputs together (paired rules), or each input on its own
/// (the grid, which is separable).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Ladders<F> {
    even: [EvenSets<F>; MAX_INPUTS],
    /// Input `i` alone, where its sets are evenly spaced.
    per_input: [Option<Ladder<F>>; MAX_INPUTS],
    /// All inputs together, where every input's sets are evenly spaced.
    paired: Option<Ladder<F>>,
}

impl<F: Real> Ladders<F> {
    /// No ladder: every evaluation takes the direct formula.
    pub(super) fn none() -> Self {
        Self {
            even: [EvenSets::default(); MAX_INPUTS],
            per_input: [None; MAX_INPUTS],
            paired: None,
        }
    }

    /// The ladders of a basis whose input `i` has the sets `centres[i]` with exponent factors
    /// $a_{ij}$ = `neg_half_inv_w2[i][j]` and clamp distances `max_distance[i][j]`; the
    /// paired ladder only for `paired` rules.
    pub(super) fn new(
        centres: &[&[F]],
        neg_half_inv_w2: &[[F; MAX_SETS]],
        max_distance: &[[F; MAX_SETS]],
        paired: bool,
    ) -> Self {
        let mut ladders = Self::none();
        let mut all_even = true;
        for (i, c) in centres.iter().enumerate() {
            match even_sets(c, &neg_half_inv_w2[i], max_distance[i][0]) {
                Some(even) => {
                    ladders.even[i] = even;
                    ladders.per_input[i] = ladder(&ladders.even[i..=i]);
                }
                None => all_even = false,
            }
        }
        if paired && all_even {
            ladders.paired = ladder(&ladders.even[..centres.len()]);
        }
        ladders
    }

    /// Whether paired rules take the ladder.
    #[cfg(test)]
    pub(super) fn has_paired(&self) -> bool {
        self.paired.is_some()
    }

    /// Whether input `i` alone takes the ladder (grid rules).
    #[cfg(test)]
    pub(super) fn has_input(&self, i: usize) -> bool {
        self.per_input[i].is_some()
    }

    /// Whether $q$ of the paired ladder is a normal number.
    #[cfg(test)]
    pub(super) fn paired_q_is_normal(&self) -> Option<bool> {
        self.paired.map(|l| l.q_is_normal)
    }

    /// Paired rules: weights $w_j = e^{E_j - E_{j^*}}$ into `out` (one per rule), with
    /// $\sum_j w_j$ and $\sum_j \theta_j w_j$; `None` off the ladder.
    #[inline(always)]
    pub(super) fn paired_weights(&self, x: &[F], theta: &[F], out: &mut [F]) -> Option<Sums<F>> {
        let ladder = self.paired.as_ref()?;
        weights(ladder, &self.even[..x.len()], x, theta, out)
    }

    /// Input `i` alone (grid rules): its weights into `out`, one per set, and their sum;
    /// `None` off the ladder.
    pub(super) fn input_weights(&self, i: usize, xi: F, out: &mut [F]) -> Option<F> {
        let ladder = self.per_input[i].as_ref()?;
        let zeros = [F::zero(); MAX_SETS];
        weights(ladder, &self.even[i..=i], &[xi], &zeros[..out.len()], out).map(|s| s.w)
    }
}

/// The spacing of one input's sets if they are $c_j = c_0 + j\Delta$ (to a few ulps) with one
/// width, and at least two of them.
fn even_sets<F: Real>(c: &[F], a: &[F; MAX_SETS], clamp: F) -> Option<EvenSets<F>> {
    let k = c.len();
    if k < 2 {
        return None;
    }
    let step = (c[k - 1] - c[0]) / F::lit((k - 1) as f64);
    let slack = F::lit(4.0) * F::epsilon();
    let even = (0..k).all(|j| {
        let jf = F::lit(j as f64);
        let off = c[j] - (c[0] + jf * step);
        off.abs() <= slack * (c[0].abs() + jf * step.abs()) && a[j] == a[0]
    });
    let a_step = a[0] * step;
    (even && step != F::zero()).then_some(EvenSets {
        c0: c[0],
        step,
        a_step,
        term_bound: a_step.abs() * (step.abs() + F::lit(2.0) * clamp),
        within: (c[0].max(c[k - 1]) - clamp, c[0].min(c[k - 1]) + clamp),
    })
}

/// The ladder of `even` inputs taken together, if no sum of the evaluation can overflow.
fn ladder<F: Real>(even: &[EvenSets<F>]) -> Option<Ladder<F>> {
    let (mut curvature, mut bound) = (F::zero(), F::zero());
    for e in even {
        curvature = curvature + e.a_step * e.step;
        bound = bound + e.term_bound;
    }
    let (q, inv_curvature) = ((F::lit(2.0) * curvature).exp(), F::one() / curvature);
    (bound.is_finite() && curvature < F::zero() && inv_curvature.is_finite()).then_some(Ladder {
        inv_curvature,
        q,
        q_is_normal: q >= F::min_positive_value(),
    })
}

/// Weights $w_j = e^{E_j - E_{j^*}}$ of the rules of `ladder` over the inputs `x` with sets
/// `even` into `out`, one per rule, with $\sum_j w_j$ and $\sum_j \theta_j w_j$; `None` if
/// some input lies beyond its clamp distance (or is NaN).
#[inline(always)]
fn weights<F: Real>(
    ladder: &Ladder<F>,
    even: &[EvenSets<F>],
    x: &[F],
    theta: &[F],
    out: &mut [F],
) -> Option<Sums<F>> {
    let k = out.len();
    let last = k - 1;
    // The vertex of E_j = E_0 + Bj + Cj²: j_v = Σ a_i Δ_i (x_i - c_i0) / C.
    let mut num = F::zero();
    for (e, &xi) in even.iter().zip(x) {
        if !(xi >= e.within.0 && xi <= e.within.1) {
            return None;
        }
        num = num + e.a_step * (xi - e.c0);
    }
    let vertex = (num * ladder.inv_curvature)
        .max(F::zero())
        .min(F::lit(last as f64));
    let j = (vertex + F::lit(0.5)).to_index().min(last);
    // g = E_{j±1} - E_j = Σ a_i Δ_i (Δ_i ∓ 2 (x_i - c_ij)).
    let jf = F::lit(j as f64);
    let (mut up, mut down) = (F::zero(), F::zero());
    for (e, &xi) in even.iter().zip(x) {
        let v2 = F::lit(2.0) * (xi - (e.c0 + jf * e.step));
        up = up + e.a_step * (e.step - v2);
        down = down + e.a_step * (e.step + v2);
    }
    // up + down = 2C: the downward ratio is q / e^up unless that would divide by (or leave) a
    // subnormal.
    let ratio_up = up.exp();
    let ratio_down = if ratio_up >= F::min_positive_value() && ladder.q_is_normal {
        ladder.q / ratio_up
    } else {
        exp_off_the_ladder(down)
    };
    out[j] = F::one();
    let (theta_below, theta_above) = (&theta[..j], &theta[j + 1..k]);
    let (out_below, rest) = out.split_at_mut(j);
    let above = geometric(ratio_up, ladder.q, rest[1..].iter_mut().zip(theta_above));
    let below = geometric(
        ratio_down,
        ladder.q,
        out_below.iter_mut().rev().zip(theta_below.iter().rev()),
    );
    Some(Sums {
        w: F::one() + above.w + below.w,
        theta_w: theta[j] + above.theta_w + below.theta_w,
    })
}

/// $e^x$ out of line: an inline `exp` is an intrinsic LLVM may compute on both sides of a
/// branch and select, which would cost the exponential the ladder saves.
#[cold]
#[inline(never)]
fn exp_off_the_ladder<F: Real>(x: F) -> F {
    x.exp()
}

/// Writes $w_1 = r$, $w_{k+1} = w_k\,r q^k$ (so $w_k = e^{kg + k(k-1)C}$ for $r = e^g$,
/// $q = e^{2C}$) into the slots of `out` in order, and returns $\sum w_k$ and
/// $\sum \theta_k w_k$ with the $\theta_k$ paired with the slots.
#[inline(always)]
fn geometric<'a, F: Real>(
    ratio: F,
    q: F,
    out: impl Iterator<Item = (&'a mut F, &'a F)>,
) -> Sums<F> {
    let mut sums = Sums {
        w: F::zero(),
        theta_w: F::zero(),
    };
    let (mut ratio, mut w) = (ratio, F::one());
    for (o, &th) in out {
        w = w * ratio;
        *o = w;
        sums.w = sums.w + w;
        sums.theta_w = sums.theta_w + th * w;
        ratio = ratio * q;
    }
    sums
}

#[cfg(test)]
mod tests {
    use super::super::test_support::direct_paired;
    use super::super::{GaussianBasis, RuleBase};
    use proptest::prelude::*;

    /// The same basis forced onto the direct formula: one `exp` per set, shifted by the maximum.
    fn direct_route(b: &GaussianBasis<f64>) -> GaussianBasis<f64> {
        let mut slow = *b;
        slow.ladders = super::Ladders::none();
        slow
    }

    /// `|a - b| <= tol |b|` entry by entry, over the entries where `b` is a normal number.
    fn assert_relative(a: &[f64], b: &[f64], tol: f64, what: &str) {
        for (j, (x, y)) in a.iter().zip(b).enumerate() {
            if y.is_normal() {
                assert!(
                    (x - y).abs() <= tol * y.abs(),
                    "{what}, rule {j}: {x} vs {y}"
                );
            }
        }
    }

    #[test]
    fn evenly_spaced_sets_take_the_ladder() {
        let paired = GaussianBasis::<f64>::paper(2, RuleBase::Paired).unwrap();
        assert!(paired.ladders.has_paired());
        let grid = GaussianBasis::<f64>::paper(3, RuleBase::Grid).unwrap();
        assert!((0..3).all(|i| grid.ladders.has_input(i)));
        assert!(GaussianBasis::<f32>::paper(2, RuleBase::Paired)
            .unwrap()
            .ladders
            .has_paired());
        // Uneven centres, or two widths, fall back to the direct formula.
        let uneven = [-1.0, 0.0, 1.5];
        let b = GaussianBasis::<f64>::new(&[&uneven], &[&[1.0]], RuleBase::Paired).unwrap();
        assert!(!b.ladders.has_paired());
        let c = [-1.0, 0.0, 1.0];
        let b = GaussianBasis::<f64>::new(&[&c], &[&[1.0, 2.0, 1.0]], RuleBase::Paired).unwrap();
        assert!(!b.ladders.has_paired());
    }

    #[test]
    fn ladder_equals_the_direct_formula_to_1e_12_relative() {
        let b = GaussianBasis::<f64>::paper(2, RuleBase::Paired).unwrap();
        let mut phi = [0.0; 11];
        for i in 0..=120 {
            for k in 0..=120 {
                let x = [-15.0 + 0.25 * i as f64, -15.0 + 0.25 * k as f64 + 0.013];
                b.eval(&x, &mut phi);
                assert_relative(&phi, &direct_paired(&x), 1e-12, &format!("{x:?}"));
            }
        }
    }

    #[test]
    fn ladder_far_away_matches_the_closed_form() {
        // At x = (L, -L): (L - c)² + (L + c)² = 2L² + 2c², so φ_j ∝ exp(-c_j²) for every L.
        // The direct formula underflows (0/0); shifting exponents of size L² loses ~L²ε of
        // their difference; the ladder's exponents g are sums of terms of size L, exact for
        // these integer L (for L ≳ 1/ε the problem itself is that ill-conditioned).
        let b = GaussianBasis::<f64>::paper(2, RuleBase::Paired).unwrap();
        let mut w: [f64; 11] = core::array::from_fn(|j| (-((j as f64 - 5.0).powi(2))).exp());
        let s: f64 = w.iter().sum();
        w.iter_mut().for_each(|v| *v /= s);
        let mut phi = [0.0; 11];
        for l in [1e3, 1e6, 1e12] {
            b.eval(&[l, -l], &mut phi);
            assert_relative(&phi, &w, 1e-12, &format!("L = {l:e}"));
        }
        for l in [1e100, 1e150] {
            b.eval(&[l, -l], &mut phi);
            assert!(phi.iter().all(|p| p.is_finite() && *p >= 0.0));
            assert!((phi.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        }
        // Beyond the clamp distance every distance is clamped alike: the rules tie.
        b.eval(&[1e200, -1e200], &mut phi);
        assert!(phi.iter().all(|&p| (p - 1.0 / 11.0).abs() < 1e-15));
        // Off to one side the nearest rule takes everything, with no NaN.
        b.eval(&[1e100, 1e100], &mut phi);
        assert_eq!(phi[10], 1.0);
        assert!(phi[..10].iter().all(|&p| p == 0.0));
    }

    #[test]
    fn grid_ladder_equals_the_direct_route() {
        let b = GaussianBasis::<f64>::paper(2, RuleBase::Grid).unwrap();
        let slow = direct_route(&b);
        let (mut fast_phi, mut slow_phi) = ([0.0; 121], [0.0; 121]);
        for x in [[0.7, -1.9], [-7.3, 12.2], [30.0, -0.4], [5.5, 4.5]] {
            b.eval(&x, &mut fast_phi);
            slow.eval(&x, &mut slow_phi);
            assert_relative(&fast_phi, &slow_phi, 1e-12, &format!("{x:?}"));
        }
    }

    #[test]
    fn narrow_sets_keep_the_downward_ratio() {
        // Width 0.05 on unit spacing: C = -2·200 = -400, q = e^{-800} underflows to 0, so the
        // downward ratio q / e^g would be 0/0 or 0; it is taken by its own exponential. Width
        // 0.1 (C = -100, q = e^{-200}) stays normal and takes the division.
        let c: [f64; 11] = core::array::from_fn(|j| j as f64 - 5.0);
        for (width, normal) in [(0.05, false), (0.1, true)] {
            let b = GaussianBasis::<f64>::uniform(2, &c, &[width], RuleBase::Paired).unwrap();
            assert_eq!(
                b.ladders.paired_q_is_normal(),
                Some(normal),
                "width {width}"
            );
            let slow = direct_route(&b);
            let (mut fast_phi, mut slow_phi) = ([0.0; 11], [0.0; 11]);
            // Between two centres, nearer the upper one: the rule below still weighs.
            for x in [[0.45, 0.45], [0.49, 0.5], [-2.52, -2.47], [0.5, 0.5]] {
                b.eval(&x, &mut fast_phi);
                slow.eval(&x, &mut slow_phi);
                assert!(fast_phi.iter().all(|p| p.is_finite()), "{x:?}");
                assert_relative(&fast_phi, &slow_phi, 1e-11, &format!("w {width}, {x:?}"));
                assert!(slow_phi.iter().filter(|p| p.is_normal()).count() >= 2);
            }
        }
    }

    proptest! {
        #[test]
        fn ladder_equals_the_direct_route(x0 in -30.0f64..30.0, x1 in -30.0f64..30.0, x2 in -30.0f64..30.0, grid in any::<bool>()) {
            let rules = if grid { RuleBase::Grid } else { RuleBase::Paired };
            let b = GaussianBasis::<f64>::paper(3, rules).unwrap();
            let slow = direct_route(&b);
            let (mut fast_phi, mut slow_phi) = ([0.0; 1331], [0.0; 1331]);
            let n = b.num_rules();
            b.eval(&[x0, x1, x2], &mut fast_phi[..n]);
            slow.eval(&[x0, x1, x2], &mut slow_phi[..n]);
            // The direct route itself loses ~|E|ε ≈ 1e-12 of exponents |E| ≲ 4000 here.
            for (a, d) in fast_phi[..n].iter().zip(&slow_phi[..n]) {
                if d.is_normal() {
                    prop_assert!((a - d).abs() <= 4e-12 * d.abs(), "{} vs {}", a, d);
                }
            }
        }
    }
}
