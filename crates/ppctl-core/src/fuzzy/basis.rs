//! The Gaussian fuzzy basis $\varphi(\xi)$ of (2.14)–(2.16) with memberships (4.4).
//!
//! Each input $\xi_i$ has sets $\mu_{ij}(\xi_i) = \exp\!\big(-(\xi_i - c_{ij})^2 / (2 w_{ij}^2)\big)$;
//! the paper's (4.4) is centres $-5, \dots, 5$ and width 1. A rule's firing strength is the
//! product of one set per input; the basis normalises them (a choice the paper leaves open,
//! `docs/method.md`):
//!
//! $$\varphi_r(\xi) = \frac{\prod_i \mu_{i,j_r(i)}(\xi_i)}{\sum_k \prod_i \mu_{i,j_k(i)}(\xi_i)}$$
//!
//! [`RuleBase::Paired`]: rule $r$ takes the $r$-th set of every input (11 rules in the paper).
//! [`RuleBase::Grid`]: every combination ($\prod_i$ sets rules).
//!
//! This file evaluates that formula directly, with the exponents shifted by their maximum
//! before exponentiating, so far from every centre the basis is still finite and sums to one
//! (no 0/0). Evenly spaced sets of one width, the paper's, take a faster route with one
//! exponential for the whole basis ([`ladder`](super::ladder)), held equal to this one by its
//! tests.

use super::ladder::{Ladders, Sums};
use crate::error::positive;
use crate::{CoreError, Real, Requirement};

/// Most inputs a basis can take (the plant order is bounded by the same).
pub const MAX_INPUTS: usize = 8;
/// Most Gaussian sets per input.
pub const MAX_SETS: usize = 32;

/// How the rules combine the sets of the inputs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RuleBase {
    /// Rule $r$ uses the $r$-th set of every input; all inputs need as many sets.
    Paired,
    /// The full grid: one rule per combination of sets, last input fastest.
    Grid,
}

/// A normalised Gaussian basis over `inputs` variables.
///
/// | symbol | field | equation |
/// |---|---|---|
/// | $c_{ij}$ | `centres[i][j]` | (4.4): $c_{1j} = j - 6$ |
/// | $w_{ij}$ | `widths[i][j]` | (4.4): 1 |
/// | rule base | `rules` | `docs/method.md` §4, §11 (a choice) |
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GaussianBasis<F> {
    inputs: usize,
    sets: [usize; MAX_INPUTS],
    centres: [[F; MAX_SETS]; MAX_INPUTS],
    /// $-1/(2 w^2)$, precomputed.
    neg_half_inv_w2: [[F; MAX_SETS]; MAX_INPUTS],
    /// Largest $|x - c|$ used, $10^{-2} w \sqrt{F_{max}}$: beyond it every exponent would
    /// overflow, so the distance is clamped and the exponent stays finite.
    max_distance: [[F; MAX_SETS]; MAX_INPUTS],
    rules: RuleBase,
    num_rules: usize,
    /// The fast route for evenly spaced sets ([`ladder`](super::ladder)).
    pub(super) ladders: Ladders<F>,
}

impl<F: Real> GaussianBasis<F> {
    /// The same sets (`centres`, `widths`) on each of `inputs` inputs.
    pub fn uniform(
        inputs: usize,
        centres: &[F],
        widths: &[F],
        rules: RuleBase,
    ) -> Result<Self, CoreError> {
        let mut cs = [centres; MAX_INPUTS];
        let mut ws = [widths; MAX_INPUTS];
        if inputs > MAX_INPUTS {
            return Err(CoreError::InvalidParameter {
                name: "inputs",
                index: None,
                value: inputs as f64,
                requirement: Requirement::AtMost(MAX_INPUTS),
            });
        }
        for i in inputs..MAX_INPUTS {
            cs[i] = &[];
            ws[i] = &[];
        }
        Self::new(&cs[..inputs], &ws[..inputs], rules)
    }

    /// The paper's basis (4.4): centres $-5, \dots, 5$, width 1, on `inputs` inputs.
    pub fn paper(inputs: usize, rules: RuleBase) -> Result<Self, CoreError> {
        let mut centres = [F::zero(); 11];
        for (j, c) in centres.iter_mut().enumerate() {
            *c = F::lit(j as f64 - 5.0);
        }
        Self::uniform(inputs, &centres, &[F::one(); 11], rules)
    }

