//! The Dormand–Prince 5(4) embedded Runge–Kutta method with step-size control and dense output.
//!
//! Seven stages $k_i = F\big(t_n + c_i h,\ y_n + h\sum_{j<i} a_{ij} k_j\big)$, the fifth-order
//! solution $y_{n+1} = y_n + h\sum_j b_j k_j$ (with $b_j = a_{7j}$, so $k_7 = F(t_{n+1}, y_{n+1})$
//! is the next step's $k_1$: *first same as last*) and the error estimate
//! $\varepsilon_i = h\sum_j e_j k_{j,i}$, $e_j = b_j - \hat b_j$ against the embedded
//! fourth-order solution. Coefficients (Hairer, Nørsett & Wanner, *Solving ODEs I*, Table II.5.2;
//! also `dopri5.f`): rows are $a_{ij}$, the seventh is also $b_j$, the last is $e_j$:
//!
//! | $c_i$ | $j = 1$ | $j = 2$ | $j = 3$ | $j = 4$ | $j = 5$ | $j = 6$ |
//! |---|---|---|---|---|---|---|
//! | $0$ | | | | | | |
//! | $\frac15$ | $\frac15$ | | | | | |
//! | $\frac3{10}$ | $\frac3{40}$ | $\frac9{40}$ | | | | |
//! | $\frac45$ | $\frac{44}{45}$ | $-\frac{56}{15}$ | $\frac{32}9$ | | | |
//! | $\frac89$ | $\frac{19372}{6561}$ | $-\frac{25360}{2187}$ | $\frac{64448}{6561}$ | $-\frac{212}{729}$ | | |
//! | $1$ | $\frac{9017}{3168}$ | $-\frac{355}{33}$ | $\frac{46732}{5247}$ | $\frac{49}{176}$ | $-\frac{5103}{18656}$ | |
//! | $1$ | $\frac{35}{384}$ | $0$ | $\frac{500}{1113}$ | $\frac{125}{192}$ | $-\frac{2187}{6784}$ | $\frac{11}{84}$ |
//! | $e_j$ | $\frac{71}{57600}$ | $0$ | $-\frac{71}{16695}$ | $\frac{71}{1920}$ | $-\frac{17253}{339200}$ | $\frac{22}{525}$, $e_7 = -\frac1{40}$ |
//!
//! **Error norm** (RMS): $\lVert \varepsilon \rVert = \sqrt{\frac1n \sum_i
//! \big(\varepsilon_i / (a_{tol} + r_{tol} \max(|y_{n,i}|, |y_{n+1,i}|))\big)^2}$; a step is
//! accepted when it is $\le 1$.
//!
//! **Step-size control** (Hairer's `dopri5.f`, with Lund stabilisation $\beta = 0.04$):
//! $h_{new} = h / \mathrm{clamp}\big(\lVert\varepsilon\rVert^{1/5 - 0.75\beta}
//! \lVert\varepsilon_{old}\rVert^{-\beta} / 0.9,\ \tfrac1{10},\ 5\big)$, i.e. the step changes by a
//! factor in $[0.2, 10]$ with safety $0.9$; after a rejection the step does not grow. A step
//! whose stages make the right-hand side fail (or go non-finite) is retried with $h/4$.
//!
//! **Dense output**: Hairer's fourth-order continuous extension, built on request from the last
//! accepted step's stages ([`Dopri5::dense_output`], in `dopri5/dense.rs`).

mod dense;
mod tableau;

use super::{axpy, check_finite, Advance, OdeSystem};
use crate::integrate::{Dopri5Settings, IntegrationStats};
use crate::SimError;
use tableau::*;

