//! Disturbance observers: estimates of the mixed disturbance $\bar f = f + \Delta\mu + d$ of (2.5).
//!
//! | type | equation |
//! |---|---|
//! | [`FixedTimeObserver`] | (2.17)–(2.19), the proposed method |
//! | [`NonlinearObserver`] | Qiu et al. (4.3), as `docs/method.md` restates it |
//!
//! Both keep their state in a slice the caller owns (`[w, θ̂…]` or `[κ̂, θ̂…]`). `estimate`
//! returns the estimate and writes the adaptive law's $\dot{\hat\theta}$, which needs nothing
//! the control law makes; the one rate that needs $m\mu$ ($\dot w$, $\dot{\hat\kappa}$) is a
//! second method the controller calls once it has $\mu$.

mod fixed_time;
mod nonlinear;

pub use fixed_time::{FixedTimeEstimate, FixedTimeObserver};
pub use nonlinear::{NonlinearEstimate, NonlinearObserver};

use crate::fuzzy::GaussianBasis;
use crate::Real;

/// The fuzzy adaptive law both observers use: writes
/// $\dot{\hat\theta} = g\,\varphi(\xi) - \gamma\hat\theta$ into `theta_rate` and returns
/// $\hat\theta^T\varphi(\xi)$ ((2.19) with $g = -\sigma$; (4.3) with $g = s_n$).
#[inline(always)]
pub(crate) fn adaptive_law<F: Real>(
    basis: &GaussianBasis<F>,
    x: &[F],
    theta: &[F],
    gain: F,
    gamma: F,
    theta_rate: &mut [F],
) -> F {
    let w = basis.eval_weights(x, theta, theta_rate);
    // φ_j = scale · w_j: the scale folded into the gain, one pass over the weights.
    let c = gain * w.scale;
    for (r, &th) in theta_rate.iter_mut().zip(theta) {
        *r = c * *r - gamma * th;
    }
    w.theta_phi
}
