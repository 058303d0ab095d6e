//! Canonical test problems with known solutions, and the one harness every integrator runs
//! through.
//!
//! | problem | equation | solution |
//! |---|---|---|
//! | [`exponential_decay`] | $y' = -y$, $y(0) = 1$ | $e^{-t}$ |
//! | [`harmonic_oscillator`] | $y_1' = y_2$, $y_2' = -y_1$, $y(0) = (1, 0)$ | $(\cos t, -\sin t)$ |
//! | [`logistic`] | $y' = y(1 - y)$, $y(0) = 0.1$ | $1/(1 + 9e^{-t})$ |
//! | [`time_dependent`] | $y' = y\cos t$, $y(0) = 1$ | $e^{\sin t}$ |
//! | [`decoupled`] | decay and [`time_dependent`] side by side | both |
//! | [`relaxation`] | $y' = -50(y - 1.4)$, $y(0) = 0$ (stiff-ish; not in [`smooth`]) | $1.4(1 - e^{-50t})$ |
//! | [`blow_up`] | $y' = y^2$, $y(0) = 1$ | $1/(1 - t)$, singular at $t = 1$ |
//!
//! A [`Fault`] turns any of them into a misbehaving system (rhs error, NaN). [`Ring`], of any
//! dimension and with no closed form, checks that a stepper treats every state length alike.

use super::{integrate, IntegrationStats, Method, OdeSystem};
use crate::SimError;
use ppctl_core::CoreError;

/// How a test system misbehaves.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Fault {
    /// Behaves.
    None,
    /// Returns [`rhs_failure`]`(t)` for $t >$ the value.
    ErrorAfter(f64),
    /// Returns [`rhs_failure`]`(t)` when some $y_i >$ the value.
    ErrorAbove(f64),
    /// Writes NaN into `dy[index]` for $t >$ `t`.
    NanAfter { t: f64, index: usize },
}

/// A test problem: $F$, its exact solution, the interval, and a fault to inject.
#[derive(Debug, Clone)]
pub(crate) struct Problem {
    pub name: &'static str,
    pub t0: f64,
    pub t_end: f64,
    pub y0: Vec<f64>,
    f: fn(f64, &[f64], &mut [f64]),
    exact: fn(f64, &mut [f64]),
    pub fault: Fault,
    /// Calls of `rhs` so far (the harness checks the integrators' counts against it).
    pub rhs_calls: usize,
    /// Calls that returned an error.
    pub rhs_failures: usize,
    /// Latest time `rhs` was called at.
    pub last_t: f64,
}

impl Problem {
    fn new(
        name: &'static str,
        t_end: f64,
        y0: &[f64],
        f: fn(f64, &[f64], &mut [f64]),
        exact: fn(f64, &mut [f64]),
    ) -> Self {
        Self {
            name,
            t0: 0.0,
            t_end,
            y0: y0.to_vec(),
            f,
            exact,
            fault: Fault::None,
            rhs_calls: 0,
            rhs_failures: 0,
            last_t: f64::NAN,
        }
    }

    /// The same problem started at `t0` on its exact solution.
    pub fn starting_at(mut self, t0: f64) -> Self {
        self.y0 = self.exact(t0);
        self.t0 = t0;
        self
    }

    /// The same problem with a fault.
    pub fn with_fault(mut self, fault: Fault) -> Self {
        self.fault = fault;
        self
    }

    /// The exact solution at `t`.
    pub fn exact(&self, t: f64) -> Vec<f64> {
        let mut y = vec![0.0; self.y0.len()];
        (self.exact)(t, &mut y);
        y
    }

    /// Largest component error of `y` against the exact solution at `t`, relative to
    /// $\max(1, |y_{exact}|)$.
    pub fn error(&self, t: f64, y: &[f64]) -> f64 {
        self.exact(t)
            .iter()
            .zip(y)
            .map(|(e, v)| (e - v).abs() / e.abs().max(1.0))
            .fold(0.0, f64::max)
    }
}

impl OdeSystem for Problem {
    fn dim(&self) -> usize {
        self.y0.len()
    }

    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), SimError> {
        self.rhs_calls += 1;
        self.last_t = t;
        let fails = match self.fault {
            Fault::ErrorAfter(tf) => t > tf,
            Fault::ErrorAbove(bound) => y.iter().any(|&v| v > bound),
            Fault::None | Fault::NanAfter { .. } => false,
        };
        if fails {
            self.rhs_failures += 1;
            return Err(rhs_failure(t));
        }
        (self.f)(t, y, dy);
        if let Fault::NanAfter { t: tf, index } = self.fault {
            if t > tf {
                dy[index] = f64::NAN;
            }
        }
        Ok(())
    }
}

