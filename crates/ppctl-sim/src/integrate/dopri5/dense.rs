//! Dense output of the Dormand–Prince stepper (Hairer I, §II.6, 4th-order continuous
//! extension): with $\theta = (t - t_n)/h$,
//! $$y(t_n + \theta h) \approx r_1 + \theta\big(r_2 + (1-\theta)\big(r_3 + \theta\big(r_4 +
//! (1-\theta) r_5\big)\big)\big),$$
//! $r_1 = y_n$, $r_2 = y_{n+1} - y_n$, $r_3 = h k_1 - r_2$, $r_4 = r_2 - h k_7 - r_3$,
//! $r_5 = h\sum_j d_j k_j$ with the $d_j$ of `dopri5.f`.

use super::tableau::{D1, D3, D4, D5, D6, D7};
use super::{Dense, Dopri5};

impl Dopri5 {
    /// Writes the dense-output approximation of $y(t)$ into `out`, for $t$ in the last
    /// accepted step $[t_n, t_n + h]$ (slightly outside extrapolates the same quartic).
    ///
    /// The first call after an accepted step builds the step's coefficients from its stages,
    /// which the next [`step`](Self::step) overwrites: ask before stepping on (every later
    /// call, until the next accepted step, reuses them).
    ///
    /// # Panics
    /// Before the first accepted step, if the next step began before the first call, or if
    /// `out` has the wrong length.
    pub fn dense_output(&mut self, t: f64, out: &mut [f64]) {
        let (t_old, h) = self.last_step.expect("dense output needs an accepted step");
        assert_eq!(out.len(), self.dim(), "output length vs stepper dimension");
        match self.dense {
            Dense::Built => {}
            Dense::Pending => {
                self.build_dense(h);
                self.dense = Dense::Built;
            }
            Dense::Lost | Dense::None => panic!(
                "dense output of the step from t = {t_old} asked for after the next step began"
            ),
        }
        let theta = (t - t_old) / h;
        self.dense_at(theta, out);
    }

    /// The quartic of [`dense_output`](Self::dense_output) at `theta` into `out`.
    fn dense_at(&self, theta: f64, out: &mut [f64]) {
        let n = out.len();
        let theta1 = 1.0 - theta;
        let [r1, r2, r3, r4, r5] = &self.rcont;
        let (r1, r2, r3, r4, r5) = (&r1[..n], &r2[..n], &r3[..n], &r4[..n], &r5[..n]);
        for i in 0..n {
            out[i] = r1[i] + theta * (r2[i] + theta1 * (r3[i] + theta * (r4[i] + theta1 * r5[i])));
        }
    }

    /// $r_2 \dots r_5$ of the last accepted step (of size `h`), from $y_n$ in `r_1`,
    /// $y_{n+1}$ and the stages: after [`accept`](Self::accept)'s swap, that step's $k_1$ is in
    /// `k7` and its $k_7$ in `k1`.
    fn build_dense(&mut self, h: f64) {
        let n = self.dim();
        let [r1, r2, r3, r4, r5] = &mut self.rcont;
        let (r1, r2, r3, r4, r5) = (
            &r1[..n],
            &mut r2[..n],
            &mut r3[..n],
            &mut r4[..n],
            &mut r5[..n],
        );
        let (k1, k3, k4, k5, k6, k7) = (
            &self.k7[..n],
            &self.k3[..n],
            &self.k4[..n],
            &self.k5[..n],
            &self.k6[..n],
            &self.k1[..n],
        );
        let y_new = &self.y_new[..n];
        for i in 0..n {
            let ydiff = y_new[i] - r1[i];
            let bspl = h * k1[i] - ydiff;
            r2[i] = ydiff;
            r3[i] = bspl;
            r4[i] = ydiff - h * k7[i] - bspl;
            r5[i] =
                h * (D1 * k1[i] + D3 * k3[i] + D4 * k4[i] + D5 * k5[i] + D6 * k6[i] + D7 * k7[i]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::tests::{bits, with_rtol};
    use super::super::StepOutcome;
    use super::*;
    use crate::integrate::test_problems::{self, solve, Ring};
    use crate::integrate::{Dopri5Settings, Method};

    #[test]
    fn dense_output_matches_the_exact_solution_between_steps() {
        for mut p in test_problems::smooth() {
            let s = solve(&mut p, Method::Dopri5(with_rtol(1e-8)), 0.01).unwrap();
            let err = s.max_error(&p);
            eprintln!(
                "{}: {} samples, {} steps, max error {err:.2e}",
                p.name,
                s.samples.len(),
                s.stats.steps
            );
            // Most samples fall inside steps: they were interpolated, not stepped to.
            assert!(4 * s.stats.steps < s.samples.len(), "{}", p.name);
            assert!(err < 1e-7, "{}: {err}", p.name);
        }
    }

    /// Built on the first request, the coefficients serve every later sample of the step,
    /// also after a rejected attempt; a step left unasked is not interpolated from the stages
    /// of a later attempt.
    #[test]
    fn dense_output_is_built_once_per_step_and_not_from_the_next_steps_stages() {
        let mut sys = Ring(5);
        let y0 = sys.y0();
        let mut d = Dopri5::new(5, Dopri5Settings::default()).unwrap();
        let (t, h) = (0.3, 0.01);
        let mut y = y0.clone();
        assert!(matches!(
            d.step(&mut sys, t, &mut y, h).unwrap(),
            StepOutcome::Accepted { .. }
        ));
        let (mut a, mut b, mut end) = (vec![0.0; 5], vec![0.0; 5], vec![0.0; 5]);
        d.dense_output(t + 0.3 * h, &mut a);
        d.dense_output(t + h, &mut end);
        assert_eq!(end, y, "the quartic ends on y_(n+1)");
        // A rejected attempt overwrites the stages, not the built coefficients.
        let mut y_try = y.clone();
        assert!(matches!(
            d.step(&mut sys, t + h, &mut y_try, 1e3).unwrap(),
            StepOutcome::Rejected { .. }
        ));
        d.dense_output(t + 0.3 * h, &mut b);
        assert_eq!(bits(&a), bits(&b));
        // Accepted and not asked for, then a rejected attempt: the step's stages are gone, and
        // asking now panics rather than mix two steps.
        assert!(matches!(
            d.step(&mut sys, t + h, &mut y, h).unwrap(),
            StepOutcome::Accepted { .. }
        ));
        let mut y_try = y.clone();
        assert!(matches!(
            d.step(&mut sys, t + 2.0 * h, &mut y_try, 1e3).unwrap(),
            StepOutcome::Rejected { .. }
        ));
        let caught = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            d.dense_output(t + 1.5 * h, &mut a)
        }));
        assert!(caught.is_err());
    }
}
