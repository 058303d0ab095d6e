//! Metrics of a recorded run, computed from the samples (trapezoidal rule for integrals).
//!
//! | key | definition |
//! |---|---|
//! | `max_abs_error_after_ts` | $\max_{t \ge t_s} \lvert e(t)\rvert$ |
//! | `settling_time` | first sample time after which $e$ stays inside the final band for good |
//! | `min_funnel_margin` | $\min_t \min(\nu, 1-\nu)$, the normalised distance to the nearer bound (0.5 = centred) |
//! | `min_funnel_distance` | $\min_t \min(e - h_{low}, h_{up} - e)$ |
//! | `iae`, `ise`, `itae` | $\int\lvert e\rvert$, $\int e^2$, $\int t\lvert e\rvert$ |
//! | `control_total_variation` | $\sum_k \lvert u_{k+1} - u_k\rvert$ (chatter) |
//! | `control_energy` | $\int u_\mu^2$ |
//! | `peak_abs_u` | $\max \lvert u_\mu\rvert$ |
//! | `disturbance_rms_error` | RMS of $\hat f - \bar f$, for a law that estimates $\bar f$ on a plant whose $f$ is known |
//!
//! [`judged`] computes them for a run as every front end reports them: a run that did not keep
//! its funnel ([`Verdict`]) never shows a positive distance or margin, and the metrics of a run
//! that ended early are `partial` (they cover only its seconds).

use crate::closed_loop::{Outcome, Run, Verdict};
use crate::record::Trajectory;
use ppctl_core::Stage;
use serde::Serialize;

/// The metrics of one run. `None` (JSON `null`) where a metric is undefined: no finite
/// preset time, no samples after it, an error that never settles, or no estimate of $\bar f$.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, serde::Deserialize)]
pub struct Metrics {
    /// $\max_{t\ge t_s}|e|$.
    pub max_abs_error_after_ts: Option<f64>,
    /// When $e$ enters the final band for good.
    pub settling_time: Option<f64>,
    /// $\min_t \min(\nu, 1 - \nu)$.
    pub min_funnel_margin: f64,
    /// $\min_t \min(e - h_{low}, h_{up} - e)$.
    pub min_funnel_distance: f64,
    /// $\int |e|\,dt$.
    pub iae: f64,
    /// $\int e^2\,dt$.
    pub ise: f64,
    /// $\int t|e|\,dt$.
    pub itae: f64,
    /// $\sum_k |u_{k+1} - u_k|$ over the samples.
    pub control_total_variation: f64,
    /// $\int u_\mu^2\,dt$.
    pub control_energy: f64,
    /// $\max|u_\mu|$.
    pub peak_abs_u: f64,
    /// $\sqrt{\mathrm{mean}(\hat f - \bar f)^2}$, if the law estimates $\bar f$ (a `fhat` column)
    /// and the plant knows its $f$ (a `fbar` column; a plant FMU's is not known).
    pub disturbance_rms_error: Option<f64>,
    /// The run ended before `t_end`: the integrals, peaks and counts cover only what was
    /// recorded, and must not be ranked against a complete run's.
    #[serde(default)]
    pub partial: bool,
}

impl Metrics {
    /// The metrics' names, as `metrics.json` and a study's runs table write them, in the order
    /// of [`values`](Self::values).
    pub const NAMES: [&'static str; 11] = [
        "max_abs_error_after_ts",
        "settling_time",
        "min_funnel_margin",
        "min_funnel_distance",
        "iae",
        "ise",
        "itae",
        "control_total_variation",
        "control_energy",
        "peak_abs_u",
        "disturbance_rms_error",
    ];

    /// Every metric, in the order of [`NAMES`](Self::NAMES) (`None` where undefined).
    pub fn values(&self) -> [Option<f64>; 11] {
        [
            self.max_abs_error_after_ts,
            self.settling_time,
            Some(self.min_funnel_margin),
            Some(self.min_funnel_distance),
            Some(self.iae),
            Some(self.ise),
            Some(self.itae),
            Some(self.control_total_variation),
            Some(self.control_energy),
            Some(self.peak_abs_u),
            self.disturbance_rms_error,
        ]
    }

