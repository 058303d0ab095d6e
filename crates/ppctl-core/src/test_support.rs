//! Helpers the crate's unit tests share.

use crate::funnel::{Funnel, LogTransform};

/// The paper's funnel (2.8) with $t_s = 15$ s.
pub(crate) fn paper_funnel() -> Funnel<f64> {
    LogTransform::paper(15.0).unwrap().into()
}

/// $a = b$ to $10^{-11}$ relative to $b$ (a hand evaluation against the law).
pub(crate) fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-11 * b.abs().max(1e-300)
}

/// $a = b$ to $10^{-11}$ relative to $1 + |b|$ (for terms that may be zero).
pub(crate) fn close_or_small(a: f64, b: f64) -> bool {
    (a - b).abs() < 1e-11 * (1.0 + b.abs())
}
