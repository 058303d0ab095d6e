//! Disturbance observers: estimates of the mixed disturbance $\bar f = f + \Delta\mu + d$ of (2.5).
//!
//! | type | equation |
//! |---|---|
//! | [`FixedTimeObserver`] | (2.17)–(2.19), the proposed method |
//! | [`NonlinearObserver`] | Qiu et al. (4.3), EQUATIONS.md §8 |
//!
//! Both keep their state in a slice the caller owns (`[w, θ̂…]` or `[κ̂, θ̂…]`) and work in two
//! calls: `estimate` before the control law is formed (it needs $\hat f$), `rates` after
//! (the observer's own dynamics need $m\mu$). Between the two, `estimate` parks the basis
//! $\varphi(\xi)$ in the rate slice (as weights, with the scale that normalises them), where
//! `rates` turns it into $\dot{\hat\theta}$: no buffer, no allocation, any number of rules.

mod fixed_time;
mod nonlinear;

pub use fixed_time::{FixedTimeEstimate, FixedTimeObserver};
pub use nonlinear::{NonlinearEstimate, NonlinearObserver};