/// $y_i' = -(1 + i/10)\,y_{(i+1) \bmod n} + \cos t$, $y_i(0) = 1/(i + 1)$: every entry coupled
/// to the next, so that an entry a stepper mishandles spreads to all.
pub(crate) struct Ring(pub usize);

impl Ring {
    pub fn y0(&self) -> Vec<f64> {
        (0..self.0).map(|i| 1.0 / (i + 1) as f64).collect()
    }
}

impl OdeSystem for Ring {
    fn dim(&self) -> usize {
        self.0
    }

    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), SimError> {
        let n = self.0;
        for i in 0..n {
            dy[i] = -(1.0 + i as f64 / 10.0) * y[(i + 1) % n] + t.cos();
        }
        Ok(())
    }
}

/// The error a faulty test system returns at `t`.
pub(crate) fn rhs_failure(t: f64) -> SimError {
    SimError::Core(CoreError::FunnelViolated {
        t,
        stage: ppctl_core::Stage::Tracking,
        error: 2.0,
        lower: -1.0,
        upper: 1.0,
    })
}

/// $y' = -y$ on $[0, 2]$.
pub(crate) fn exponential_decay() -> Problem {
    Problem::new(
        "exponential decay",
        2.0,
        &[1.0],
        |_, y, dy| dy[0] = -y[0],
        |t, y| y[0] = (-t).exp(),
    )
}

/// $y'' = -y$ as a first-order system on $[0, 10]$.
pub(crate) fn harmonic_oscillator() -> Problem {
    Problem::new(
        "harmonic oscillator",
        10.0,
        &[1.0, 0.0],
        |_, y, dy| {
            dy[0] = y[1];
            dy[1] = -y[0];
        },
        |t, y| {
            y[0] = t.cos();
            y[1] = -t.sin();
        },
    )
}

/// $y' = y(1 - y)$ on $[0, 5]$.
pub(crate) fn logistic() -> Problem {
    Problem::new(
        "logistic",
        5.0,
        &[0.1],
        |_, y, dy| dy[0] = y[0] * (1.0 - y[0]),
        |t, y| y[0] = 1.0 / (1.0 + 9.0 * (-t).exp()),
    )
}

/// $y' = y\cos t$ on $[0, 5]$: checks that stages see their own times.
pub(crate) fn time_dependent() -> Problem {
    Problem::new(
        "time dependent",
        5.0,
        &[1.0],
        |t, y, dy| dy[0] = y[0] * t.cos(),
        |t, y| y[0] = t.sin().exp(),
    )
}

/// $y_0' = -y_0$, $y_1' = y_1 \cos t$ on $[0, 5]$: components on different scales that do not
/// mix (a NaN in one stays there).
pub(crate) fn decoupled() -> Problem {
    Problem::new(
        "decoupled",
        5.0,
        &[1.0, 1.0],
        |t, y, dy| {
            dy[0] = -y[0];
            dy[1] = y[1] * t.cos();
        },
        |t, y| {
            y[0] = (-t).exp();
            y[1] = t.sin().exp();
        },
    )
}

/// $y' = -50(y - 1.4)$ on $[0, 1]$: a fast approach from below to 1.4, which a large explicit
/// step overshoots.
pub(crate) fn relaxation() -> Problem {
    Problem::new(
        "relaxation",
        1.0,
        &[0.0],
        |_, y, dy| dy[0] = -50.0 * (y[0] - 1.4),
        |t, y| y[0] = 1.4 * (1.0 - (-50.0 * t).exp()),
    )
}

/// $y' = y^2$ on $[0, 2]$: the solution blows up at $t = 1$.
pub(crate) fn blow_up() -> Problem {
    Problem::new(
        "blow up",
        2.0,
        &[1.0],
        |_, y, dy| dy[0] = y[0] * y[0],
        |t, y| y[0] = 1.0 / (1.0 - t),
    )
}

/// Every smooth problem (all but [`blow_up`]).
pub(crate) fn smooth() -> Vec<Problem> {
    vec![
        exponential_decay(),
        harmonic_oscillator(),
        logistic(),
        time_dependent(),
        decoupled(),
    ]
}

