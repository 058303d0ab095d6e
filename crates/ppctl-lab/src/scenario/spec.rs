//! A scenario resolved: every key present with its value, typed. It is made from the tree that
//! [`resolve`](super::resolve::resolve) fills by the key declarations, so it carries no default
//! of its own; printed, it is the scenario with every default written out.

use super::controllers::{self, LawKind};
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::collections::BTreeMap;

/// A whole scenario, resolved.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Spec {
    /// A short name, for reports.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// What the scenario shows.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
    /// `[parameters]`: named numbers every expression may use.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub parameters: BTreeMap<String, f64>,
    /// `[simulation]`.
    pub simulation: Simulation,
    /// `[plant]`.
    pub plant: Plant,
    /// `[reference]`.
    pub reference: Reference,
    /// `[disturbance]`.
    pub disturbance: Disturbance,
    /// `[actuator]`.
    pub actuator: Actuator,
    /// `[controller]`.
    pub controller: ControllerSpec,
    /// `[sampled]`: present = sampled-data mode.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sampled: Option<Sampled>,
    /// `[compare]`: the controllers `ppctl compare` runs this scenario with (see
    /// [`compare`](crate::compare)); a single run ignores it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub compare: Option<toml::Table>,
}

/// Integrator names.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum IntegratorKind {
    /// Classical RK4, fixed step.
    Rk4,
    /// Explicit Euler, fixed step.
    Euler,
    /// Dormand–Prince 5(4), adaptive.
    Dopri5,
}

/// `[simulation]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Simulation {
    /// End time (s).
    pub duration: f64,
    /// The integrator.
    pub integrator: IntegratorKind,
    /// Step of the fixed-step integrators (s).
    pub dt: f64,
    /// Relative tolerance (dopri5).
    pub rtol: f64,
    /// Absolute tolerance (dopri5).
    pub atol: f64,
    /// Smallest step (dopri5).
    pub h_min: f64,
    /// Step limit (dopri5).
    pub max_steps: u64,
    /// Past this, a state, $e$, $\mu$ or $u_\mu$ stops the run as diverged.
    pub divergence_bound: f64,
    /// Interval between recorded samples (s).
    pub record_interval: f64,
}

/// `[plant]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Plant {
    /// The kind and its own keys.
    #[serde(flatten)]
    pub model: PlantModel,
    /// $\xi(0)$; empty for an FMU plant that takes its own start values.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub initial_state: Vec<f64>,
}

impl Plant {
    /// The order $n$.
    pub fn order(&self) -> usize {
        match &self.model {
            PlantModel::OneLink { .. } => 2,
            PlantModel::ThirdOrder { .. } => 3,
            PlantModel::Chain { order, .. } => *order,
            PlantModel::Fmu(fmu) => fmu.states.len(),
        }
    }
}

/// A plant kind with its keys.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum PlantModel {
    /// The one-link manipulator (4.1).
    OneLink {
        /// $J$.
        inertia: f64,
        /// $B$.
        damping: f64,
        /// $M$.
        mass: f64,
        /// $G$.
        gravity: f64,
        /// $q$.
        length: f64,
    },
    /// The built-in third-order example.
    ThirdOrder {
        /// $a_1$.
        a1: f64,
        /// $a_2$.
        a2: f64,
        /// $a_3$.
        a3: f64,
        /// $b$.
        b: f64,
    },
    /// A chain of `order` integrators with `f` an expression.
    Chain {
        /// $n$.
        order: usize,
        /// $f(t, x_1..x_n)$.
        f: String,
    },
    /// A model of the user's own, as an FMI 2.0 or 3.0 FMU.
    Fmu(FmuPlant),
}

/// `[plant] kind = "fmu"`: which FMU, and which of its variables are what.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FmuPlant {
    /// The FMU file (made absolute against the scenario file's folder when it is loaded).
    pub path: String,
    /// The input that receives $u_\mu$.
    pub input: String,
    /// The variables that are $\xi_1 \dots \xi_n$.
    pub states: Vec<String>,
    /// The input that receives $d$, if any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub disturbance_input: Option<String>,
    /// `auto`, `model-exchange` or `co-simulation`.
    pub interface: FmuInterface,
    /// Start values of the FMU's parameters, by name.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub parameters: BTreeMap<String, f64>,
}

/// Which interface of a plant FMU runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum FmuInterface {
    /// Model exchange where the FMU has it, else co-simulation.
    Auto,
    /// The derivatives, integrated by ppctl.
    ModelExchange,
    /// The FMU's own `doStep`, in the sampled loop.
    CoSimulation,
}

/// `[reference]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Reference {
    /// $\xi_d(t)$.
    pub yd: String,
}

/// `[disturbance]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Disturbance {
    /// $d(t, x_1..x_n)$.
    pub d: String,
}

/// `[actuator]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum Actuator {
    /// $u_\mu = \mu$.
    None,
    /// The dead-zone (2.2).
    DeadZone {
        /// $m$.
        slope: f64,
        /// $\bar\mu$.
        right: f64,
        /// $\underline\mu$.
        left: f64,
    },
    /// A clamp to `[min, max]`.
    Saturation {
        /// Lower limit.
        min: f64,
        /// Upper limit.
        max: f64,
    },
}