    /// A basis with its own sets per input: `centres[i]` and `widths[i]` for input `i`.
    /// A width list of length one applies to every set of that input.
    pub fn new(centres: &[&[F]], widths: &[&[F]], rules: RuleBase) -> Result<Self, CoreError> {
        let inputs = centres.len();
        if inputs == 0 || inputs > MAX_INPUTS {
            return Err(CoreError::InvalidParameter {
                name: "inputs",
                index: None,
                value: inputs as f64,
                requirement: Requirement::AtMost(MAX_INPUTS),
            });
        }
        if widths.len() != inputs {
            return Err(CoreError::DimensionMismatch {
                what: "width lists (one per input)",
                expected: inputs,
                found: widths.len(),
            });
        }
        let mut basis = Self {
            inputs,
            sets: [0; MAX_INPUTS],
            centres: [[F::zero(); MAX_SETS]; MAX_INPUTS],
            neg_half_inv_w2: [[F::zero(); MAX_SETS]; MAX_INPUTS],
            max_distance: [[F::zero(); MAX_SETS]; MAX_INPUTS],
            rules,
            num_rules: 0,
            ladders: Ladders::none(),
        };
        for (i, (cs, ws)) in centres.iter().zip(widths).enumerate() {
            if cs.is_empty() || cs.len() > MAX_SETS {
                return Err(CoreError::InvalidParameter {
                    name: "sets",
                    index: Some(i),
                    value: cs.len() as f64,
                    requirement: Requirement::AtMost(MAX_SETS),
                });
            }
            if ws.len() != cs.len() && ws.len() != 1 {
                return Err(CoreError::DimensionMismatch {
                    what: "widths of an input (one per set, or one for all)",
                    expected: cs.len(),
                    found: ws.len(),
                });
            }
            basis.sets[i] = cs.len();
            for (j, &c) in cs.iter().enumerate() {
                crate::error::finite("centre", Some(j), c)?;
                let w = positive("width", Some(j), if ws.len() == 1 { ws[0] } else { ws[j] })?;
                basis.centres[i][j] = c;
                basis.neg_half_inv_w2[i][j] = -F::one() / (F::lit(2.0) * w * w);
                basis.max_distance[i][j] = F::lit(1e-2) * w * F::max_value().sqrt();
            }
        }
        basis.num_rules = match rules {
            RuleBase::Paired => {
                let n = basis.sets[0];
                if let Some(i) = (0..inputs).find(|&i| basis.sets[i] != n) {
                    return Err(CoreError::DimensionMismatch {
                        what: "sets per input (paired rules need equal counts)",
                        expected: n,
                        found: basis.sets[i],
                    });
                }
                n
            }
            RuleBase::Grid => {
                let mut n: usize = 1;
                for i in 0..inputs {
                    n = n
                        .checked_mul(basis.sets[i])
                        .filter(|&n| n <= 1 << 20)
                        .ok_or(CoreError::InvalidParameter {
                            name: "rules",
                            index: None,
                            value: f64::INFINITY,
                            requirement: Requirement::AtMost(1 << 20),
                        })?;
                }
                n
            }
        };
        basis.ladders = Ladders::new(
            centres,
            &basis.neg_half_inv_w2,
            &basis.max_distance,
            rules == RuleBase::Paired,
        );
        Ok(basis)
    }

    /// Number of inputs.
    pub fn inputs(&self) -> usize {
        self.inputs
    }

    /// Number of rules, i.e. the length of $\varphi$ and $\hat\theta$.
    pub fn num_rules(&self) -> usize {
        self.num_rules
    }

    /// The rule base.
    pub fn rules(&self) -> RuleBase {
        self.rules
    }

    /// The exponents $-(x - c_{ij})^2/(2w_{ij}^2)$ of input `i`, and their maximum.
    #[inline]
    fn exponents(&self, i: usize, x: F, out: &mut [F; MAX_SETS]) -> F {
        let mut max = F::neg_infinity();
        for j in 0..self.sets[i] {
            let lim = self.max_distance[i][j];
            let d = (x - self.centres[i][j]).max(-lim).min(lim);
            let a = d * d * self.neg_half_inv_w2[i][j];
            out[j] = a;
            max = max.max(a);
        }
        max
    }

    /// Writes $\varphi(x)$ into `phi` (length [`num_rules`](Self::num_rules)); `x` has
    /// [`inputs`](Self::inputs) entries. Entries are in $[0, 1]$ and sum to one for any finite `x`.
    #[inline]
    pub fn eval(&self, x: &[F], phi: &mut [F]) {
        let scale = self.weights(x, None, phi).scale;
        for p in phi[..self.num_rules].iter_mut() {
            *p = *p * scale;
        }
    }

