//! # ppctl-core: prescribed-performance control, allocation-free
//!
//! The control system of Huo & Xiang, *Finite-time transient control of uncertain nonlinear
//! systems based on prescribed performance and disturbance observer*, built from its pieces,
//! plus the baseline it compares against (Qiu et al.) and the seven controllers an engineer
//! would pick instead (low-complexity PPC, funnel control, ADRC, sliding mode, super-twisting,
//! PID, barrier-Lyapunov backstepping). `no_std`, no heap, generic over the float type
//! ([`Real`]: `f64` or `f32`).
//!
//! ## A guided tour
//!
//! The plant (2.1) is a chain $\dot\xi_i = \xi_{i+1}$, $\dot\xi_n = f(t,\xi) + u_\mu + d(t)$ whose
//! actuator has a dead-zone: $u_\mu = m\mu + \Delta\mu$ ([`actuator::DeadZone`], (2.2)–(2.4)).
//! The controller keeps the tracking error $e = \xi_1 - \xi_d$ inside a funnel:
//!
//! | equation | what | type |
//! |---|---|---|
//! | (2.8), (2.9), (2.13) | finite-time performance function of order $m$ | [`funnel::PolynomialFunnel`] |
//! | (4.3), §8 | Qiu's fractional-power bound | [`funnel::FractionalFunnel`] |
//! | — | classical exponential bound | [`funnel::ExponentialFunnel`] |
//! | (2.11), (2.12) | log-type transformation $s_1 = \ln\frac{\nu}{1-\nu}$ | [`funnel::LogTransform`] |
//! | (4.3), §8 | tan-type transformation $s_1 = \tan\frac{\pi e}{2q}$ | [`funnel::TanTransform`] |
//! | (2.14)–(2.16), (4.4) | Gaussian fuzzy basis $\varphi(\xi)$ | [`fuzzy::GaussianBasis`] |
//! | (2.17)–(2.19) | fixed-time disturbance observer, adaptive law | [`observer::FixedTimeObserver`] |
//! | (4.3) | Qiu's nonlinear disturbance observer | [`observer::NonlinearObserver`] |
//! | (2.7) | first-order command filter | [`filter::FirstOrderFilter`] |
//! | (3.1)–(3.7) | the proposed backstepping controller, any $n \ge 2$ | [`controller::ProposedController`] |
//! | (4.3) | Qiu's controller, $n = 2$ | [`controller::QiuController`] |
//! | — | low-complexity PPC (Bechlioulis & Rovithakis 2014) | [`controller::LowComplexityController`] |
//! | — | funnel control (Berger, Lê & Reis 2018), with [`jet::Jet`] for its derivatives | [`controller::FunnelController`] |
//! | — | linear ADRC with an extended state observer (Gao 2003) | [`controller::AdrcController`] |
//! | — | sliding mode with a boundary layer, super-twisting | [`controller::SlidingModeController`], [`controller::SuperTwistingController`] |
//! | — | PID, filtered derivative, back-calculation anti-windup | [`controller::PidController`] |
//! | — | backstepping on a barrier Lyapunov function whose edges are the funnel's (Tee, Ren & Ge 2011) | [`controller::BarrierLyapunovController`] |
//! | (2.17), (4.3) | $\operatorname{sig}^a(x)$ | [`sig::sig`] |
//!
//! Every controller implements [`controller::Controller`]: its internal state lives in a slice
//! you own; [`evaluate_into`](controller::Controller::evaluate_into) is the law, writing $\mu$
//! with the terms that made it into an output you own and the state's derivative into a rate
//! slice, so a simulator integrates plant and controller together;
//! [`evaluate`](controller::Controller::evaluate) returns the terms by value;
//! [`control`](controller::Controller::control) gives $\mu$ alone, for an integrator or a
//! real-time loop (the terms it does not return are not kept);
//! [`step`](controller::Controller::step) is the sampled-data form. None of them allocates.
//!
//! ```
//! use ppctl_core::controller::{Controller, ProposedController, Reference};
//! let ctrl = ProposedController::<f64>::paper(15.0)?;
//! let x = [5.0, 0.2];
//! let r = Reference::new(0.0, 1.0);
//! let mut z = [0.0; 13];
//! let mut dz = [0.0; 13];
//! ctrl.initial_state(0.0, &x, r, &mut z)?;
//! let out = ctrl.evaluate(0.0, &x, r, &z, &mut dz)?;
//! assert!(out.mu.is_finite() && out.error.s.abs() < 1e-12);
//! # Ok::<(), ppctl_core::CoreError>(())
//! ```
//!
//! Constructors validate every parameter and name the one that is wrong
//! ([`CoreError::InvalidParameter`]); leaving the funnel is [`CoreError::FunnelViolated`],
//! never a NaN.
#![cfg_attr(not(feature = "std"), no_std)]

pub mod actuator;
pub mod controller;
mod error;
pub mod filter;
pub mod funnel;
pub mod fuzzy;
pub mod jet;
pub mod observer;
mod real;
pub mod sig;
#[cfg(test)]
mod test_support;

pub use error::{CoreError, Quantity, Requirement, Stage, Time};
pub use real::Real;