impl Actuator {
    /// The dead-zone's slope $m$, if it is a dead-zone.
    pub fn slope(&self) -> Option<f64> {
        match *self {
            Actuator::DeadZone { slope, .. } => Some(slope),
            _ => None,
        }
    }
}

/// A controller kind: an entry of [`KINDS`](controllers::KINDS), named as a scenario names it.
#[derive(Clone, Copy)]
pub struct ControllerKind(&'static LawKind);

impl ControllerKind {
    /// Every kind, in the order a comparison lists them.
    pub fn all() -> impl Iterator<Item = ControllerKind> {
        controllers::KINDS.iter().map(|k| ControllerKind(k))
    }

    /// The kind a scenario names `name`.
    pub fn from_name(name: &str) -> Option<Self> {
        controllers::find(name).map(ControllerKind)
    }

    /// Its name: `proposed`, `ppc-lc`, ….
    pub fn name(self) -> &'static str {
        self.0.name
    }

    /// Its declaration: keys, orders, how it is built.
    pub fn law(self) -> &'static LawKind {
        self.0
    }

    /// The names of the keys of `[controller]` it reads, its own after the common `ts`, `slope`
    /// (the funnel's are in `[controller.funnel]`).
    pub fn keys(self) -> Vec<&'static str> {
        let common = controllers::COMMON.iter().map(|k| k.name);
        common.chain(self.0.own_keys().map(|k| k.name)).collect()
    }

    /// Whether it controls a plant of order `n`.
    pub fn fits(self, n: usize) -> bool {
        self.0.fits(n)
    }
}

impl PartialEq for ControllerKind {
    fn eq(&self, other: &Self) -> bool {
        self.0.name == other.0.name
    }
}

impl Eq for ControllerKind {}

impl std::hash::Hash for ControllerKind {
    fn hash<H: std::hash::Hasher>(&self, state: &mut H) {
        self.0.name.hash(state);
    }
}

impl std::fmt::Debug for ControllerKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{:?}", self.0.name)
    }
}

impl Serialize for ControllerKind {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.0.name)
    }
}

impl<'de> Deserialize<'de> for ControllerKind {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let name = String::deserialize(d)?;
        ControllerKind::from_name(&name)
            .ok_or_else(|| serde::de::Error::custom(format!("unknown controller kind `{name}`")))
    }
}

/// `[controller]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ControllerSpec {
    /// The kind.
    pub kind: ControllerKind,
    /// Preset time $t_s$ of the funnel.
    pub ts: f64,
    /// The slope $m$ the law divides by.
    pub slope: f64,
    /// The kind's own keys (subtables `observer`, `fuzzy` among them), every one resolved;
    /// the kind's module reads them typed.
    #[serde(flatten)]
    pub params: toml::Table,
    /// `[controller.funnel]`.
    pub funnel: FunnelSpec,
}

impl ControllerSpec {
    /// The kind's key at the dotted path `key` (`k`, `observer.c1`).
    pub fn get(&self, key: &str) -> Option<&toml::Value> {
        super::key::at(&self.params, key)
    }

    /// The kind's number at `key`.
    pub fn number(&self, key: &str) -> Option<f64> {
        self.get(key).and_then(super::key::as_number)
    }

    /// The kind's array of numbers at `key`.
    pub fn numbers(&self, key: &str) -> Option<Vec<f64>> {
        let items = self.get(key)?.as_array()?;
        items.iter().map(super::key::as_number).collect()
    }
}

/// `[controller.funnel]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FunnelSpec {
    /// The bounds, by transform.
    #[serde(flatten)]
    pub bounds: FunnelBounds,
    /// The shape of each bound, by kind.
    #[serde(flatten)]
    pub shape: FunnelShape,
}

/// The funnel's bounds and the transformation that reads them.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "transform", rename_all = "lowercase")]
pub enum FunnelBounds {
    /// (2.11): $h_{low} < e < h_{up}$.
    Log {
        /// $l_0$.
        lower0: f64,
        /// $l_a$.
        lower_inf: f64,
        /// $k_0$.
        upper0: f64,
        /// $k_a$.
        upper_inf: f64,
        /// The paper's ordering of the four.
        paper_ordering: bool,
    },
    /// Qiu's tan: $|e| < q(t)$.
    Tan {
        /// $q_0$.
        q0: f64,
        /// $q_\infty$.
        q_inf: f64,
    },
}

/// The shape of a bound between its start and its final value.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum FunnelShape {
    /// (2.8)/(2.13), of order $m$.
    Polynomial {
        /// $m$.
        order: u32,
    },
    /// Qiu's (4.3).
    Fractional {
        /// $l$.
        l: f64,
    },
    /// $(\rho_0 - \rho_\infty)e^{-at} + \rho_\infty$.
    Exponential {
        /// $a$.
        rate: f64,
    },
}

/// `[sampled]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Sampled {
    /// Controller rate (Hz).
    pub rate: f64,
    /// Standard deviation of the measurement noise on each state (empty: none).
    pub noise_std: Vec<f64>,
    /// Noise seed.
    pub seed: u64,
}
