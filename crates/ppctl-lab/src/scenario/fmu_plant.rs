//! `[plant] kind = "fmu"`: a model of the user's own, loaded by
//! [`ppctl_fmi_import`], as the loops' [`Dynamics`].
//!
//! | interface | the loop | per call (FMI 2.0; 3.0's namesakes for a 3.0 FMU) |
//! |---|---|---|
//! | model exchange | continuous or sampled; ppctl's integrator (Euler, RK4, Dormand–Prince) integrates the FMU's derivatives | `fmi2SetTime`, `fmi2SetContinuousStates`, `fmi2SetReal` of $u_\mu$ (and $d$), `fmi2GetDerivatives` (`fmi3GetContinuousStateDerivatives`) |
//! | co-simulation | sampled only; $\mu_k$ (so $u_\mu$) and $d(t_k)$ held over each `fmi2DoStep` of $T_s$ | `fmi2SetReal`, `fmi2DoStep`, `fmi2GetReal` of `states` (`fmi3SetFloat64`, `fmi3DoStep`, `fmi3GetFloat64`) |
//!
//! FMI 2.0 and 3.0 FMUs run alike: [`ppctl_fmi_import`] dispatches on the version, so nothing
//! here depends on it.
//!
//! A model-exchange FMU's `states` must be its continuous states, all of them, in any order:
//! the loop's state is $\xi$. A co-simulation FMU's `states` are any outputs (or locals) it
//! lets be read. $f$ is not known ([`Dynamics::known_drift`] is `None`): the runs have no `f`
//! and `fbar` columns, and no `disturbance_rms_error`.
//!
//! Refused when the loop is built, with the FMU's path and what is allowed: every refusal of
//! [`ppctl_fmi_import::ImportError`], a model-exchange FMU with event indicators (state events
//! are not located) or a time event, `states` that are not its continuous states, a
//! co-simulation FMU without `[sampled]`, and a `[disturbance] d` with no
//! `disturbance_input` to enter by.
//!
//! ppctl does not call `fmi2CompletedIntegratorStep` (`fmi3CompletedIntegratorStep`): the integrators have no hook after an
//! accepted step, and an FMU without events (the only kind accepted) has no use for it.

use super::spec::{FmuInterface, FmuPlant as FmuSpec};
use ppctl_fmi_import::{CoSimulation, Experiment, Fmu, ImportError, ModelExchange};
use ppctl_sim::plant::Dynamics;
use ppctl_sim::SimError;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex, Weak};

/// The FMUs open in this process, by path: runs that overlap (a study's, a tuning's) share one
/// unzipped, loaded FMU and make an instance each. Held weakly: when the last run that uses an
/// FMU ends, it is unloaded and its temporary folder removed (a static that owned it would
/// leave the folder behind at exit).
static OPENED: Mutex<BTreeMap<PathBuf, Weak<Fmu>>> = Mutex::new(BTreeMap::new());

/// The FMU at `path`, opened unless a run holds it open already; the refusal as its message.
pub fn open(path: &Path) -> Result<Arc<Fmu>, String> {
    let mut opened = OPENED
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner());
    if let Some(fmu) = opened.get(path).and_then(Weak::upgrade) {
        return Ok(fmu);
    }
    let fmu = Arc::new(Fmu::open(path).map_err(|e| e.to_string())?);
    opened.insert(path.to_path_buf(), Arc::downgrade(&fmu));
    Ok(fmu)
}

/// One run's instance of a plant FMU.
pub struct FmuPlant {
    /// Dropped before `_fmu` (fields drop in order).
    instance: Instance,
    /// Keeps the FMU open for as long as this run lasts ([`open`]).
    _fmu: Arc<Fmu>,
    /// Value references of `states`, in the order of $\xi$.
    states: Vec<u32>,
    input: u32,
    disturbance: Option<u32>,
    /// For model exchange: where $\xi_i$ stands in the FMU's state vector.
    position: Vec<usize>,
    /// The FMU's state vector and its derivative, in its own order.
    fmu_x: Vec<f64>,
    fmu_dx: Vec<f64>,
}

enum Instance {
    ModelExchange(ModelExchange),
    CoSimulation(CoSimulation),
}

