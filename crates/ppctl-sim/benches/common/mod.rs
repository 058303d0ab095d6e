//! What the benches share: the point at which the control laws are timed (`paper.rs`) and
//! their instructions counted (`workload.rs`), so that both measure the same evaluation.

use ppctl_core::controller::{Controller, Reference};

/// The state of the law's benchmark: after t_s, the weights off zero.
pub fn law_point<C: Controller<f64>>(ctrl: &C) -> ([f64; 2], Reference<f64>, [f64; 13]) {
    let mut z = [0.0; 13];
    let r0 = Reference {
        yd: 0.0,
        yd_dot: 1.0,
    };
    ctrl.initial_state(0.0, &[5.0, 0.2], r0, &mut z).unwrap();
    for (j, th) in z[2..].iter_mut().enumerate() {
        *th = 0.1 * j as f64;
    }
    let r = Reference {
        yd: 0.5,
        yd_dot: 0.8,
    };
    ([0.51, 0.7], r, z)
}
