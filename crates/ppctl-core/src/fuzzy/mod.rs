//! The fuzzy logic system (2.14)–(2.16): Gaussian memberships (4.4), product inference and
//! centre-average defuzzification, giving the normalised basis $\varphi(\xi)$ of
//! $\hat\theta^T\varphi(\xi)$.

mod basis;

pub use basis::{BasisWeights, GaussianBasis, RuleBase, MAX_INPUTS, MAX_SETS};