    /// The metric called `name` (one of [`NAMES`](Self::NAMES)).
    pub fn get(&self, name: &str) -> Option<f64> {
        let i = Self::NAMES.iter().position(|&n| n == name)?;
        self.values()[i]
    }
}

/// The metrics of `run` as reported: [`compute`] over its trajectory; then, unless `verdict`
/// is `kept`, nothing a run that failed its funnel cannot support:
/// - `min_funnel_distance` and `min_funnel_margin` are at most 0 and at most those of the error
///   that stopped the law on the tracking funnel (never credited with a margin);
/// - `settling_time` is undefined (`None`): the error did not settle into a funnel it left;
/// - `max_abs_error_after_ts` counts the error that stopped the law, when it stopped at or after
///   $t_s$ (that instant is past the last recorded sample of a continuous run);
///
/// and `partial` if it ended early (the integrals and peaks cover only its seconds).
pub fn judged(
    run: &Run,
    verdict: &Verdict,
    ts: Option<f64>,
    band: (f64, f64),
) -> Result<Metrics, MetricsError> {
    let mut m = compute(&run.trajectory, ts, band)?;
    if verdict.outcome != Outcome::Kept {
        let (mut distance, mut margin) = (0.0, 0.0);
        if let Some(v) = verdict.violation.filter(|v| v.stage == Stage::Tracking) {
            distance = v.distance().min(0.0);
            margin = v.margin().min(0.0);
            let at = verdict.ended_at.filter(|&t| ts.is_some_and(|ts| t >= ts));
            if at.is_some() {
                let e = v.value.abs();
                m.max_abs_error_after_ts = Some(m.max_abs_error_after_ts.map_or(e, |m| m.max(e)));
            }
        }
        m.min_funnel_distance = m.min_funnel_distance.min(distance);
        m.min_funnel_margin = m.min_funnel_margin.min(margin);
        m.settling_time = None;
    }
    m.partial = !verdict.outcome.is_complete();
    Ok(m)
}

/// Why metrics could not be computed.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum MetricsError {
    /// A column the metrics need is not recorded.
    #[error("trajectory has no column `{0}`")]
    MissingColumn(&'static str),
    /// Fewer than two samples.
    #[error("trajectory has {0} samples; metrics need at least 2")]
    TooShort(usize),
}

fn trapezoid(t: &[f64], v: impl Fn(usize) -> f64) -> f64 {
    (1..t.len())
        .map(|k| 0.5 * (t[k] - t[k - 1]) * (v(k) + v(k - 1)))
        .sum()
}

/// Computes the metrics of `tr` for preset time `ts` and final band `band = (lower, upper)`.
pub fn compute(
    tr: &Trajectory,
    ts: Option<f64>,
    band: (f64, f64),
) -> Result<Metrics, MetricsError> {
    let col = |name: &'static str| tr.column(name).ok_or(MetricsError::MissingColumn(name));
    let (t, e, lo, up) = (tr.t(), col("e")?, col("lower")?, col("upper")?);
    let u = col("u")?;
    if t.len() < 2 {
        return Err(MetricsError::TooShort(t.len()));
    }
    let max_abs_error_after_ts = ts.and_then(|ts| {
        t.iter()
            .zip(e)
            .filter(|(&ti, _)| ti >= ts)
            .map(|(_, &ei)| ei.abs())
            .reduce(f64::max)
    });
    let inside = |k: usize| e[k] > band.0 && e[k] < band.1;
    let settling_time = match (0..t.len()).rev().find(|&k| !inside(k)) {
        None => Some(t[0]),
        Some(k) if k + 1 < t.len() => Some(t[k + 1]),
        Some(_) => None,
    };
    let mut min_margin = f64::INFINITY;
    let mut min_distance = f64::INFINITY;
    for k in 0..t.len() {
        let d = (e[k] - lo[k]).min(up[k] - e[k]);
        min_distance = min_distance.min(d);
        min_margin = min_margin.min(d / (up[k] - lo[k]));
    }
    // Both the estimate and the true f̄, which needs the plant's f (an FMU's is not known).
    let disturbance_rms_error = tr
        .column("fhat")
        .zip(tr.column("fbar"))
        .map(|(fhat, fbar)| {
            let sq_err: f64 = fhat.iter().zip(fbar).map(|(a, b)| (a - b).powi(2)).sum();
            (sq_err / t.len() as f64).sqrt()
        });
    Ok(Metrics {
        max_abs_error_after_ts,
        settling_time,
        min_funnel_margin: min_margin,
        min_funnel_distance: min_distance,
        iae: trapezoid(t, |k| e[k].abs()),
        ise: trapezoid(t, |k| e[k] * e[k]),
        itae: trapezoid(t, |k| t[k] * e[k].abs()),
        control_total_variation: u.windows(2).map(|w| (w[1] - w[0]).abs()).sum(),
        control_energy: trapezoid(t, |k| u[k] * u[k]),
        peak_abs_u: u.iter().fold(0.0, |m, v| m.max(v.abs())),
        disturbance_rms_error,
        partial: false,
    })
}

