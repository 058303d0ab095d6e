//! From a resolved scenario to a closed loop ready to run.

use super::controllers::{core_problem, LawInput};
use super::error::Problem;
use super::fmu_plant::FmuPlant;
use super::key::Checker;
use super::spec::*;
use ppctl_core::actuator::{AnyActuator, DeadZone, Saturation};
use ppctl_core::controller::{AnyController, Controller};
use ppctl_core::funnel::{
    ErrorTransform, ExponentialFunnel, FractionalFunnel, Funnel, LogTransform, Performance,
    PolynomialFunnel, TanTransform,
};
use ppctl_core::CoreError;
use ppctl_sim::closed_loop::{simulate_until, ClosedLoop, Run, RunSettings, Stop};
use ppctl_sim::expr::Expr;
use ppctl_sim::integrate::{Dopri5Settings, Method};
use ppctl_sim::plant::{
    AnyPlant, Dynamics, ExpressionPlant, OneLinkManipulator, ThirdOrderExample,
};
use ppctl_sim::sampled::{simulate_sampled_until, SampledSettings};
use ppctl_sim::signal::ReferenceSignal;
use ppctl_sim::signal::{ExpressionDisturbance, ExpressionReference};
use ppctl_sim::SimError;

/// The closed loop of a scenario.
pub type ScenarioLoop =
    ClosedLoop<ScenarioPlant, AnyController<f64>, ExpressionReference, ExpressionDisturbance>;

/// A scenario's plant: one of ppctl's models, or an FMU of the user's.
pub enum ScenarioPlant {
    /// A model whose $f$ ppctl evaluates.
    Model(AnyPlant),
    /// `kind = "fmu"`.
    Fmu(Box<FmuPlant>),
}

impl Dynamics for ScenarioPlant {
    fn order(&self) -> usize {
        match self {
            ScenarioPlant::Model(p) => Dynamics::order(p),
            ScenarioPlant::Fmu(p) => p.order(),
        }
    }

    #[inline]
    fn known_drift(&self, t: f64, x: &[f64]) -> Option<f64> {
        match self {
            ScenarioPlant::Model(p) => p.known_drift(t, x),
            ScenarioPlant::Fmu(p) => p.known_drift(t, x),
        }
    }

    #[inline]
    fn derivatives(
        &mut self,
        t: f64,
        x: &[f64],
        u: f64,
        d: f64,
        dx: &mut [f64],
    ) -> Result<(), SimError> {
        match self {
            ScenarioPlant::Model(p) => p.derivatives(t, x, u, d, dx),
            ScenarioPlant::Fmu(p) => p.derivatives(t, x, u, d, dx),
        }
    }

    fn steps_itself(&self) -> bool {
        matches!(self, ScenarioPlant::Fmu(p) if p.steps_itself())
    }

    fn advance(&mut self, t: f64, h: f64, x: &mut [f64], u: f64, d: f64) -> Result<(), SimError> {
        match self {
            ScenarioPlant::Model(p) => p.advance(t, h, x, u, d),
            ScenarioPlant::Fmu(p) => p.advance(t, h, x, u, d),
        }
    }
}

/// A scenario built: the loop, where it starts, how to integrate it.
pub struct Built {
    /// Plant, controller, reference, disturbance, actuator.
    pub closed_loop: ScenarioLoop,
    /// $\xi(0)$.
    pub x0: Vec<f64>,
    /// Integrator and recording.
    pub settings: RunSettings,
    /// Sampled-data settings, if the scenario has `[sampled]`.
    pub sampled: Option<SampledSettings>,
}

impl Built {
    /// Runs it: continuous, or sampled-data when the scenario says so.
    pub fn run(&mut self) -> Result<Run, SimError> {
        self.run_until(&Stop::never())
    }

    /// As [`run`](Self::run), ending early (outcome `failed`, [`SimError::Interrupted`]) when
    /// `stop` asks.
    pub fn run_until(&mut self, stop: &Stop) -> Result<Run, SimError> {
        match &self.sampled {
            None => simulate_until(&mut self.closed_loop, &self.x0, &self.settings, stop),
            Some(s) => {
                simulate_sampled_until(&mut self.closed_loop, &self.x0, &self.settings, s, stop)
            }
        }
    }

    /// Preset time $t_s$ of the funnel, if finite.
    pub fn settling_time(&self) -> Option<f64> {
        self.closed_loop.controller.funnel().settling_time()
    }

