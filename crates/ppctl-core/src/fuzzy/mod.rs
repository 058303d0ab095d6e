//! The fuzzy logic system (2.14)–(2.16): Gaussian memberships (4.4), product inference and
//! centre-average defuzzification, giving the normalised basis $\varphi(\xi)$ of
//! $\hat\theta^T\varphi(\xi)$.
//!
//! | file | what |
//! |---|---|
//! | `basis.rs` | [`GaussianBasis`]: the sets, the rules, (2.16) by its formula |
//! | `ladder.rs` | the same for evenly spaced sets with one exponential, tested equal |

mod basis;
mod ladder;

pub use basis::{BasisWeights, GaussianBasis, RuleBase, MAX_INPUTS, MAX_SETS};

/// The textbook basis for the tests of this crate.
#[cfg(test)]
pub(crate) mod test_support {
    /// $\varphi(x)$ of the paper's (4.4), paired rules, straight from the formula: memberships
    /// $e^{-(x_i - c_l)^2/2}$, $c_l = l - 6$ for $l = 1..11$, product per rule, normalised.
    pub(crate) fn direct_paired(x: &[f64]) -> [f64; 11] {
        let w = paired_weights(x);
        let s: f64 = w.iter().sum();
        w.map(|v| v / s)
    }

    /// The unnormalised firing strengths of [`direct_paired`].
    pub(crate) fn paired_weights(x: &[f64]) -> [f64; 11] {
        core::array::from_fn(|l| {
            let c = l as f64 - 5.0;
            x.iter().map(|&v| (-(v - c).powi(2) / 2.0).exp()).product()
        })
    }
}