#[cfg(test)]
mod tests {

    #[test]
    fn names_and_values_are_the_json_keys_in_order() {
        let m = Metrics {
            max_abs_error_after_ts: Some(1.0),
            settling_time: None,
            min_funnel_margin: 3.0,
            min_funnel_distance: 4.0,
            iae: 5.0,
            ise: 6.0,
            itae: 7.0,
            control_total_variation: 8.0,
            control_energy: 9.0,
            peak_abs_u: 10.0,
            disturbance_rms_error: Some(11.0),
            partial: false,
        };
        let json = serde_json::to_value(m).unwrap();
        let keys: Vec<&str> = json
            .as_object()
            .unwrap()
            .keys()
            .map(String::as_str)
            .filter(|&k| k != "partial")
            .collect();
        let mut names = Metrics::NAMES.to_vec();
        let mut sorted_keys = keys.clone();
        names.sort_unstable();
        sorted_keys.sort_unstable();
        assert_eq!(
            names, sorted_keys,
            "every JSON key is named, and only those"
        );
        for (name, value) in Metrics::NAMES.iter().zip(m.values()) {
            assert_eq!(json[name].as_f64(), value, "{name}");
            assert_eq!(m.get(name), value);
        }
        assert_eq!(m.get("nope"), None);
    }

    use super::*;

    /// e = e^{-t} in a funnel ±(1.5 + t/10), u = sin(2πt), f̂ - f̄ = 0.1.
    fn sample() -> Trajectory {
        let mut tr = Trajectory::new(["t", "e", "lower", "upper", "u", "fbar", "fhat"]);
        for k in 0..=1000 {
            let t = k as f64 * 0.01;
            let w = 1.5 + t / 10.0;
            let u = (2.0 * std::f64::consts::PI * t).sin();
            tr.push(&[t, (-t).exp(), -w, w, u, 1.0, 1.1]);
        }
        tr
    }

    #[test]
    fn known_values() {
        let m = compute(&sample(), Some(5.0), (-0.05, 0.05)).unwrap();
        assert!((m.max_abs_error_after_ts.unwrap() - (-5.0f64).exp()).abs() < 1e-12);
        // e^{-t} < 0.05 once t > ln 20 = 2.9957; first sample after that is 3.00.
        assert!((m.settling_time.unwrap() - 3.0).abs() < 1e-9);
        let iae_exact = 1.0 - (-10.0f64).exp();
        assert!((m.iae - iae_exact).abs() < 1e-4);
        assert!((m.ise - 0.5 * (1.0 - (-20.0f64).exp())).abs() < 1e-4);
        // ∫ t e^{-t} = 1 - 11 e^{-10}.
        assert!((m.itae - (1.0 - 11.0 * (-10.0f64).exp())).abs() < 1e-4);
        // ∫ sin² over 10 whole periods = 5; TV of sin over 10 periods = 40.
        assert!((m.control_energy - 5.0).abs() < 1e-3);
        assert!((m.control_total_variation - 40.0).abs() < 1e-2);
        assert!((m.peak_abs_u - 1.0).abs() < 1e-3);
        assert!((m.disturbance_rms_error.unwrap() - 0.1).abs() < 1e-12);
        // Nearest approach: at t = 0, e = 1 against upper 1.5.
        assert!((m.min_funnel_distance - 0.5).abs() < 1e-12);
        assert!((m.min_funnel_margin - 0.5 / 3.0).abs() < 1e-12);
    }