    /// The funnel's final band.
    pub fn final_band(&self) -> (f64, f64) {
        self.closed_loop.controller.funnel().final_band()
    }
}

/// The integrator settings of `[simulation]`.
pub fn run_settings(s: &Simulation) -> RunSettings {
    let method = match s.integrator {
        IntegratorKind::Rk4 => Method::Rk4 { dt: s.dt },
        IntegratorKind::Euler => Method::Euler { dt: s.dt },
        IntegratorKind::Dopri5 => Method::Dopri5(Dopri5Settings {
            rtol: s.rtol,
            atol: s.atol,
            h_min: s.h_min,
            max_steps: usize::try_from(s.max_steps).unwrap_or(usize::MAX),
            ..Dopri5Settings::default()
        }),
    };
    RunSettings {
        method,
        t0: 0.0,
        t_end: s.duration,
        record_interval: s.record_interval,
        divergence_bound: s.divergence_bound,
    }
}

/// Parses the expression at `key`; the scenario's parameters stand for their numbers.
fn parse(
    c: &mut Checker,
    key: &str,
    text: &str,
    vars: &[String],
    parameters: &[(&str, f64)],
) -> Option<Expr> {
    let vars: Vec<&str> = vars.iter().map(String::as_str).collect();
    match Expr::parse_with(text, &vars, parameters) {
        Ok(e) => Some(e),
        Err(err) => {
            c.fail(key, format!("{text:?}"), err.to_string());
            None
        }
    }
}

fn performance(
    shape: FunnelShape,
    a0: f64,
    a_inf: f64,
    ts: f64,
) -> Result<Performance<f64>, CoreError> {
    Ok(match shape {
        FunnelShape::Polynomial { order } => PolynomialFunnel::new(a0, a_inf, ts, order)?.into(),
        FunnelShape::Exponential { rate } => ExponentialFunnel::new(a0, a_inf, rate)?.into(),
        FunnelShape::Fractional { l } => FractionalFunnel::new(a0, a_inf, l, ts)?.into(),
    })
}

/// The funnel of `[controller.funnel]` with preset time `ts`.
pub fn funnel(f: &FunnelSpec, ts: f64) -> Result<Funnel<f64>, CoreError> {
    Ok(match f.bounds {
        FunnelBounds::Log {
            lower0,
            lower_inf,
            upper0,
            upper_inf,
            paper_ordering,
        } => {
            let lower = performance(f.shape, lower0, lower_inf, ts)?;
            let upper = performance(f.shape, upper0, upper_inf, ts)?;
            if paper_ordering {
                LogTransform::new(lower, upper)?.into()
            } else {
                LogTransform::general(lower, upper)?.into()
            }
        }
        // Qiu's fractional q starts at q0 + q_inf; the others start at q0.
        FunnelBounds::Tan { q0, q_inf } => {
            TanTransform::new(performance(f.shape, q0, q_inf, ts)?)?.into()
        }
    })
}

fn controller(k: &ControllerSpec, n: usize) -> Result<AnyController<f64>, Problem> {
    let funnel = funnel(&k.funnel, k.ts).map_err(|e| core_problem("controller.funnel", e))?;
    (k.kind.law().build)(&LawInput {
        n,
        table: &k.params,
        funnel,
        slope: k.slope,
    })
}

fn actuator(a: &Actuator) -> Result<AnyActuator<f64>, CoreError> {
    Ok(match *a {
        Actuator::None => AnyActuator::Ideal,
        Actuator::DeadZone { slope, right, left } => {
            AnyActuator::DeadZone(DeadZone::new(slope, right, left)?)
        }
        Actuator::Saturation { min, max } => AnyActuator::Saturation(Saturation::new(min, max)?),
    })
}

