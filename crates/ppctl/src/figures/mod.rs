//! Figures of recorded trajectories: the paper's figures and every run's overview.
//!
//! Every figure is drawn from the columns `t, x1, yd, e, lower, upper, u, fbar, fhat` of a
//! [`Trajectory`](ppctl_sim::record::Trajectory) (`lower`/`upper` are the funnel bounds,
//! $\mp q(t)$ for Qiu's method; `u` is the dead-zone output $u_\mu$; `fbar` the mixed
//! disturbance $\bar f$ and `fhat` its estimate).
//!
//! | file | what |
//! |---|---|
//! | `paper.rs` | Figs. 1–2 and 4–9 of the paper from its three runs: [`paper_figures`] |
//! | `overview.rs` | the 2×2 overview of any run, `overview.svg/png`: [`trajectory_figure`] |
//! | `panels.rs` | the panels both draw from one run: $e(t)$ in its funnel, $\xi_d$ and $\xi_1$, $u_\mu$, $\bar f$ and $\hat f$ |
//!
//! Panels of the error carry a zoom inset on the final band ($\pm 0.05$ in the paper, against
//! $e(0) = 5$), so that the error can be seen inside it after $t_s$. Labels write $\bar f$,
//! $\hat f$ and subscripts in ASCII (`f_bar`, `f_hat`, `ξ_1`, `t_s`): the embedded font has
//! Greek letters but no combining accents and no subscript letters.

mod overview;
mod panels;
mod paper;
#[cfg(test)]
mod test_support;

pub use overview::trajectory_figure;
pub(crate) use panels::last_finite;
pub use paper::paper_figures;