    /// Weights $w \propto \varphi(x)$ into `w`, with the scale that makes them $\varphi$ and
    /// $\hat\theta^T\varphi(x)$: for a caller that multiplies every $\varphi_j$ by something
    /// anyway (an adaptive law $\dot{\hat\theta} = c\,\varphi - \gamma\hat\theta$) and can fold the
    /// scale into it, saving a pass over $\varphi$.
    #[inline]
    pub fn eval_weights(&self, x: &[F], theta: &[F], w: &mut [F]) -> BasisWeights<F> {
        self.weights(x, Some(theta), w)
    }

    /// The weights into `w` and, with `theta`, $\theta^T\varphi$ (else zero) as
    /// $\sum_j\theta_j w_j / \sum_j w_j$: on the ladder that sum is taken as the weights are made.
    #[inline(always)]
    fn weights(&self, x: &[F], theta: Option<&[F]>, w: &mut [F]) -> BasisWeights<F> {
        debug_assert_eq!(x.len(), self.inputs);
        let n = self.num_rules;
        let w = &mut w[..n];
        // Paired rules are at most MAX_SETS; the grid's ladders are per input.
        let on_ladder = match (self.rules, theta) {
            (RuleBase::Grid, _) => None,
            (RuleBase::Paired, Some(theta)) => self.ladders.paired_weights(x, &theta[..n], w),
            (RuleBase::Paired, None) => {
                self.ladders
                    .paired_weights(x, &[F::zero(); MAX_SETS][..n], w)
            }
        };
        let sums = on_ladder.unwrap_or_else(|| self.direct_weights(x, theta, w));
        let scale = F::one() / sums.w;
        BasisWeights {
            scale,
            theta_phi: sums.theta_w * scale,
        }
    }

    /// The weights of (2.16) by the formula: one exponential per set (the grid's, normalised
    /// per input, already sum to one; a grid input with evenly spaced sets takes its ladder).
    #[inline(never)]
    fn direct_weights(&self, x: &[F], theta: Option<&[F]>, phi: &mut [F]) -> Sums<F> {
        let n = self.num_rules;
        let mut ex = [F::zero(); MAX_SETS];
        let w = match self.rules {
            RuleBase::Paired => {
                let mut ex_sum = [F::zero(); MAX_SETS];
                for (i, &xi) in x.iter().enumerate().take(self.inputs) {
                    self.exponents(i, xi, &mut ex);
                    for j in 0..n {
                        ex_sum[j] = ex_sum[j] + ex[j];
                    }
                }
                let max = ex_sum[..n].iter().fold(F::neg_infinity(), |m, &a| m.max(a));
                let mut total = F::zero();
                for j in 0..n {
                    let w = (ex_sum[j] - max).exp();
                    phi[j] = w;
                    total = total + w;
                }
                total
            }
            RuleBase::Grid => {
                // Separable: φ is the outer product of each input's normalised memberships.
                phi[0] = F::one();
                let mut len = 1;
                for (i, &xi) in x.iter().enumerate().take(self.inputs) {
                    let k = self.sets[i];
                    let total = self
                        .ladders
                        .input_weights(i, xi, &mut ex[..k])
                        .unwrap_or_else(|| {
                            let max = self.exponents(i, xi, &mut ex);
                            let mut total = F::zero();
                            for a in ex[..k].iter_mut() {
                                *a = (*a - max).exp();
                                total = total + *a;
                            }
                            total
                        });
                    let inv = F::one() / total;
                    // Expand in place from the back so earlier entries are read before written.
                    for r in (0..len).rev() {
                        let base = phi[r];
                        for j in (0..k).rev() {
                            phi[r * k + j] = base * ex[j] * inv;
                        }
                    }
                    len *= k;
                }
                F::one()
            }
        };
        let theta_w = theta.map_or(F::zero(), |t| {
            t[..n]
                .iter()
                .zip(&phi[..n])
                .fold(F::zero(), |acc, (&th, &p)| acc + th * p)
        });
        Sums { w, theta_w }
    }
}

/// What [`GaussianBasis::eval_weights`] returns with the weights $w$: $\varphi = $ `scale` $\cdot\, w$.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BasisWeights<F> {
    /// $1/\sum_j w_j$.
    pub scale: F,
    /// $\hat\theta^T\varphi$.
    pub theta_phi: F,
}