/// Refuses every parameter that no expression reads: setting it would leave the run unchanged
/// (a typo in `--set parameters.NAME` or a study's axis would otherwise pass unnoticed).
fn unread_parameters(c: &mut Checker, s: &Spec, state_vars: &[String]) {
    let names: Vec<&str> = s.parameters.keys().map(String::as_str).collect();
    let mut expressions = vec![
        (
            "disturbance.d",
            s.disturbance.d.as_str(),
            state_vars.to_vec(),
        ),
        (
            "reference.yd",
            s.reference.yd.as_str(),
            vec!["t".to_string()],
        ),
    ];
    if let PlantModel::Chain { f, .. } = &s.plant.model {
        expressions.push(("plant.f", f.as_str(), state_vars.to_vec()));
    }
    // Each expression read with the parameters as variables, to see which it uses; if one does
    // not parse, that is reported where it is parsed for the loop, and nothing is known here.
    let read: Option<Vec<Expr>> = expressions
        .iter()
        .map(|(_, text, vars)| {
            let all: Vec<&str> = vars
                .iter()
                .map(String::as_str)
                .chain(names.iter().copied())
                .collect();
            Expr::parse(text, &all).ok()
        })
        .collect();
    let Some(read) = read else {
        return;
    };
    let used: Vec<&str> = names
        .iter()
        .copied()
        .filter(|n| read.iter().any(|e| e.uses(n)))
        .collect();
    for (name, v) in &s.parameters {
        if used.contains(&name.as_str()) {
            continue;
        }
        let hint = super::nearest(name, used.iter().copied())
            .map(|n| format!("; did you mean `parameters.{n}`?"))
            .unwrap_or_default();
        let keys: Vec<&str> = expressions.iter().map(|(k, ..)| *k).collect();
        let read = if used.is_empty() {
            "none".to_string()
        } else {
            used.join(", ")
        };
        c.fail(
            format!("parameters.{name}"),
            toml::Value::Float(*v),
            format!(
                "is read by no expression ({}), so it would change nothing{hint} (read: {read})",
                keys.join(", ")
            ),
        );
    }
}

/// The plant FMU of `s`, with $\xi(0)$ read from it into `x0` when the scenario gives none.
fn fmu_plant(
    c: &mut Checker,
    s: &Spec,
    fmu: &super::spec::FmuPlant,
    x0: &mut Vec<f64>,
) -> Option<ScenarioPlant> {
    let d = s.disturbance.d.trim();
    if fmu.disturbance_input.is_none() && !(d == "0" || d == "0.0") {
        c.fail(
            "disturbance.d",
            format!("{d:?}"),
            "has nowhere to enter the FMU: name its input as plant.disturbance_input, or leave d = \"0\"",
        );
        return None;
    }
    let built =
        FmuPlant::new(fmu, x0, s.simulation.duration, s.sampled.is_some()).and_then(|mut p| {
            let read = p.initial_state().map_err(|e| ("plant.states", e))?;
            Ok((p, read))
        });
    match built {
        Ok((plant, read)) => {
            if x0.is_empty() {
                *x0 = read;
            }
            Some(ScenarioPlant::Fmu(Box::new(plant)))
        }
        Err((key, message)) => {
            let value = match key {
                "plant.path" => fmu.path.clone(),
                "plant.input" => fmu.input.clone(),
                "plant.disturbance_input" => fmu.disturbance_input.clone().unwrap_or_default(),
                "plant.initial_state" => format!("{x0:?}"),
                "plant.interface" => format!("{:?}", fmu.interface),
                _ => format!("{:?}", fmu.states),
            };
            c.fail(key, value, message);
            None
        }
    }
}