/// Which interface runs, and why a request cannot be met.
fn interface(fmu: &Fmu, wanted: FmuInterface) -> Result<FmuInterface, String> {
    let md = fmu.description();
    let (me, cs) = (md.model_exchange.is_some(), md.co_simulation.is_some());
    match wanted {
        FmuInterface::Auto if me => Ok(FmuInterface::ModelExchange),
        FmuInterface::Auto if cs => Ok(FmuInterface::CoSimulation),
        FmuInterface::ModelExchange if me => Ok(wanted),
        FmuInterface::CoSimulation if cs => Ok(wanted),
        _ => {
            let offered: Vec<&str> = [(me, "model-exchange"), (cs, "co-simulation")]
                .iter()
                .filter(|(has, _)| *has)
                .map(|(_, name)| *name)
                .collect();
            Err(format!(
                "the FMU offers {} (allowed here: auto or one of those)",
                if offered.is_empty() {
                    "no interface".to_string()
                } else {
                    offered.join(" and ")
                }
            ))
        }
    }
}

/// Instance names unique in the process (an FMU may keep one table of its instances).
fn instance_name() -> String {
    static COUNT: AtomicUsize = AtomicUsize::new(0);
    format!("ppctl-plant-{}", COUNT.fetch_add(1, Ordering::Relaxed))
}

