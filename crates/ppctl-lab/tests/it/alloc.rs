//! No heap allocation in a control step of any kind of controller a scenario can name, built
//! as `ppctl compare` builds it; counted by a global allocator (`allocation_counter`).

use allocation_counter::measure;
use ppctl_core::controller::{Controller, Reference, KINDS};
use ppctl_core::funnel::ErrorTransform;
use ppctl_sim::paper::INITIAL_STATE;

/// Every kind of controller a scenario can name, built as `ppctl compare` builds it on the
/// paper's case; states where a funnel-based law finds an inner stage outside its funnel give
/// an error, which allocates no more than a value does.
#[test]
fn a_control_step_of_every_kind_does_not_allocate() {
    let paper = include_str!("../../../../scenarios/paper-proposed.toml");
    let c = ppctl_lab::compare::Comparison::parse(paper, "paper", None, &[]).unwrap();
    let names: Vec<&str> = c.entries.iter().map(|e| e.name.as_str()).collect();
    assert_eq!(names, KINDS);
    for i in 0..c.entries.len() {
        let built = c.scenario(i).unwrap().build().unwrap();
        let cl = &built.closed_loop;
        let ctrl = &cl.controller;
        assert_eq!(ctrl.kind(), c.entries[i].name);
        let n = ctrl.state_len();
        let mut z = vec![0.0; n];
        ctrl.initial_state(0.0, &INITIAL_STATE, cl.reference_at(0.0), &mut z)
            .unwrap();
        let mut rate = vec![0.0; n];
        let references: Vec<Reference<f64>> = (0..100)
            .map(|k| cl.reference_at(0.05 * f64::from(k)))
            .collect();
        let info = measure(|| {
            for (k, &r) in references.iter().enumerate() {
                let t = 0.05 * k as f64;
                let (lo, up) = ctrl.funnel().bounds(t);
                let x = [r.yd + 0.3 * lo.value + 0.7 * up.value, 0.2];
                let out = ctrl.evaluate(t, &x, r, &z, &mut rate);
                let mu = ctrl.control(t, &x, r, &z, &mut rate);
                assert_eq!(out.map(|o| o.mu), mu);
                let _ = ctrl.step(t, &x, r, &mut z, &mut rate, 1e-3);
            }
        });
        assert_eq!(info.count_total, 0, "{}", c.entries[i].name);
    }
}
