//! The prescribed funnel: performance functions that bound the tracking error, (2.8)–(2.13)
//! and Qiu's (4.3), and the transformations (2.11)–(2.12) that turn the constraint
//! $h_{low}(t) < e(t) < h_{up}(t)$ into an unconstrained variable $s_1$.

mod performance;
mod transform;

pub use performance::{
    Bound, ExponentialFunnel, FractionalFunnel, Performance, PerformanceFunction, PolynomialFunnel,
};
pub use transform::{ErrorTransform, Funnel, LogTransform, TanTransform, TransformedError};