/// Builds the loop of a resolved scenario; checks the expressions and the initial point.
pub fn build(s: &Spec) -> Result<Built, Vec<Problem>> {
    let mut c = Checker::default();
    let n = s.plant.order();
    let mut x0 = s.plant.initial_state.clone();
    let state_vars = ExpressionPlant::variables(n);
    let t_var = vec!["t".to_string()];
    let parameters: Vec<(&str, f64)> = s.parameters.iter().map(|(k, &v)| (k.as_str(), v)).collect();

    let plant = match &s.plant.model {
        &PlantModel::OneLink {
            inertia,
            damping,
            mass,
            gravity,
            length,
        } => Some(ScenarioPlant::Model(AnyPlant::OneLink(
            OneLinkManipulator {
                inertia,
                damping,
                mass,
                gravity,
                length,
            },
        ))),
        &PlantModel::ThirdOrder { a1, a2, a3, b } => Some(ScenarioPlant::Model(
            AnyPlant::ThirdOrder(ThirdOrderExample { a1, a2, a3, b }),
        )),
        PlantModel::Chain { f, .. } => {
            parse(&mut c, "plant.f", f.as_str(), &state_vars, &parameters)
                .map(|f| ScenarioPlant::Model(AnyPlant::Expression(ExpressionPlant::new(n, f))))
        }
        PlantModel::Fmu(fmu) => fmu_plant(&mut c, s, fmu, &mut x0),
    };
    let d = parse(
        &mut c,
        "disturbance.d",
        &s.disturbance.d,
        &state_vars,
        &parameters,
    );
    let yd = parse(&mut c, "reference.yd", &s.reference.yd, &t_var, &parameters);
    let ctrl = match controller(&s.controller, n) {
        Ok(k) => Some(k),
        Err(p) => {
            c.problems.push(p);
            None
        }
    };
    // Differentiated as often as the controller reads (once for the paper's laws).
    let order = ctrl.as_ref().map_or(1, |k| k.reference_order());
    let reference = yd.and_then(|e| match ExpressionReference::new(e, order) {
        Ok(r) => Some(r),
        Err(err) => {
            c.fail(
                "reference.yd",
                format!("{:?}", s.reference.yd),
                format!("cannot differentiate: {err}"),
            );
            None
        }
    });
    let act = match actuator(&s.actuator) {
        Ok(a) => Some(a),
        Err(e) => {
            c.problems.push(core_problem("actuator", e));
            None
        }
    };
    unread_parameters(&mut c, s, &state_vars);
    let (Some(plant), Some(d), Some(reference), Some(ctrl), Some(act)) =
        (plant, d, reference, ctrl, act)
    else {
        return Err(c.problems);
    };

    // Expressions that are already NaN or infinite at the start (a division by zero, ln of
    // a negative number) are bad input, not a failed run.
    let mut at_start = vec![
        (
            "plant.f",
            match &s.plant.model {
                PlantModel::Chain { f, .. } => f.clone(),
                _ => String::new(),
            },
            String::new(),
            plant.known_drift(0.0, &x0).unwrap_or(0.0),
        ),
        (
            "disturbance.d",
            s.disturbance.d.clone(),
            String::new(),
            ppctl_sim::plant::eval_tx(&d, 0.0, &x0),
        ),
    ];
    for k in 0..=order {
        let e = reference.derivative(k).expect("built to this order");
        let what = match k {
            0 => String::new(),
            1 => format!("its derivative `{}` ", e.text()),
            k => format!("its derivative of order {k} `{}` ", e.text()),
        };
        at_start.push(("reference.yd", s.reference.yd.clone(), what, e.eval(&[0.0])));
    }
    for (key, text, what, v) in at_start {
        if !v.is_finite() {
            c.fail(
                key,
                format!("{text:?}"),
                format!(
                    "{what}evaluates to {v} at t = 0, x = {x0:?} (a division by zero, or a \
                     function outside its domain?)"
                ),
            );
        }
    }
    if !c.problems.is_empty() {
        return Err(c.problems);
    }

    let initial_error = |e: CoreError| {
        match e {
        CoreError::FunnelViolated { error, lower, upper, .. } => format!(
            "gives e(0) = x1(0) - yd(0) = {error}, not strictly inside the funnel ({lower}, {upper}) at t = 0"
        ),
        other => other.to_string(),
    }
    };
    let r0 = reference.reference(0.0, ctrl.reference_order());
    let fit = s
        .controller
        .kind
        .law()
        .initial_widths
        .is_some_and(|key| super::controllers::fitted(&s.controller.params, key));
    let fitted = if fit {
        ctrl.with_initial_widths(0.0, &x0, r0)
    } else {
        Ok(ctrl)
    };
    let ctrl = match fitted {
        Ok(ctrl) => ctrl,
        Err(e) => {
            c.fail("plant.initial_state", format!("{x0:?}"), initial_error(e));
            return Err(c.problems);
        }
    };
    let mut closed_loop =
        ClosedLoop::new(plant, ctrl, reference, ExpressionDisturbance::new(d), act).map_err(
            |e| {
                vec![Problem {
                    key: "controller".into(),
                    value: String::new(),
                    message: e.to_string(),
                }]
            },
        )?;
    // The initial error must lie strictly inside the funnel.
    let y0 = match closed_loop.initial_state(0.0, &x0) {
        Ok(y0) => y0,
        Err(e) => {
            let message = match e {
                SimError::Core(core) => initial_error(core),
                other => other.to_string(),
            };
            c.fail("plant.initial_state", format!("{x0:?}"), message);
            return Err(c.problems);
        }
    };
    // A control law that is already NaN or infinite at the start (a gain, slope or width so
    // extreme that it overflows) is bad input too, not a run that failed.
    if let Err(e) = closed_loop.signals(0.0, &y0) {
        c.fail(
            "controller",
            s.controller.kind.name(),
            format!(
                "with these parameters and plant.initial_state = {x0:?}: {e} (a gain, slope or \
                 width too extreme?)"
            ),
        );
        return Err(c.problems);
    }
    let sampled = s.sampled.as_ref().map(|sm| SampledSettings {
        rate_hz: sm.rate,
        noise_std: sm.noise_std.clone(),
        seed: sm.seed,
    });
    Ok(Built {
        closed_loop,
        x0,
        settings: run_settings(&s.simulation),
        sampled,
    })
}

