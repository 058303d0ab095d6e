//! The Gaussian fuzzy basis $\varphi(\xi)$ of (2.14)–(2.16) with memberships (4.4).
//!
//! Each input $\xi_i$ has sets $\mu_{ij}(\xi_i) = \exp\!\big(-(\xi_i - c_{ij})^2 / (2 w_{ij}^2)\big)$;
//! the paper's (4.4) is centres $-5, \dots, 5$ and width 1. A rule's firing strength is the
//! product of one set per input; the basis normalises them (EQUATIONS.md §4, **choice**):
//!
//! $$\varphi_r(\xi) = \frac{\prod_i \mu_{i,j_r(i)}(\xi_i)}{\sum_k \prod_i \mu_{i,j_k(i)}(\xi_i)}$$
//!
//! [`RuleBase::Paired`]: rule $r$ takes the $r$-th set of every input (11 rules in the paper).
//! [`RuleBase::Grid`]: every combination ($\prod_i$ sets rules).
//!
//! The exponents are shifted by their maximum before exponentiating, so far from every centre
//! the basis is still finite and sums to one (no 0/0).
//!
//! **Evenly spaced sets cost one exponential, not one per set.** When every input's sets have
//! one width and centres $c_{ij} = c_{i0} + j\Delta_i$ (the paper's (4.4)), the exponent of
//! rule $j$ (paired rules) is a concave quadratic in $j$,
//! $E_j = \sum_i a_i (\xi_i - c_{ij})^2 = E_{j^*} + k\,g + k(k-1)\,C$ at $j = j^* + k$, with
//! $a_i = -1/(2w_i^2)$ and $C = \sum_i a_i \Delta_i^2 < 0$. Relative to the rule $j^*$ nearest
//! to $\xi$ the weights are therefore products of ratios in geometric progression,
//! $$w_{j^*} = 1,\qquad w_{j^*+k+1} = w_{j^*+k}\, r_k,\qquad r_0 = e^{g},\quad r_{k+1} = q\,r_k,\quad q = e^{2C},$$
//! with $q$ precomputed. Upwards $g = E_{j^*+1} - E_{j^*}$, downwards
//! $g' = E_{j^*-1} - E_{j^*}$, and $g + g' = 2C$, so the downward $e^{g'} = q / e^{g}$: one
//! exponential and one division for the whole basis (two exponentials when $q$ or $e^g$ is
//! below the smallest normal number, where the division would lose the value). Every ratio
//! is at most one, so far from every centre weights underflow to zero one by one, but
//! $w_{j^*} = 1$ keeps the sum at least one: no overflow, no 0/0. (The full grid does the same
//! per input.) Other sets, or an input beyond the clamp distance below, take the direct route.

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
/// | rule base | `rules` | EQUATIONS.md §4 (choice) |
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
    /// The spacing of each input's sets, meaningful where `input_ladders[i]` is `Some`.
    even: [EvenSets<F>; MAX_INPUTS],
    /// The ladder of each evenly spaced input on its own (grid rules).
    input_ladders: [Option<Ladder<F>>; MAX_INPUTS],
    /// The ladder of all inputs together (paired rules, every input evenly spaced).
    paired_ladder: Option<Ladder<F>>,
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
    /// The inputs within the clamp distance of every centre: $[c_{max} - d, c_{min} + d]$.
    within: (F, F),
}