/// Safety factor of the step-size controller.
const SAFETY: f64 = 0.9;
/// Smallest factor a step may shrink by after a step.
const FAC_MIN: f64 = 0.2;
/// Largest factor a step may grow by after a step.
const FAC_MAX: f64 = 10.0;
/// Lund stabilisation exponent (`dopri5.f`'s default).
const BETA: f64 = 0.04;
/// The exponent of the error in the step-size factor, $1/5 - 0.75\beta$.
const EXPO1: f64 = 0.2 - 0.75 * BETA;
/// $\ln 10^{-4}$: the floor of the remembered error, as a logarithm (test
/// `error_floor_is_ln_1e_minus_4`).
const LN_ERR_FLOOR: f64 = -9.210340371976182;
/// Shrink factor after a step whose stages failed to evaluate.
const FAILURE_SHRINK: f64 = 0.25;

/// What one attempted step did; see [`Dopri5::step`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StepOutcome {
    /// The error estimate was $\le 1$: `y` now holds $y(t + h)$ and the dense output covers
    /// $[t, t + h]$.
    Accepted {
        /// Step size proposed for the next step (at most `h_max`).
        h_next: f64,
    },
    /// The error estimate was $> 1$, or a stage failed: `y` is unchanged; retry from the same
    /// point with `h_next`.
    Rejected {
        /// Smaller step size to retry with (at least `h_min`).
        h_next: f64,
    },
}

/// Dormand–Prince 5(4) stepper: stage buffers, the first-same-as-last stage, the dense-output
/// coefficients of the last accepted step and the controller's memory, all allocated by
/// [`new`](Self::new).
///
/// | symbol | field of [`Dopri5Settings`] |
/// |---|---|
/// | $r_{tol}$, $a_{tol}$ | `rtol`, `atol` |
/// | $h_{min}$, $h_{max}$ | `h_min`, `h_max` |
#[derive(Debug, Clone, PartialEq)]
pub struct Dopri5 {
    settings: Dopri5Settings,
    k1: Vec<f64>,
    k2: Vec<f64>,
    k3: Vec<f64>,
    k4: Vec<f64>,
    k5: Vec<f64>,
    k6: Vec<f64>,
    k7: Vec<f64>,
    /// The state of the stage being evaluated.
    stage: Vec<f64>,
    y_new: Vec<f64>,
    /// `k1` holds $F$ at (`t_k1`, `y_k1`) when `k1_valid`.
    y_k1: Vec<f64>,
    t_k1: f64,
    k1_valid: bool,
    /// $r_1 \dots r_5$ of the last accepted step (see `dense`).
    rcont: [Vec<f64>; 5],
    dense: Dense,
    /// $(t_n, h)$ of the last accepted step.
    last_step: Option<(f64, f64)>,
    /// $\ln\lVert\varepsilon\rVert$ of the last accepted step (floored at $\ln 10^{-4}$): its power
    /// $\lVert\varepsilon\rVert^{-\beta}$ joins the new error's in one exponential.
    ln_err_old: f64,
    /// The previous attempt was rejected.
    after_rejection: bool,
    /// The step [`advance_to`](Advance::advance_to) tries next; `None` before the first.
    h: Option<f64>,
    stats: IntegrationStats,
}

/// What `rcont` holds. Half of the paper's steps hold no sample, so the dense output is built
/// only when asked for, from the stages the step leaves in place until the next one begins.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Dense {
    /// No step accepted yet (or since a [`restart`](Advance::restart)).
    None,
    /// `rcont[0]` holds $y_n$ of the last accepted step, whose stages are still in place.
    Pending,
    /// `rcont` holds the last accepted step's coefficients.
    Built,
    /// The next step began before the last one's dense output was asked for.
    Lost,
}

impl Dopri5 {
    /// A stepper for systems of dimension `dim`, after checking `settings`
    /// ([`Dopri5Settings::validate`]); allocates every work buffer here, once.
    pub fn new(dim: usize, settings: Dopri5Settings) -> Result<Self, SimError> {
        settings.validate()?;
        let v = || vec![0.0; dim];
        Ok(Self {
            settings,
            k1: v(),
            k2: v(),
            k3: v(),
            k4: v(),
            k5: v(),
            k6: v(),
            k7: v(),
            stage: v(),
            y_new: v(),
            y_k1: v(),
            t_k1: f64::NAN,
            k1_valid: false,
            rcont: [v(), v(), v(), v(), v()],
            dense: Dense::None,
            last_step: None,
            ln_err_old: LN_ERR_FLOOR,
            after_rejection: false,
            h: None,
            stats: IntegrationStats::default(),
        })
    }

