//! # ppctl-sim: closed-loop simulation of prescribed-performance controllers
//!
//! Plants of the form (2.1), integrators over the whole closed-loop state (plant, filters,
//! observer, weights), a runner that records named signals, and the metrics of a run.
//!
//! | module | what |
//! |---|---|
//! | [`plant`] | the one-link manipulator (4.1), integrator chains with user $f$, a third-order example |
//! | [`integrate`] | explicit Euler, RK4, Dormand–Prince 5(4) with dense output |
//! | [`closed_loop`] | reference, disturbance, actuator, plant and controller as one ODE; the runner |
//! | [`signal`] | references $\xi_d$ with $\dot\xi_d$, disturbances $d(t,\xi)$ |
//! | [`trig`] | the $\sin$ and $\cos$ plants and signals use |
//! | [`expr`] | user expressions $f(t,\xi)$, $d(t,\xi)$, $\xi_d(t)$ with derivatives |
//! | [`sampled`] | the controller at a fixed rate, zero-order hold, seeded measurement noise |
//! | [`record`] | the recorded [`Trajectory`](record::Trajectory) |
//! | [`metrics`] | max error after $t_s$, settling time, funnel margin, IAE/ISE/ITAE, chatter, … |
//! | [`paper`] | the cases of the paper's Section 4 |

pub mod closed_loop;
mod error;
pub mod expr;
pub mod integrate;
pub mod metrics;
pub mod paper;
pub mod plant;
pub mod record;
pub mod sampled;
pub mod signal;
mod stop;
#[doc(hidden)]
pub mod test_support;
pub mod trig;

pub use error::{check_terms, SimError};
pub use stop::{Stop, POLL_STEPS};