    #[test]
    fn a_run_that_did_not_keep_its_funnel_is_credited_no_margin() {
        use crate::closed_loop::Run;
        use crate::integrate::IntegrationStats;
        let run = |outcome| Run {
            trajectory: sample(),
            outcome,
            stats: IntegrationStats::default(),
        };
        let band = (-0.05, 0.05);
        let kept = run(Ok(()));
        let m = judged(&kept, &kept.verdict(), Some(5.0), band).unwrap();
        assert_eq!(m, compute(&kept.trajectory, Some(5.0), band).unwrap());
        assert!(!m.partial && m.min_funnel_distance > 0.0);
        // Ended early with e inside throughout: no margin, and partial.
        let failed = run(Err(crate::SimError::TooManySteps {
            t: 10.0,
            max_steps: 1,
        }));
        let m = judged(&failed, &failed.verdict(), Some(5.0), band).unwrap();
        assert!(m.partial);
        assert_eq!((m.min_funnel_distance, m.min_funnel_margin), (0.0, 0.0));
        // Stopped on the tracking funnel: the violation's own distance, below 0.
        let stopped = run(Err(crate::SimError::Core(
            ppctl_core::CoreError::FunnelViolated {
                t: 10.0,
                stage: Stage::Tracking,
                error: 2.7,
                lower: -2.5,
                upper: 2.5,
            },
        )));
        let m = judged(&stopped, &stopped.verdict(), Some(5.0), band).unwrap();
        assert!(
            (m.min_funnel_distance + 0.2).abs() < 1e-12,
            "{}",
            m.min_funnel_distance
        );
        assert!((m.min_funnel_margin + 0.04).abs() < 1e-12);
        // The error that stopped it, past every recorded one, is its largest after t_s; and an
        // error outside its funnel has not settled, whatever the samples before said.
        assert_eq!(m.max_abs_error_after_ts, Some(2.7));
        assert_eq!(m.settling_time, None);
        assert!(compute(&stopped.trajectory, Some(5.0), band)
            .unwrap()
            .settling_time
            .is_some());
    }

    #[test]
    fn a_run_that_stopped_just_outside_its_final_band_does_not_read_as_settled_inside_it() {
        // The case: the last recorded sample inside ±0.02, the instant it stopped at
        // e = 0.020008, outside.
        use crate::closed_loop::Run;
        use crate::integrate::IntegrationStats;
        let mut tr = Trajectory::new(["t", "e", "lower", "upper", "u", "fbar"]);
        for k in 0..=503 {
            let t = k as f64 * 0.01;
            let e = if t < 0.93 { 0.5 * (1.0 - t) } else { 0.01991 };
            tr.push(&[
                t,
                e,
                -0.6 + 0.58 * (t / 5.0).min(1.0),
                0.6 - 0.58 * (t / 5.0).min(1.0),
                0.0,
                0.0,
            ]);
        }
        let run = Run {
            trajectory: tr,
            outcome: Err(crate::SimError::Core(
                ppctl_core::CoreError::FunnelViolated {
                    t: 5.029,
                    stage: Stage::Tracking,
                    error: 0.020008,
                    lower: -0.02,
                    upper: 0.02,
                },
            )),
            stats: IntegrationStats::default(),
        };
        let band = (-0.02, 0.02);
        let raw = compute(&run.trajectory, Some(5.0), band).unwrap();
        assert_eq!(raw.max_abs_error_after_ts, Some(0.01991));
        assert!(raw.settling_time.is_some());
        let m = judged(&run, &run.verdict(), Some(5.0), band).unwrap();
        assert_eq!(m.max_abs_error_after_ts, Some(0.020008));
        assert_eq!(m.settling_time, None);
        assert!(m.partial && m.min_funnel_distance < 0.0);
    }

    #[test]
    fn never_settling_and_no_ts() {
        let m = compute(&sample(), None, (-1e-9, 1e-9)).unwrap();
        assert_eq!(m.settling_time, None);
        assert_eq!(m.max_abs_error_after_ts, None);
        let tr = Trajectory::new(["t", "e"]);
        assert_eq!(
            compute(&tr, None, (0.0, 1.0)),
            Err(MetricsError::MissingColumn("lower"))
        );
    }
}