    /// Dimension this stepper was built for.
    pub fn dim(&self) -> usize {
        self.k1.len()
    }

    /// The settings it was built with.
    pub fn settings(&self) -> &Dopri5Settings {
        &self.settings
    }

    /// Steps, rejections and right-hand-side evaluations so far.
    pub fn stats(&self) -> IntegrationStats {
        self.stats
    }

    /// $(t_n, h)$ of the last accepted step, whose interval the dense output covers.
    pub fn last_step(&self) -> Option<(f64, f64)> {
        self.last_step
    }

    /// Hairer's starting step (*Solving ODEs I*, §II.4): from $d_0 = \lVert y_0\rVert$,
    /// $d_1 = \lVert F(t_0, y_0)\rVert$ a first guess $h_0 = 0.01 d_0/d_1$, then one Euler
    /// step to estimate $d_2 \approx \lVert \ddot y\rVert$ and
    /// $h = \min\big(100 h_0,\ (0.01/\max(d_1, d_2))^{1/5},\ h_{max}\big)$.
    ///
    /// Evaluates $F(t, y)$ (kept for the first step) and one more point. An error at $(t, y)$
    /// is returned; an error at the trial point only skips the refinement.
    pub fn initial_step<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        t: f64,
        y: &[f64],
    ) -> Result<f64, SimError> {
        assert_eq!(y.len(), self.dim(), "state length vs stepper dimension");
        self.ensure_k1(sys, t, y)?;
        let Dopri5Settings {
            rtol, atol, h_max, ..
        } = self.settings;
        let scale = |i: usize| atol + rtol * y[i].abs();
        let d0 = rms(y.len(), |i| y[i] / scale(i));
        let d1 = rms(y.len(), |i| self.k1[i] / scale(i));
        let mut h0 = if d0 < 1e-5 || d1 < 1e-5 {
            1e-6
        } else {
            0.01 * d0 / d1
        };
        if !(h0.is_finite() && h0 > 0.0) {
            h0 = 1e-6;
        }
        h0 = h0.min(h_max);
        axpy(&mut self.stage, y, h0, &self.k1);
        self.stats.rhs_evals += 1;
        if sys.rhs(t + h0, &self.stage, &mut self.k2).is_err() {
            return Ok(h0);
        }
        let d2 = rms(y.len(), |i| (self.k2[i] - self.k1[i]) / scale(i)) / h0;
        let d12 = d1.max(d2);
        let h1 = if d12 <= 1e-15 {
            (h0 * 1e-3).max(1e-6)
        } else {
            (0.01 / d12).powf(0.2)
        };
        let h = (100.0 * h0).min(h1).min(h_max);
        Ok(if h.is_finite() && h > 0.0 { h } else { h0 })
    }

    /// Attempts one step of size `h` from $(t, y)$ and accepts or rejects it.
    ///
    /// Accepted: `y` becomes $y_{n+1}$, the dense output covers $[t, t+h]$, $k_7$ is kept as
    /// the next $k_1$ (it is reused when the next call starts from this `t + h` and this `y`;
    /// any other starting point is evaluated afresh). Rejected: `y` is unchanged.
    ///
    /// A stage whose right-hand side fails, or an error estimate that is not finite, rejects
    /// the step with $h/4$; when $h/4 < h_{min}$ the failure is returned: the right-hand side's
    /// own error, or [`SimError::NonFiniteState`] for the first non-finite component of
    /// $y_{n+1}$ (else [`SimError::StepSizeTooSmall`]). A rejection by error control that asks
    /// for a step below $h_{min}$ is [`SimError::StepSizeTooSmall`]. An error of $F(t, y)$
    /// itself is returned at once: no smaller step avoids it.
    ///
    /// Allocates nothing (except to name a non-finite component in the error).
    pub fn step<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        t: f64,
        y: &mut [f64],
        h: f64,
    ) -> Result<StepOutcome, SimError> {
        assert_eq!(y.len(), self.dim(), "state length vs stepper dimension");
        self.ensure_k1(sys, t, y)?;
        let Dopri5Settings { h_min, h_max, .. } = self.settings;
        let err = match self.attempt(sys, t, y, h) {
            Ok(err) if err.is_finite() => err,
            outcome => {
                self.stats.rejected += 1;
                self.after_rejection = true;
                let h_next = FAILURE_SHRINK * h;
                if h_next >= h_min {
                    return Ok(StepOutcome::Rejected { h_next });
                }
                return Err(match outcome {
                    Err(e) => e,
                    Ok(_) => self.non_finite(t, h),
                });
            }
        };
        // Hairer's fac11 = err^expo1 and fac = fac11 / err_old^β, through one logarithm and one
        // exponential instead of two powers (ln 0 = -inf gives the factor 0 of 0^expo1).
        let ln_err = err.ln();
        if err <= 1.0 {
            let fac = ((EXPO1 * ln_err - BETA * self.ln_err_old).exp() / SAFETY)
                .clamp(1.0 / FAC_MAX, 1.0 / FAC_MIN);
            let mut h_next = (h / fac).min(h_max);
            if self.after_rejection {
                h_next = h_next.min(h);
            }
            self.ln_err_old = ln_err.max(LN_ERR_FLOOR);
            self.after_rejection = false;
            self.accept(t, y, h);
            Ok(StepOutcome::Accepted { h_next })
        } else {
            self.stats.rejected += 1;
            self.after_rejection = true;
            let fac11 = (EXPO1 * ln_err).exp();
            let h_next = h / (1.0 / FAC_MIN).min(fac11 / SAFETY);
            if h_next < h_min {
                return Err(SimError::StepSizeTooSmall {
                    t,
                    h: h_next,
                    h_min,
                });
            }
            Ok(StepOutcome::Rejected { h_next })
        }
    }

    /// Makes `k1` hold $F(t, y)$, reusing the last step's $k_7$ when it was taken there. Every
    /// attempt begins here, and the stages it overwrites are what an unbuilt dense output of the
    /// last step needed: that output is lost from here on.
    fn ensure_k1<S: OdeSystem>(&mut self, sys: &mut S, t: f64, y: &[f64]) -> Result<(), SimError> {
        if self.dense == Dense::Pending {
            self.dense = Dense::Lost;
        }
        if self.k1_valid && t == self.t_k1 && y == self.y_k1 {
            return Ok(());
        }
        self.k1_valid = false;
        self.stats.rhs_evals += 1;
        sys.rhs(t, y, &mut self.k1)?;
        self.t_k1 = t;
        self.y_k1.copy_from_slice(y);
        self.k1_valid = true;
        Ok(())
    }

    /// Stages 2–7 into `k2..k7`, $y_{n+1}$ into `y_new`; returns the RMS error norm.
    fn attempt<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        t: f64,
        y: &[f64],
        h: f64,
    ) -> Result<f64, SimError> {
        let n = y.len();
        let Self {
            k1,
            k2,
            k3,
            k4,
            k5,
            k6,
            k7,
            stage,
            y_new,
            stats,
            settings,
            ..
        } = self;
        // Cut to one length up front: the loops below need no bounds checks.
        let (k1, k2, k3, k4, k5, k6, k7) = (
            &k1[..n],
            &mut k2[..n],
            &mut k3[..n],
            &mut k4[..n],
            &mut k5[..n],
            &mut k6[..n],
            &mut k7[..n],
        );
        let (stage, y_new) = (&mut stage[..n], &mut y_new[..n]);
        let mut eval = |tc: f64, ys: &[f64], k: &mut [f64]| {
            stats.rhs_evals += 1;
            sys.rhs(tc, ys, k)
        };
        axpy(stage, y, h * A21, k1);
        eval(t + C2 * h, stage, k2)?;
        stage_sum(stage, y, h, [A31, A32], [k1, k2]);
        eval(t + C3 * h, stage, k3)?;
        stage_sum(stage, y, h, [A41, A42, A43], [k1, k2, k3]);
        eval(t + C4 * h, stage, k4)?;
        stage_sum(stage, y, h, [A51, A52, A53, A54], [k1, k2, k3, k4]);
        eval(t + C5 * h, stage, k5)?;
        stage_sum(stage, y, h, [A61, A62, A63, A64, A65], [k1, k2, k3, k4, k5]);
        eval(t + h, stage, k6)?;
        stage_sum(y_new, y, h, [A71, A73, A74, A75, A76], [k1, k3, k4, k5, k6]);
        eval(t + h, y_new, k7)?;
        let (rtol, atol) = (settings.rtol, settings.atol);
        let mut sum = 0.0;
        for i in 0..n {
            let err =
                h * (E1 * k1[i] + E3 * k3[i] + E4 * k4[i] + E5 * k5[i] + E6 * k6[i] + E7 * k7[i]);
            let scaled = err / (atol + rtol * y[i].abs().max(y_new[i].abs()));
            sum += scaled * scaled;
        }
        Ok(if n == 0 { 0.0 } else { (sum / n as f64).sqrt() })
    }

    /// Keeps $y_n$ for the dense output of $[t, t+h]$, moves $y_{n+1}$ into `y` and $k_7$ into
    /// `k1`.
    fn accept(&mut self, t: f64, y: &mut [f64], h: f64) {
        self.rcont[0].copy_from_slice(y);
        y.copy_from_slice(&self.y_new);
        self.y_k1.copy_from_slice(y);
        std::mem::swap(&mut self.k1, &mut self.k7);
        self.t_k1 = t + h;
        self.k1_valid = true;
        self.last_step = Some((t, h));
        self.dense = Dense::Pending;
        self.stats.steps += 1;
    }

    /// The error for a step from `t` of size `h` whose estimate is not finite and that may not
    /// shrink further.
    fn non_finite(&self, t: f64, h: f64) -> SimError {
        match self.y_new.iter().position(|v| !v.is_finite()) {
            Some(i) => SimError::NonFiniteState {
                t: t + h,
                name: format!("y[{i}]"),
                value: self.y_new[i],
            },
            None => SimError::StepSizeTooSmall {
                t,
                h: FAILURE_SHRINK * h,
                h_min: self.settings.h_min,
            },
        }
    }
}

