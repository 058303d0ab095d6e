//! The baselines' default parameters hold the rule `docs/comparison.md` gives for them: on the
//! paper's case, each baseline's peak $|u_\mu|$ is within 10% of the proposed method's, and
//! the two funnel-based laws (ppc-lc, funnel) keep the funnel.

use ppctl_lab::compare::Comparison;
use ppctl_sim::metrics;

const PAPER: &str = include_str!("../../../../scenarios/paper-proposed.toml");

#[test]
fn each_baseline_spends_the_proposed_methods_peak_effort() {
    let c = Comparison::parse(PAPER, "paper", None, &[]).unwrap();
    let mut peaks = Vec::new();
    for (i, entry) in c.entries.iter().enumerate() {
        let scenario = c.scenario(i).unwrap();
        let mut built = scenario.build().unwrap();
        let run = built.run().unwrap();
        let m =
            metrics::compute(&run.trajectory, built.settling_time(), built.final_band()).unwrap();
        peaks.push((
            entry.name.clone(),
            m.peak_abs_u,
            run.verdict().funnel_left_at,
        ));
    }
    let proposed = peaks[0].1;
    assert_eq!(peaks[0].0, "proposed");
    for (name, peak, left) in &peaks[2..] {
        let ratio = peak / proposed;
        assert!(
            (0.9..=1.1).contains(&ratio),
            "{name}: peak |u| {peak:.3} is {ratio:.3} × the proposed method's {proposed:.3}"
        );
        if name == "ppc-lc" || name == "funnel" {
            assert_eq!(*left, None, "{name} left the funnel");
        }
    }
}