/// One method with the error bound it must meet on every smooth problem.
pub(crate) fn methods_with_bounds() -> Vec<(Method, f64)> {
    vec![
        (Method::Euler { dt: 1e-3 }, 1e-2),
        (Method::Rk4 { dt: 1e-2 }, 1e-8),
        (Method::Dopri5(super::Dopri5Settings::default()), 1e-6),
    ]
}

/// What [`solve`] recorded.
#[derive(Debug, Clone)]
pub(crate) struct Solution {
    /// `(t_k, y(t_k))` as handed to `on_sample`.
    pub samples: Vec<(f64, Vec<f64>)>,
    pub stats: IntegrationStats,
}

impl Solution {
    /// Largest [`Problem::error`] over the samples.
    pub fn max_error(&self, p: &Problem) -> f64 {
        self.samples
            .iter()
            .map(|(t, y)| p.error(*t, y))
            .fold(0.0, f64::max)
    }

    /// [`Problem::error`] of the last sample.
    pub fn final_error(&self, p: &Problem) -> f64 {
        let (t, y) = self.samples.last().expect("t0 is always sampled");
        p.error(*t, y)
    }
}

/// Runs `method` on `p` over its interval, recording every sample.
pub(crate) fn solve(
    p: &mut Problem,
    method: Method,
    sample_interval: f64,
) -> Result<Solution, SimError> {
    let mut samples = Vec::new();
    let (t0, t_end, y0) = (p.t0, p.t_end, p.y0.clone());
    let stats = integrate(method, p, t0, &y0, t_end, sample_interval, |t, y, _| {
        samples.push((t, y.to_vec()));
        Ok(())
    })?;
    Ok(Solution { samples, stats })
}

/// Error at `t_end` (sampled once, at the end).
pub(crate) fn final_error(p: &Problem, method: Method) -> f64 {
    let mut p = p.clone();
    let whole = p.t_end - p.t0;
    let s =
        solve(&mut p, method, whole).unwrap_or_else(|e| panic!("{} with {method:?}: {e}", p.name));
    assert_eq!(s.samples.len(), 2, "{}: t0 and t_end", p.name);
    s.final_error(&p)
}

/// Slope of the least-squares line through $(\ln dt, \ln \mathrm{err})$: the observed order.
pub(crate) fn observed_order(p: &Problem, dts: &[f64], method: impl Fn(f64) -> Method) -> f64 {
    let points: Vec<(f64, f64)> = dts
        .iter()
        .map(|&dt| (dt.ln(), final_error(p, method(dt)).ln()))
        .collect();
    let n = points.len() as f64;
    let mx = points.iter().map(|p| p.0).sum::<f64>() / n;
    let my = points.iter().map(|p| p.1).sum::<f64>() / n;
    let sxy: f64 = points.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let sxx: f64 = points.iter().map(|p| (p.0 - mx) * (p.0 - mx)).sum();
    sxy / sxx
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_solutions_solve_their_equations() {
        // Central difference of the exact solution against F at a few interior times.
        let mut all = smooth();
        all.extend([relaxation(), blow_up()]);
        for mut p in all {
            for &t in &[0.05, 0.1, 0.4, 0.7, 0.9] {
                let d = 1e-6;
                let (yp, ym, y) = (p.exact(t + d), p.exact(t - d), p.exact(t));
                let mut f = vec![0.0; y.len()];
                p.rhs(t, &y, &mut f).unwrap();
                for i in 0..y.len() {
                    let fd = (yp[i] - ym[i]) / (2.0 * d);
                    assert!(
                        (fd - f[i]).abs() < 1e-6 * f[i].abs().max(1.0),
                        "{} at {t}",
                        p.name
                    );
                }
            }
            assert_eq!(p.exact(p.t0), p.y0, "{}: initial value", p.name);
        }
    }

    #[test]
    fn faults_fire_where_asked() {
        let mut p = exponential_decay().with_fault(Fault::NanAfter { t: 1.0, index: 0 });
        let mut dy = [0.0];
        p.rhs(1.0, &[1.0], &mut dy).unwrap();
        assert_eq!(dy, [-1.0]);
        p.rhs(1.5, &[1.0], &mut dy).unwrap();
        assert!(dy[0].is_nan());
        let mut p = exponential_decay().with_fault(Fault::ErrorAbove(1.5));
        assert!(p.rhs(0.0, &[1.5], &mut dy).is_ok());
        assert_eq!(p.rhs(0.0, &[1.6], &mut dy), Err(rhs_failure(0.0)));
        assert_eq!((p.rhs_calls, p.rhs_failures), (2, 1));
    }
}