impl Advance for Dopri5 {
    /// Steps of the size error control proposes, starting from `h0` (or
    /// [`initial_step`](Dopri5::initial_step)) on the first call and from where the last call
    /// left off on later ones. A step that would stop just short of `t_end` is stretched to land
    /// on it rather than leave a sliver. More than `max_steps` attempts since the stepper was
    /// built is [`SimError::TooManySteps`]; a step below `h_min`, or too small to move $t$, is
    /// [`SimError::StepSizeTooSmall`]; see [`step`](Dopri5::step) for the rest.
    fn advance_to<S, F>(
        &mut self,
        sys: &mut S,
        mut t: f64,
        y: &mut [f64],
        t_end: f64,
        mut after_step: F,
    ) -> Result<(), SimError>
    where
        S: OdeSystem,
        F: FnMut(&mut Self, &mut S, f64, &[f64]) -> Result<(), SimError>,
    {
        let Dopri5Settings {
            h0,
            h_max,
            h_min,
            max_steps,
            ..
        } = self.settings;
        let mut h = match (self.h, h0) {
            (Some(h), _) => h,
            (None, Some(h0)) => h0.min(h_max),
            (None, None) => self.initial_step(sys, t, y)?.max(h_min),
        };
        loop {
            if self.stats.steps + self.stats.rejected >= max_steps {
                return Err(SimError::TooManySteps { t, max_steps });
            }
            if h < h_min || 0.1 * h <= t.abs() * f64::EPSILON {
                return Err(SimError::StepSizeTooSmall { t, h, h_min });
            }
            let last = t_end - t <= (1.01 * h).min(h_max);
            let h_step = if last { t_end - t } else { h };
            match self.step(sys, t, y, h_step)? {
                StepOutcome::Rejected { h_next } => h = h_next,
                StepOutcome::Accepted { h_next } => {
                    t = if last { t_end } else { t + h_step };
                    check_finite(t, y)?;
                    after_step(self, sys, t, y)?;
                    if last {
                        // A step cut short by t_end says little about the next.
                        self.h = Some(if h_step < h { h.max(h_next) } else { h_next });
                        return Ok(());
                    }
                    h = h_next;
                }
            }
        }
    }

