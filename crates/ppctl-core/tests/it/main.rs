//! The core's integration tests, one binary: the controllers in closed loop on chains they are not
//! told about.
//!
//! One binary per crate, not one per file: each test binary links the crate and all it
//! depends on, so a crate links once. A file here is a module.

mod adrc;
mod common;
mod f32;
mod funnel_control;
mod observer_convergence;
mod pid;
mod ppc_lc;
mod sliding;