#[cfg(test)]
mod tests {
    use super::super::test_support::direct_paired;
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn paper_basis_matches_the_direct_formula() {
        let b = GaussianBasis::<f64>::paper(2, RuleBase::Paired).unwrap();
        assert_eq!(b.num_rules(), 11);
        let mut phi = [0.0; 11];
        for x in [[0.0, 0.0], [5.0, 0.2], [-3.3, 2.7], [1.0, -4.0]] {
            b.eval(&x, &mut phi);
            let d = direct_paired(&x);
            for (a, b) in phi.iter().zip(d) {
                assert!((a - b).abs() < 1e-12 * (1.0 + b.abs()), "{x:?}");
            }
        }
    }

    #[test]
    fn grid_matches_direct_product() {
        let b = GaussianBasis::<f64>::paper(2, RuleBase::Grid).unwrap();
        assert_eq!(b.num_rules(), 121);
        let x = [0.7, -1.9];
        let mut phi = [0.0; 121];
        b.eval(&x, &mut phi);
        let mut w = [0.0; 121];
        for j1 in 0..11 {
            for j2 in 0..11 {
                let m1 = (-(x[0] - (j1 as f64 - 5.0)).powi(2) / 2.0).exp();
                let m2 = (-(x[1] - (j2 as f64 - 5.0)).powi(2) / 2.0).exp();
                w[j1 * 11 + j2] = m1 * m2;
            }
        }
        let s: f64 = w.iter().sum();
        for (a, b) in phi.iter().zip(w) {
            assert!((a - b / s).abs() < 1e-14);
        }
    }

    #[test]
    fn far_from_every_centre_there_is_no_nan() {
        // Every membership underflows to 0 in f64 here; the naive formula would give 0/0.
        let b = GaussianBasis::<f64>::paper(2, RuleBase::Paired).unwrap();
        let mut phi = [0.0; 11];
        b.eval(&[1e3, -1e3], &mut phi);
        assert!(phi.iter().all(|p| p.is_finite()));
        assert!((phi.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        assert!(direct_paired(&[1e3, -1e3]).iter().all(|p| p.is_nan()));
    }

    #[test]
    fn per_input_sets_and_validation() {
        let c0 = [-1.0, 0.0, 1.0];
        let c1 = [-2.0, 2.0];
        let b =
            GaussianBasis::<f64>::new(&[&c0, &c1], &[&[0.5], &[1.0, 2.0]], RuleBase::Grid).unwrap();
        assert_eq!(b.num_rules(), 6);
        assert!(
            GaussianBasis::<f64>::new(&[&c0, &c1], &[&[0.5], &[1.0]], RuleBase::Paired).is_err()
        );
        assert!(GaussianBasis::<f64>::new(&[&c0], &[&[0.0]], RuleBase::Paired).is_err());
        assert!(GaussianBasis::<f64>::new(&[&c0], &[&[1.0, 1.0]], RuleBase::Paired).is_err());
        assert!(GaussianBasis::<f64>::paper(9, RuleBase::Paired).is_err());
    }

    #[test]
    fn weights_scaled_are_the_basis_and_theta_phi_its_dot_product() {
        let b = GaussianBasis::<f64>::paper(2, RuleBase::Paired).unwrap();
        let theta: [f64; 11] = core::array::from_fn(|j| 0.1 * j as f64 - 0.4);
        let (mut w, mut phi) = ([0.0; 11], [0.0; 11]);
        let x = [1.3, -0.6];
        let bw = b.eval_weights(&x, &theta, &mut w);
        b.eval(&x, &mut phi);
        for j in 0..11 {
            assert!((w[j] * bw.scale - phi[j]).abs() < 1e-15);
        }
        let dot: f64 = theta.iter().zip(&phi).map(|(t, p)| t * p).sum();
        assert!((bw.theta_phi - dot).abs() < 1e-14);
    }

    proptest! {
        #[test]
        fn sums_to_one_and_is_finite(x0 in proptest::num::f64::NORMAL | proptest::num::f64::ZERO, x1 in proptest::num::f64::NORMAL, grid in any::<bool>()) {
            let rules = if grid { RuleBase::Grid } else { RuleBase::Paired };
            let b = GaussianBasis::<f64>::paper(2, rules).unwrap();
            let mut phi = [0.0; 121];
            let phi = &mut phi[..b.num_rules()];
            b.eval(&[x0, x1], phi);
            prop_assert!(phi.iter().all(|p| p.is_finite() && *p >= 0.0 && *p <= 1.0));
            prop_assert!((phi.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        }
    }
}