    /// Forgets the stored stage, the dense output and the controller's memory; keeps the counts
    /// and the step to try next.
    fn restart(&mut self) {
        self.k1_valid = false;
        self.last_step = None;
        self.dense = Dense::None;
        self.ln_err_old = LN_ERR_FLOOR;
        self.after_rejection = false;
    }

    fn stats(&self) -> IntegrationStats {
        self.stats
    }
}

/// $\sqrt{\frac1n\sum_i v_i^2}$ (zero for $n = 0$).
fn rms(n: usize, v: impl Fn(usize) -> f64) -> f64 {
    if n == 0 {
        return 0.0;
    }
    let sum: f64 = (0..n)
        .map(|i| {
            let x = v(i);
            x * x
        })
        .sum();
    (sum / n as f64).sqrt()
}

/// `out = y + h (a_1 k_1 + a_2 k_2 + \dots)`, the sum taken left to right.
fn stage_sum<const M: usize>(out: &mut [f64], y: &[f64], h: f64, a: [f64; M], k: [&[f64]; M]) {
    for i in 0..out.len() {
        let mut sum = a[0] * k[0][i];
        for j in 1..M {
            sum += a[j] * k[j][i];
        }
        out[i] = y[i] + h * sum;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integrate::test_problems::{self, final_error, solve, Fault, Ring};
    use crate::integrate::Method;

    pub(super) fn bits(v: &[f64]) -> Vec<u64> {
        v.iter().map(|x| x.to_bits()).collect()
    }

    #[test]
    fn a_step_from_where_the_last_ended_reuses_k7_and_a_changed_state_does_not() {
        let (t, h, len) = (0.3, 0.05, 5);
        let mut sys = Ring(len);
        let mut y = sys.y0();
        let mut d = Dopri5::new(len, Dopri5Settings::default()).unwrap();
        d.ensure_k1(&mut sys, t, &y).unwrap();
        d.attempt(&mut sys, t, &y, h).unwrap();
        d.accept(t, &mut y, h);
        let evals = d.stats.rhs_evals;
        d.ensure_k1(&mut sys, t + h, &y).unwrap();
        assert_eq!(d.stats.rhs_evals, evals);
        y[len - 1] += 1e-12;
        d.ensure_k1(&mut sys, t + h, &y).unwrap();
        assert_eq!(d.stats.rhs_evals, evals + 1);
    }

    #[test]
    fn error_floor_is_ln_1e_minus_4() {
        assert_eq!(LN_ERR_FLOOR, 1e-4_f64.ln());
        // The step-size factor through ln/exp is the powers' to rounding.
        for err in [1e-12_f64, 1e-4, 0.3, 1.0, 7.0] {
            for err_old in [1e-4_f64, 0.01, 0.9] {
                let powers = err.powf(EXPO1) / err_old.powf(BETA);
                let one_exp = (EXPO1 * err.ln() - BETA * err_old.ln()).exp();
                assert!(
                    (one_exp - powers).abs() <= 1e-14 * powers,
                    "{err} {err_old}"
                );
            }
        }
    }

    pub(super) fn with_rtol(rtol: f64) -> Dopri5Settings {
        Dopri5Settings {
            rtol,
            atol: 1e-2 * rtol,
            ..Dopri5Settings::default()
        }
    }

    #[test]
    fn one_step_error_is_of_order_six_and_its_estimate_of_order_five() {
        // On y' = -y from y = 1: local error ~ h⁶, the embedded estimate ~ h⁵.
        let mut p = test_problems::exponential_decay();
        let (mut local, mut estimate) = (Vec::new(), Vec::new());
        for h in [0.4, 0.2, 0.1] {
            let mut d = Dopri5::new(1, with_rtol(1.0)).unwrap();
            let mut y = [1.0];
            d.ensure_k1(&mut p, 0.0, &y).unwrap();
            let est = d.attempt(&mut p, 0.0, &y, h).unwrap();
            assert!(matches!(
                d.step(&mut p, 0.0, &mut y, h),
                Ok(StepOutcome::Accepted { .. })
            ));
            local.push((y[0] - (-h).exp()).abs());
            estimate.push(est);
        }
        for w in local.windows(2).chain(estimate.windows(2)) {
            eprintln!("ratio {:.2}", w[0] / w[1]);
        }
        for w in local.windows(2) {
            let order = (w[0] / w[1]).log2();
            assert!((order - 6.0).abs() < 0.3, "local order {order}");
        }
        for w in estimate.windows(2) {
            let order = (w[0] / w[1]).log2();
            assert!((order - 5.0).abs() < 0.3, "estimate order {order}");
        }
    }

    #[test]
    fn error_decreases_as_rtol_decreases_on_every_problem() {
        for p in test_problems::smooth() {
            let errors: Vec<f64> = [1e-4, 1e-6, 1e-8, 1e-10]
                .iter()
                .map(|&rtol| final_error(&p, Method::Dopri5(with_rtol(rtol))))
                .collect();
            let shown: Vec<String> = errors.iter().map(|e| format!("{e:.1e}")).collect();
            eprintln!(
                "dopri5 on {}, rtol 1e-4 … 1e-10: {}",
                p.name,
                shown.join(", ")
            );
            for w in errors.windows(2) {
                assert!(w[1] < w[0], "{}: {errors:?}", p.name);
            }
        }
    }

    #[test]
    fn oscillator_error_at_rtol_1e_10_is_below_1e_8() {
        let p = test_problems::harmonic_oscillator();
        let settings = Dopri5Settings {
            rtol: 1e-10,
            ..Dopri5Settings::default()
        };
        let err = final_error(&p, Method::Dopri5(settings));
        eprintln!("oscillator at rtol 1e-10: {err:.2e}");
        assert!(err < 1e-8, "{err}");
    }

    #[test]
    fn advance_to_lands_exactly_on_t_end() {
        for (t0, t_end) in [(0.0, 10.0), (0.3, 7.7), (-1.1, 3.3)] {
            let mut p = test_problems::harmonic_oscillator().starting_at(t0);
            let mut d = Dopri5::new(2, Dopri5Settings::default()).unwrap();
            let mut y = p.y0.clone();
            let mut t_last = t0;
            d.advance_to(&mut p, t0, &mut y, t_end, |_, _, t, _| {
                t_last = t;
                Ok(())
            })
            .unwrap();
            assert_eq!(t_last, t_end);
            assert!(p.error(t_end, &y) < 1e-6);
        }
    }

    #[test]
    fn rhs_error_on_a_trial_stage_is_retried_with_a_smaller_step() {
        // The solution stays below 1.4; a first step of 1 overshoots 1.5 in its stages.
        let mut p = test_problems::relaxation().with_fault(Fault::ErrorAbove(1.5));
        let settings = Dopri5Settings {
            h0: Some(1.0),
            ..Dopri5Settings::default()
        };
        let s = solve(&mut p, Method::Dopri5(settings), 0.05).unwrap();
        eprintln!(
            "relaxation: {} rhs failures, {} rejected, {} steps",
            p.rhs_failures, s.stats.rejected, s.stats.steps
        );
        assert!(p.rhs_failures > 0 && s.stats.rejected >= p.rhs_failures);
        assert!(s.max_error(&p) < 1e-6, "{}", s.max_error(&p));
    }

    #[test]
    fn persistent_rhs_error_is_returned_once_h_reaches_h_min() {
        let mut p = test_problems::exponential_decay().with_fault(Fault::ErrorAfter(0.5));
        let r = solve(&mut p, Method::Dopri5(Dopri5Settings::default()), 0.1);
        match r {
            Err(SimError::Core(ppctl_core::CoreError::FunnelViolated { t, .. })) => {
                assert!(t > 0.5 && t < 0.5 + 1e-9, "{t}");
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn rhs_error_at_the_starting_point_is_returned_at_once() {
        let mut p = test_problems::exponential_decay().with_fault(Fault::ErrorAfter(-1.0));
        let r = solve(&mut p, Method::Dopri5(Dopri5Settings::default()), 0.1);
        assert_eq!(r.unwrap_err(), test_problems::rhs_failure(0.0));
        assert_eq!(p.rhs_calls, 1);
    }

    #[test]
    fn step_rejects_a_too_large_step_and_leaves_y_unchanged() {
        let mut p = test_problems::harmonic_oscillator();
        let mut d = Dopri5::new(2, Dopri5Settings::default()).unwrap();
        let mut y = [1.0, 0.0];
        let h_next = match d.step(&mut p, 0.0, &mut y, 2.0).unwrap() {
            StepOutcome::Rejected { h_next } => h_next,
            other => panic!("{other:?}"),
        };
        assert_eq!(y, [1.0, 0.0]);
        assert!((0.2 * 2.0..2.0).contains(&h_next), "{h_next}");
        assert!(d.last_step().is_none());
        let mut h = h_next;
        while let StepOutcome::Rejected { h_next } = d.step(&mut p, 0.0, &mut y, h).unwrap() {
            h = h_next;
        }
        assert_eq!(d.last_step(), Some((0.0, h)));
        let stats = d.stats();
        assert_eq!(stats.steps, 1);
        assert_eq!(stats.rhs_evals, 1 + 6 * (stats.steps + stats.rejected));
        assert!(p.error(h, &y) < 1e-6);
    }

    #[test]
    fn first_same_as_last_saves_one_evaluation_per_step() {
        for mut p in test_problems::smooth() {
            let s = solve(&mut p, Method::Dopri5(Dopri5Settings::default()), 0.5).unwrap();
            let attempts = s.stats.steps + s.stats.rejected;
            // Two evaluations for the starting step (one of them is the first k1), six per attempt.
            assert_eq!(s.stats.rhs_evals, 2 + 6 * attempts, "{}", p.name);
            assert_eq!(s.stats.rhs_evals, p.rhs_calls, "{}", p.name);
        }
    }

    #[test]
    fn starting_point_changed_by_the_caller_is_evaluated_afresh() {
        let mut p = test_problems::exponential_decay();
        let mut d = Dopri5::new(1, Dopri5Settings::default()).unwrap();
        let mut y = [1.0];
        assert!(matches!(
            d.step(&mut p, 0.0, &mut y, 0.01),
            Ok(StepOutcome::Accepted { .. })
        ));
        // Jump back to t = 0, y = 2: the stored k1 (at t = 0.01) must not be reused.
        let mut y = [2.0];
        d.step(&mut p, 0.0, &mut y, 0.01).unwrap();
        assert!((y[0] - 2.0 * (-0.01f64).exp()).abs() < 1e-12);
    }

    #[test]
    fn initial_step_is_accepted_on_every_smooth_problem() {
        for mut p in test_problems::smooth() {
            let mut d = Dopri5::new(p.y0.len(), Dopri5Settings::default()).unwrap();
            let mut y = p.y0.clone();
            let h = d.initial_step(&mut p, 0.0, &y).unwrap();
            assert!(h > 1e-6 && h < 1.0, "{}: {h}", p.name);
            let outcome = d.step(&mut p, 0.0, &mut y, h).unwrap();
            assert!(
                matches!(outcome, StepOutcome::Accepted { .. }),
                "{}",
                p.name
            );
        }
    }

    #[test]
    fn new_refuses_bad_settings() {
        let bad = Dopri5Settings {
            rtol: -1.0,
            ..Dopri5Settings::default()
        };
        assert!(matches!(
            Dopri5::new(1, bad),
            Err(SimError::InvalidSetting { name: "rtol", .. })
        ));
    }
}