/// What the one-exponential evaluation of evenly spaced sets precomputes (module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Ladder<F> {
    /// $1/C$, with $C = \sum_i a_i \Delta_i^2 < 0$ the curvature of $E_j$ in $j$.
    inv_curvature: F,
    /// $q = e^{2C}$, the factor between consecutive ratios.
    q: F,
    /// $q$ is at least the smallest normal number, so $q / e^g$ keeps its precision.
    q_is_normal: bool,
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
            even: [EvenSets::default(); MAX_INPUTS],
            input_ladders: [None; MAX_INPUTS],
            paired_ladder: None,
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
        let mut all_even = true;
        for i in 0..inputs {
            match basis.even_sets(i) {
                Some(even) => {
                    basis.even[i] = even;
                    basis.input_ladders[i] = basis.ladder(i..i + 1);
                }
                None => all_even = false,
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
                basis.paired_ladder = if all_even {
                    basis.ladder(0..inputs)
                } else {
                    None
                };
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

    /// The spacing of input `i` if its sets are $c_j = c_0 + j\Delta$ (to a few ulps) with one
    /// width, and at least two of them.
    fn even_sets(&self, i: usize) -> Option<EvenSets<F>> {
        let k = self.sets[i];
        if k < 2 {
            return None;
        }
        let (c, a) = (&self.centres[i], self.neg_half_inv_w2[i][0]);
        let step = (c[k - 1] - c[0]) / F::lit((k - 1) as f64);
        let slack = F::lit(4.0) * F::epsilon();
        let even = (0..k).all(|j| {
            let jf = F::lit(j as f64);
            let off = c[j] - (c[0] + jf * step);
            off.abs() <= slack * (c[0].abs() + jf * step.abs()) && self.neg_half_inv_w2[i][j] == a
        });
        let d = self.max_distance[i][0];
        (even && step != F::zero()).then_some(EvenSets {
            c0: c[0],
            step,
            a_step: a * step,
            within: (c[0].max(c[k - 1]) - d, c[0].min(c[k - 1]) + d),
        })
    }

    /// The ladder of `inputs` taken together (each evenly spaced), if no sum of the
    /// evaluation can overflow: every term is at most $|a_i\Delta_i|(|\Delta_i| + 2d_i)$, $d_i$
    /// the clamp distance.
    fn ladder(&self, inputs: core::ops::Range<usize>) -> Option<Ladder<F>> {
        let (mut curvature, mut bound) = (F::zero(), F::zero());
        for i in inputs {
            let e = &self.even[i];
            curvature = curvature + e.a_step * e.step;
            bound = bound + e.a_step.abs() * (e.step.abs() + F::lit(2.0) * self.max_distance[i][0]);
        }
        let (q, inv_curvature) = ((F::lit(2.0) * curvature).exp(), F::one() / curvature);
        (bound.is_finite() && curvature < F::zero() && inv_curvature.is_finite()).then_some(
            Ladder {
                inv_curvature,
                q,
                q_is_normal: q >= F::min_positive_value(),
            },
        )
    }

    /// Weights $w_j = e^{E_j - E_{j^*}}$ of the rules of a ladder over the inputs `x` with sets
    /// `even` (all inputs, paired; one input, grid) into `out`, one per rule, with
    /// $\sum_j w_j$ and $\sum_j \theta_j w_j$; `None` if some input lies beyond its clamp
    /// distance (or is NaN): the direct route's case.
    #[inline(always)]
    fn ladder_weights(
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
        // up + down = 2C: the downward ratio is q / e^up unless that would divide by (or
        // leave) a subnormal.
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

    /// $\hat\theta^T\varphi(x)$, writing $\varphi$ into `phi` on the way.
    #[inline]
    pub fn eval_dot(&self, x: &[F], theta: &[F], phi: &mut [F]) -> F {
        let w = self.eval_weights(x, theta, phi);
        for p in phi[..self.num_rules].iter_mut() {
            *p = *p * w.scale;
        }
        w.theta_phi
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
    /// $\sum_j\theta_j w_j / \sum_j w_j$: on the ladder that sum is taken as the weights are made,
    /// in registers, rather than read back from memory just written (a store-to-load stall on
    /// the critical path of every control step).
    #[inline(always)]
    fn weights(&self, x: &[F], theta: Option<&[F]>, w: &mut [F]) -> BasisWeights<F> {
        // The inputs counted by `x`: a caller that slices `x` to a constant length gets loops
        // of constant length.
        let inputs = x.len();
        debug_assert_eq!(inputs, self.inputs);
        let n = self.num_rules;
        let w = &mut w[..n];
        let mut on_ladder = None;
        if let Some(ladder) = &self.paired_ladder {
            let even = &self.even[..inputs];
            on_ladder = match theta {
                Some(theta) => Self::ladder_weights(ladder, even, x, &theta[..n], w),
                // Zeros only here: filling them on every call would cost more than the ladder's
                // multiplications.
                None => Self::ladder_weights(ladder, even, x, &[F::zero(); MAX_SETS][..n], w),
            };
        }
        let sums = match on_ladder {
            Some(sums) => sums,
            None => self.other_weights(x, theta, w),
        };
        let scale = F::one() / sums.w;
        BasisWeights {
            scale,
            theta_phi: sums.theta_w * scale,
        }
    }

    /// The weights of [`weights`](Self::weights) for the grid, and for paired rules off
    /// the ladder (the grid's are normalised already: their sum is one).
    #[inline(never)]
    fn other_weights(&self, x: &[F], theta: Option<&[F]>, phi: &mut [F]) -> Sums<F> {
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
                let zeros = [F::zero(); MAX_SETS];
                for (i, &xi) in x.iter().enumerate().take(self.inputs) {
                    let k = self.sets[i];
                    let fast = self.input_ladders[i].as_ref().and_then(|ladder| {
                        let (even, xi) = (&self.even[i..=i], &x[i..=i]);
                        Self::ladder_weights(ladder, even, xi, &zeros[..k], &mut ex[..k])
                    });
                    let total = fast.map(|s| s.w).unwrap_or_else(|| {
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

/// $\sum_j w_j$ and $\sum_j \theta_j w_j$ over a set of weights.
#[derive(Debug, Clone, Copy)]
struct Sums<F> {
    w: F,
    theta_w: F,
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
    use super::*;
    use proptest::prelude::*;

    /// The textbook formula, straight from (4.4), for comparison.
    fn direct_paired(x: &[f64]) -> [f64; 11] {
        let mut w = [0.0; 11];
        for (l, wl) in w.iter_mut().enumerate() {
            let l = (l + 1) as f64;
            *wl = x
                .iter()
                .map(|&v| (-(v + 6.0 - l).powi(2) / 2.0).exp())
                .product();
        }
        let s: f64 = w.iter().sum();
        w.map(|v| v / s)
    }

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

    /// The same basis forced onto the direct route: one `exp` per set, shifted by the maximum.
    fn direct_route(b: &GaussianBasis<f64>) -> GaussianBasis<f64> {
        let mut slow = *b;
        slow.paired_ladder = None;
        slow.input_ladders = [None; MAX_INPUTS];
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
        assert!(paired.paired_ladder.is_some());
        let grid = GaussianBasis::<f64>::paper(3, RuleBase::Grid).unwrap();
        assert!(grid.input_ladders[..3].iter().all(Option::is_some));
        assert!(GaussianBasis::<f32>::paper(2, RuleBase::Paired)
            .unwrap()
            .paired_ladder
            .is_some());
        // Uneven centres, or two widths, fall back to the direct route.
        let uneven = [-1.0, 0.0, 1.5];
        let b = GaussianBasis::<f64>::new(&[&uneven], &[&[1.0]], RuleBase::Paired).unwrap();
        assert!(b.paired_ladder.is_none());
        let c = [-1.0, 0.0, 1.0];
        let b = GaussianBasis::<f64>::new(&[&c], &[&[1.0, 2.0, 1.0]], RuleBase::Paired).unwrap();
        assert!(b.paired_ladder.is_none());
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
                b.paired_ladder.unwrap().q_is_normal,
                normal,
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