#[cfg(test)]
mod tests {
    use crate::scenario::Scenario;
    use ppctl_sim::plant::Dynamics;
    use ppctl_sim::signal::Disturbance;

    /// A chain of order 2 whose expressions are `f`, `yd` and `d`, after `extra` lines.
    fn chain(f: &str, yd: &str, d: &str, extra: &str) -> String {
        format!(
            "{extra}\n[plant]\nkind = \"chain\"\norder = 2\nf = \"{f}\"\n\
             initial_state = [5.0, 0.0]\n[reference]\nyd = \"{yd}\"\n\
             [disturbance]\nd = \"{d}\"\n[controller]\nkind = \"proposed\"\n"
        )
    }

    fn built(text: &str, sets: &[&str]) -> super::Built {
        let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        Scenario::parse(text, "test.toml", &sets)
            .and_then(|s| s.build())
            .unwrap_or_else(|e| panic!("{e}"))
    }

    /// f, d, ξ_d and ξ̇_d at a few points.
    fn samples(b: &super::Built) -> Vec<f64> {
        let l = &b.closed_loop;
        let mut out = Vec::new();
        for (t, x) in [(0.0, [0.5, 0.0]), (0.7, [-1.2, 2.5]), (3.3, [2.0, -0.4])] {
            let r = l.reference_at(t);
            out.extend([
                l.plant.known_drift(t, &x).unwrap(),
                l.disturbance.value(t, &x),
                r.yd,
                r.yd_dot,
            ]);
        }
        out
    }

    #[test]
    fn parameters_stand_for_their_numbers_in_every_expression() {
        let params = "[parameters]\na = 10.0\nb = 2\namp = 3.0\nw = 2.0\nphase = 0.25\n";
        let named = built(
            &chain(
                "-b*x2 - a*sin(x1)",
                "amp*sin(w*t + phase)",
                "amp*sin(2*pi*t)",
                params,
            ),
            &[],
        );
        let literal = built(
            &chain(
                "-2*x2 - 10*sin(x1)",
                "3*sin(2*t + 0.25)",
                "3*sin(2*pi*t)",
                "",
            ),
            &[],
        );
        assert_eq!(samples(&named), samples(&literal));
        // The derivative treats them as constants: d/dt amp sin(w t + phase).
        let r = named.closed_loop.reference_at(0.7);
        assert!((r.yd_dot - 3.0 * 2.0 * (2.0f64 * 0.7 + 0.25).cos()).abs() < 1e-12);
    }

    #[test]
    fn a_set_overrides_a_parameter() {
        let text = chain(
            "-a*sin(x1)",
            "sin(t)",
            "amp*t",
            "[parameters]\na = 10.0\namp = 1",
        );
        let b = built(&text, &["parameters.a=12", "parameters.amp=-0.5"]);
        let l = &b.closed_loop;
        assert_eq!(
            l.plant.known_drift(0.0, &[1.0, 0.0]).unwrap(),
            -12.0 * ppctl_sim::trig::sin(1.0)
        );
        assert_eq!(l.disturbance.value(2.0, &[0.0, 0.0]), -1.0);
        // A parameter no expression reads is refused, with the nearest one named: a typo in
        // --set would otherwise add a parameter and leave the run unchanged.
        let err = Scenario::parse(&text, "test.toml", &["parameters.ampp=3".to_string()])
            .unwrap()
            .build()
            .err()
            .unwrap()
            .to_string();
        assert!(
            err.contains("parameters.ampp = 3.0: is read by no expression (disturbance.d, reference.yd, plant.f), so it would change nothing; did you mean `parameters.amp`? (read: a, amp)"),
            "{err}"
        );
    }

    #[test]
    fn unknown_names_list_the_parameters() {
        let text = chain(
            "-a*sin(x1) - c",
            "sin(t)",
            "0",
            "[parameters]\na = 10.0\nb = 1.0",
        );
        let err = Scenario::parse(&text, "test.toml", &[])
            .unwrap()
            .build()
            .err()
            .unwrap();
        assert_eq!(
            err.to_string(),
            "test.toml: plant.f = \"-a*sin(x1) - c\": in `-a*sin(x1) - c`: unknown variable `c` \
             at column 14 (allowed: t, x1, x2, a, b)"
        );
    }
}