/// A problem of the plant FMU: the key it belongs to and what is wrong.
pub type Refusal = (&'static str, String);

impl FmuPlant {
    /// Opens `spec.path`, checks every name against its model description, and makes and
    /// initialises an instance at $t_0 = 0$ for a run to `stop_time`; `initial_state` (if any)
    /// is set as the start values of `states`. `sampled` says whether the run is sampled-data.
    pub fn new(
        spec: &FmuSpec,
        initial_state: &[f64],
        stop_time: f64,
        sampled: bool,
    ) -> Result<Self, Refusal> {
        let fmu = open(Path::new(&spec.path)).map_err(|e| ("plant.path", e))?;
        let md = fmu.description();
        let interface = interface(&fmu, spec.interface).map_err(|e| ("plant.interface", e))?;
        let input = md
            .check_input(&spec.input)
            .map_err(|e| ("plant.input", e.to_string()))?
            .value_reference;
        let disturbance = match &spec.disturbance_input {
            None => None,
            Some(name) => Some(
                md.check_input(name)
                    .map_err(|e| ("plant.disturbance_input", e.to_string()))?
                    .value_reference,
            ),
        };
        let mut states = Vec::new();
        for name in &spec.states {
            let v = md
                .check_readable(name)
                .map_err(|e| ("plant.states", e.to_string()))?;
            states.push(v.value_reference);
        }
        let mut start = Vec::new();
        for (name, &value) in &spec.parameters {
            let v = md
                .check_parameter(name)
                .map_err(|e| ("plant.parameters", e.to_string()))?;
            start.push((v.value_reference, value));
        }
        for (name, &value) in spec.states.iter().zip(initial_state) {
            let v = md
                .check_start(name)
                .map_err(|e| ("plant.initial_state", e.to_string()))?;
            start.push((v.value_reference, value));
        }
        let mut position = Vec::new();
        if interface == FmuInterface::ModelExchange {
            if md.number_of_event_indicators > 0 {
                return Err((
                    "plant.path",
                    format!(
                        "{}: the FMU has {} event indicators; state events are not located by \
                         ppctl's integrators, so a model-exchange FMU must have none (its \
                         co-simulation interface, if it has one, handles its own events: \
                         interface = \"co-simulation\")",
                        spec.path, md.number_of_event_indicators
                    ),
                ));
            }
            let nx = md.continuous_states.len();
            for name in &spec.states {
                match md.state_position(name) {
                    Some(p) => position.push(p),
                    None => {
                        return Err((
                            "plant.states",
                            format!(
                                "`{name}` is not a continuous state of {}: for model exchange, \
                                 `states` must be its {nx} continuous states ({}), in the \
                                 order of ξ",
                                spec.path,
                                state_names(&fmu)
                            ),
                        ))
                    }
                }
            }
            if nx != spec.states.len() {
                return Err((
                    "plant.states",
                    format!(
                        "{} has {nx} continuous states ({}) and `states` names {}: for model \
                         exchange the loop's state is ξ, so `states` must name all of them",
                        spec.path,
                        state_names(&fmu),
                        spec.states.len()
                    ),
                ));
            }
        } else if !sampled {
            let rate = md
                .default_experiment
                .step_size
                .map(|h| format!(" (its default step {h} s is `rate = {}`)", 1.0 / h))
                .unwrap_or_default();
            return Err((
                "sampled",
                format!(
                    "{} runs as co-simulation, which steps itself between the controller's \
                     samples: give `[sampled] rate`{rate}",
                    spec.path
                ),
            ));
        }
        let experiment = Experiment {
            stop_time: Some(stop_time),
            ..Experiment::starting_at(0.0)
        };
        let name = instance_name();
        let instance = match interface {
            FmuInterface::ModelExchange => {
                let me = fmu
                    .model_exchange(&name, &start, &experiment)
                    .map_err(|e| ("plant.path", e.to_string()))?;
                if let Some(t) = me.next_time_event() {
                    return Err((
                        "plant.path",
                        format!(
                            "{}: the FMU announces a time event at t = {t}; events are not \
                             handled by ppctl's integrators (try interface = \"co-simulation\")",
                            spec.path
                        ),
                    ));
                }
                Instance::ModelExchange(me)
            }
            _ => Instance::CoSimulation(
                fmu.co_simulation(&name, &start, &experiment)
                    .map_err(|e| ("plant.path", e.to_string()))?,
            ),
        };
        let nx = position.len();
        Ok(Self {
            instance,
            _fmu: fmu,
            states,
            input,
            disturbance,
            position,
            fmu_x: vec![0.0; nx],
            fmu_dx: vec![0.0; nx],
        })
    }

    /// $\xi(0)$: the values of `states` after initialisation.
    pub fn initial_state(&mut self) -> Result<Vec<f64>, String> {
        let mut x = vec![0.0; self.states.len()];
        match &mut self.instance {
            Instance::ModelExchange(me) => me.get_real(&self.states, &mut x),
            Instance::CoSimulation(cs) => cs.get_real(&self.states, &mut x),
        }
        .map_err(|e| e.to_string())?;
        Ok(x)
    }

    /// Sets $u_\mu$ and $d$ on the FMU's inputs at `t`.
    fn set_inputs(&mut self, t: f64, u: f64, d: f64) -> Result<(), SimError> {
        let (vr, values) = ([self.input, self.disturbance.unwrap_or(0)], [u, d]);
        let len = if self.disturbance.is_some() { 2 } else { 1 };
        match &mut self.instance {
            Instance::ModelExchange(me) => me.set_real(&vr[..len], &values[..len]),
            Instance::CoSimulation(cs) => cs.set_real(&vr[..len], &values[..len]),
        }
        .map_err(|e| failed(t, &e))
    }
}

/// The continuous states' names, for a message.
fn state_names(fmu: &Fmu) -> String {
    let md = fmu.description();
    let names: Vec<&str> = md
        .continuous_states
        .iter()
        .map(|&i| md.variables[i].name.as_str())
        .collect();
    names.join(", ")
}

/// The failure of an FMU call, for the loop.
fn failed(t: f64, e: &ImportError) -> SimError {
    SimError::PlantModel {
        t,
        message: e.to_string(),
    }
}

impl Dynamics for FmuPlant {
    fn order(&self) -> usize {
        self.states.len()
    }

    fn known_drift(&self, _: f64, _: &[f64]) -> Option<f64> {
        None
    }

    fn derivatives(
        &mut self,
        t: f64,
        x: &[f64],
        u: f64,
        d: f64,
        dx: &mut [f64],
    ) -> Result<(), SimError> {
        ppctl_sim::check_terms(t, [("d", d), ("u", u)])?;
        for (i, &p) in self.position.iter().enumerate() {
            self.fmu_x[p] = x[i];
        }
        self.set_inputs(t, u, d)?;
        let Instance::ModelExchange(me) = &mut self.instance else {
            return Err(SimError::NeedsSampling);
        };
        me.set_time(t).map_err(|e| failed(t, &e))?;
        me.set_continuous_states(&self.fmu_x)
            .map_err(|e| failed(t, &e))?;
        me.get_derivatives(&mut self.fmu_dx)
            .map_err(|e| failed(t, &e))?;
        for (i, &p) in self.position.iter().enumerate() {
            dx[i] = self.fmu_dx[p];
        }
        Ok(())
    }

    fn steps_itself(&self) -> bool {
        matches!(self.instance, Instance::CoSimulation(_))
    }

    fn advance(&mut self, t: f64, h: f64, x: &mut [f64], u: f64, d: f64) -> Result<(), SimError> {
        ppctl_sim::check_terms(t, [("d", d), ("u", u)])?;
        self.set_inputs(t, u, d)?;
        let Instance::CoSimulation(cs) = &mut self.instance else {
            return Err(SimError::PlantModel {
                t,
                message: "a model-exchange FMU does not step itself".into(),
            });
        };
        cs.do_step(t, h).map_err(|e| failed(t, &e))?;
        cs.get_real(&self.states, x).map_err(|e| failed(t + h, &e))
    }
}
