//! Synthetic runs that the figures' tests draw: the paper's columns, an error inside its
//! funnel, and a scratch folder to write into.

use std::f64::consts::PI;
use std::path::PathBuf;

use ppctl_sim::record::Trajectory;

const COLUMNS: [&str; 11] = [
    "t", "x1", "x2", "yd", "e", "lower", "upper", "mu", "u", "fbar", "fhat",
];

/// The quadratic performance function (2.8)–(2.9).
fn h(t: f64, a0: f64, a_inf: f64, ts: f64) -> f64 {
    if t < ts {
        a_inf + (a0 - a_inf) * (1.0 - t / ts).powi(2)
    } else {
        a_inf
    }
}

/// Qiu's funnel half-width $q(t)$ with the values of Section 4.
fn q(t: f64, ts: f64) -> f64 {
    let (l, q0, q_inf) = (10.0 / 13.0, 5.9f64, 0.05);
    let w = q0.powf(l) / (l * ts);
    if t < ts {
        (q0.powf(l) - l * w * t).powf(1.0 / l) + q_inf
    } else {
        q_inf
    }
}

/// A run over 0–30 s sampled every 0.01 s whose error stays inside its funnel; `qiu`
/// chooses the bounds $\mp q$ and a chattering input.
pub(super) fn synthetic(ts: f64, qiu: bool) -> Trajectory {
    let mut tr = Trajectory::new(COLUMNS);
    for i in 0..=3000 {
        let t = f64::from(i) * 0.01;
        let (lower, upper) = if qiu {
            (-q(t, ts), q(t, ts))
        } else {
            (h(t, 3.6, -0.05, ts), h(t, 6.4, 0.05, ts))
        };
        let (mid, half) = (0.5 * (lower + upper), 0.5 * (upper - lower));
        let e = if qiu {
            0.84 * upper * (1.3 * t).cos()
        } else {
            mid + 0.5 * half * (1.3 * t).sin()
        };
        let yd = t.sin();
        let x1 = yd + e;
        let x2 = t.cos();
        let u = if qiu {
            30.0 * (157.0 * t).sin().signum() + 5.0 * t.sin()
        } else {
            8.0 * t.cos() + 20.0 * (-t).exp()
        };
        let fbar = -2.0 * x2 - 10.0 * x1.sin() + 3.0 * (2.0 * PI * t).sin();
        let fhat = if qiu {
            fbar + 2.0 * (40.0 * t).sin()
        } else {
            fbar * (1.0 - (-5.0 * t).exp())
        };
        tr.push(&[t, x1, x2, yd, e, lower, upper, u / 5.0, u, fbar, fhat]);
    }
    tr
}

/// `tr` without its column `drop`.
pub(super) fn without(tr: &Trajectory, drop: &str) -> Trajectory {
    let keep: Vec<&str> = tr
        .names()
        .iter()
        .map(String::as_str)
        .filter(|&c| c != drop)
        .collect();
    let mut out = Trajectory::new(keep.iter().copied());
    for i in 0..tr.len() {
        let row: Vec<f64> = keep.iter().map(|c| tr.column(c).unwrap()[i]).collect();
        out.push(&row);
    }
    out
}

/// An empty folder of this process for the test `name`.
pub(super) fn scratch_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("ppctl-figures-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn synthetic_errors_stay_inside_their_funnels() {
        for tr in [
            synthetic(10.0, true),
            synthetic(15.0, false),
            synthetic(3.0, false),
        ] {
            let (e, lo, up) = (
                tr.column("e").unwrap(),
                tr.column("lower").unwrap(),
                tr.column("upper").unwrap(),
            );
            assert!((0..tr.len()).all(|i| lo[i] < e[i] && e[i] < up[i]));
        }
    }
}
