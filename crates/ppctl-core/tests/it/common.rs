//! Helpers the core's integration tests share.
#![allow(dead_code)]

use ppctl_core::funnel::{Funnel, LogTransform};

/// The paper's funnel (2.8) with $t_s = 15$ s: $h(t; 3.6, -0.05) < e < h(t; 6.4, 0.05)$.
pub fn paper_funnel() -> Funnel<f64> {
    LogTransform::paper(15.0).unwrap().into()
}
