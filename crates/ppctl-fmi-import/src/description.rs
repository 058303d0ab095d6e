//! The model description of an FMI 2.0 or 3.0 FMU (`modelDescription.xml`): what the FMU is
//! called, its interfaces, its variables and which of them are the continuous states, and the
//! checks of a variable named for a role (an input, a readable state, a parameter, a start
//! value). Reading it from the XML is `parse.rs`.

use std::path::PathBuf;

use crate::error::{ImportError, Result};
use crate::variable::{Causality, FmiVersion, Initial, Variability, VariableKind};

/// One `<ScalarVariable>` (FMI 2.0), or one scalar variable element (FMI 3.0).
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub struct ScalarVariable {
    /// `name`, unique in the FMU.
    pub name: String,
    /// `valueReference`, the handle `fmi2GetReal`/`fmi2SetReal` (`fmi3GetFloat64`/
    /// `fmi3SetFloat64`) take. Aliases share one.
    pub value_reference: u32,
    /// `description`.
    pub description: Option<String>,
    /// `causality` (default `local`).
    pub causality: Causality,
    /// `variability` (default `continuous`).
    pub variability: Variability,
    /// `initial`, or the standard's default for the causality and variability ([`None`] where
    /// the standard allows none: inputs, the independent variable, invalid combinations).
    pub initial: Option<Initial>,
    /// The type element.
    pub kind: VariableKind,
    /// `start`, as a number (Boolean `true` is 1; [`None`] for String, Binary and Clock
    /// variables).
    pub start: Option<f64>,
    /// `min` (of the variable, or else of its declared type).
    pub min: Option<f64>,
    /// `max` (of the variable, or else of its declared type).
    pub max: Option<f64>,
    /// `nominal` of a Real (of the variable, or else of its declared type).
    pub nominal: Option<f64>,
    /// `unit` of a Real (of the variable, or else of its declared type).
    pub unit: Option<String>,
    /// For the derivative of a continuous state: the index (into
    /// [`ModelDescription::variables`], 0-based) of that state; from the `derivative` attribute
    /// (FMI 2.0: a 1-based index; FMI 3.0: the state's value reference).
    pub derivative: Option<usize>,
}

/// `<ModelExchange>` or `<CoSimulation>`: an interface the FMU implements.
#[derive(Clone, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub struct Interface {
    /// `modelIdentifier`: the binary is `binaries/<platform>/<modelIdentifier>.<so|dylib|dll>`.
    pub model_identifier: String,
    /// `needsExecutionTool`: the binary needs a tool beside it (pythonfmu's: a Python).
    pub needs_execution_tool: bool,
    /// `canBeInstantiatedOnlyOncePerProcess`.
    pub can_be_instantiated_only_once_per_process: bool,
    /// `canGetAndSetFMUstate` (FMI 3.0: `canGetAndSetFMUState`).
    pub can_get_and_set_fmu_state: bool,
    /// `completedIntegratorStepNotNeeded` (model exchange only; `false` otherwise). FMI 3.0
    /// says the opposite, `needsCompletedIntegratorStep`; this is its negation there.
    pub completed_integrator_step_not_needed: bool,
    /// `canHandleVariableCommunicationStepSize` (co-simulation only; `false` otherwise).
    pub can_handle_variable_communication_step_size: bool,
}

/// `<DefaultExperiment>`: what the FMU's author suggests.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DefaultExperiment {
    /// `startTime`.
    pub start_time: Option<f64>,
    /// `stopTime`.
    pub stop_time: Option<f64>,
    /// `tolerance`.
    pub tolerance: Option<f64>,
    /// `stepSize`: for co-simulation, the suggested communication step.
    pub step_size: Option<f64>,
}

/// A parsed `modelDescription.xml` (FMI 2.0 or 3.0).
///
/// Indices into [`variables`](Self::variables) are 0-based; the XML's are 1-based.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub struct ModelDescription {
    /// The FMU file the description came from, named in every error.
    pub path: PathBuf,
    /// `fmiVersion`: `2.0` or `3.0`, or a minor version of either (anything else is
    /// refused).
    pub fmi_version: String,
    /// Which standard: from `fmiVersion`.
    pub version: FmiVersion,
    /// `modelName`.
    pub model_name: String,
    /// `guid` (FMI 2.0) or `instantiationToken` (FMI 3.0), which the binary checks at
    /// instantiation.
    pub guid: String,
    /// `description`.
    pub description: Option<String>,
    /// `generationTool`.
    pub generation_tool: Option<String>,
    /// `numberOfEventIndicators` (FMI 2.0, default 0), or the number of
    /// `<ModelStructure><EventIndicator>` (FMI 3.0).
    pub number_of_event_indicators: usize,
    /// `<ModelExchange>`, if the FMU offers it.
    pub model_exchange: Option<Interface>,
    /// `<CoSimulation>`, if the FMU offers it.
    pub co_simulation: Option<Interface>,
    /// `<DefaultExperiment>` (all [`None`] when absent).
    pub default_experiment: DefaultExperiment,
    /// `<ModelVariables>`, in order.
    pub variables: Vec<ScalarVariable>,
    /// `<ModelStructure><Outputs>` (FMI 3.0: `<Output>`): indices into `variables`.
    pub outputs: Vec<usize>,
    /// `<ModelStructure><Derivatives>` (FMI 3.0: `<ContinuousStateDerivative>`): indices into
    /// `variables` of $\dot x_1, …, \dot x_n$, the order of `fmi2GetDerivatives`
    /// (`fmi3GetContinuousStateDerivatives`).
    pub derivatives: Vec<usize>,
    /// The continuous states $x_1, …, x_n$ (indices into `variables`), in the order of
    /// `fmi2GetContinuousStates` (`fmi3GetContinuousStates`): the `derivative` attribute of
    /// each of `derivatives`.
    pub continuous_states: Vec<usize>,
}

/// The names listed in an unknown-variable error at most.
const MAX_LISTED: usize = 40;

/// The nearest of `candidates` to `word`, if near enough to be a likely typo (the rule of
/// ppctl-lab's scenario keys: Damerau–Levenshtein distance at most max(2, len/3)).
fn nearest<'a>(word: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    candidates
        .into_iter()
        .map(|c| (strsim::damerau_levenshtein(word, c), c))
        .filter(|&(d, c)| d <= 2.max(c.len() / 3))
        .min_by_key(|&(d, _)| d)
        .map(|(_, c)| c)
}

impl ModelDescription {
    /// The variable named `name`; an unknown name gets a did-you-mean over all names.
    pub fn variable(&self, name: &str) -> Result<&ScalarVariable> {
        self.find(name, "", |_| true)
    }

    /// The index into [`variables`](Self::variables) of the variable named `name`.
    pub fn index_of(&self, name: &str) -> Option<usize> {
        self.variables.iter().position(|v| v.name == name)
    }

    /// The first Real (Float64) variable with value reference `vr` (aliases share one).
    pub fn real_by_reference(&self, vr: u32) -> Option<&ScalarVariable> {
        self.variables
            .iter()
            .find(|v| v.value_reference == vr && v.kind.is_real())
    }

    /// Where the variable named `name` stands among the continuous states (0-based), if it is
    /// one.
    pub fn state_position(&self, name: &str) -> Option<usize> {
        let index = self.index_of(name)?;
        self.continuous_states.iter().position(|&s| s == index)
    }

    /// The variable `name`, checked to be a Real input (causality `input`): where ppctl's
    /// control u or the disturbance enters.
    pub fn check_input(&self, name: &str) -> Result<&ScalarVariable> {
        let v = self.find(name, "input", |v| {
            v.causality == Causality::Input && v.kind.is_real()
        })?;
        self.real(v)?;
        if v.causality != Causality::Input {
            return Err(self.wrong_causality(v, "an input (causality input)"));
        }
        Ok(v)
    }

    /// The variable `name`, checked to be a Real that evolves and can be read as a state ξ
    /// of the plant: causality `output` or `local`.
    pub fn check_readable(&self, name: &str) -> Result<&ScalarVariable> {
        let ok = |v: &ScalarVariable| matches!(v.causality, Causality::Output | Causality::Local);
        let v = self.find(name, "output or local", |v| ok(v) && v.kind.is_real())?;
        self.real(v)?;
        if !ok(v) {
            return Err(self.wrong_causality(v, "an output or a local variable"));
        }
        Ok(v)
    }

    /// The variable `name`, checked to be a Real parameter whose start value ppctl may set.
    ///
    /// ppctl sets parameters once, before `fmi2EnterInitializationMode`
    /// (`fmi3EnterInitializationMode`), where both standards let `fixed` and `tunable`
    /// parameters be set. Refused: other causalities (a `calculatedParameter` is computed by
    /// the FMU; an FMI 3.0 `structuralParameter` is settable only in configuration mode, which
    /// ppctl does not enter), and a parameter of any other variability (which the standard
    /// does not allow).
    pub fn check_parameter(&self, name: &str) -> Result<&ScalarVariable> {
        let ok = |v: &ScalarVariable| {
            v.causality == Causality::Parameter
                && matches!(v.variability, Variability::Fixed | Variability::Tunable)
        };
        let v = self.find(name, "parameter", |v| ok(v) && v.kind.is_real())?;
        self.real(v)?;
        if v.causality == Causality::StructuralParameter {
            return Err(self.wrong_causality(
                v,
                "a parameter (causality parameter, variability fixed or tunable; a structural \
                 parameter is settable only in configuration mode, which ppctl does not enter)",
            ));
        }
        if !ok(v) {
            return Err(self.wrong_causality(
                v,
                "a parameter (causality parameter, variability fixed or tunable)",
            ));
        }
        Ok(v)
    }

    /// The variable `name`, checked to be a Real whose start value may be set before
    /// initialisation: an input, a fixed or tunable parameter, or a variable with `initial`
    /// `exact` or `approx` that is not constant (how a plant's initial state is set); not an
    /// FMI 3.0 structural parameter (settable only in configuration mode).
    pub fn check_start(&self, name: &str) -> Result<&ScalarVariable> {
        let ok = |v: &ScalarVariable| {
            v.variability != Variability::Constant
                && v.causality != Causality::StructuralParameter
                && (matches!(v.causality, Causality::Input | Causality::Parameter)
                    || matches!(v.initial, Some(Initial::Exact | Initial::Approx)))
        };
        let v = self.find(name, "settable", |v| ok(v) && v.kind.is_real())?;
        self.real(v)?;
        if !ok(v) {
            return Err(self.wrong_causality(
                v,
                "a variable whose start can be set (initial exact or approx, not constant)",
            ));
        }
        Ok(v)
    }

    fn find(
        &self,
        name: &str,
        wanted: &'static str,
        fits: impl Fn(&ScalarVariable) -> bool,
    ) -> Result<&ScalarVariable> {
        if let Some(v) = self.variables.iter().find(|v| v.name == name) {
            return Ok(v);
        }
        let fitting: Vec<&str> = self
            .variables
            .iter()
            .filter(|v| fits(v))
            .map(|v| v.name.as_str())
            .collect();
        Err(ImportError::UnknownVariable {
            path: self.path.clone(),
            name: name.to_string(),
            wanted: if wanted.is_empty() { "model's" } else { wanted },
            suggestion: nearest(name, fitting.iter().copied()).map(str::to_string),
            allowed: fitting
                .iter()
                .take(MAX_LISTED)
                .map(|s| s.to_string())
                .collect(),
        })
    }

    fn real(&self, v: &ScalarVariable) -> Result<()> {
        if v.kind.is_real() {
            Ok(())
        } else {
            Err(ImportError::WrongType {
                path: self.path.clone(),
                name: v.name.clone(),
                kind: v.kind,
            })
        }
    }

    fn wrong_causality(&self, v: &ScalarVariable, wanted: &'static str) -> ImportError {
        ImportError::WrongCausality {
            path: self.path.clone(),
            name: v.name.clone(),
            causality: v.causality,
            variability: v.variability,
            wanted,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support::{parse, DUFFING, DUFFING3};

    #[test]
    fn checks_accept_the_right_variables() {
        let md = parse(DUFFING).unwrap();
        assert_eq!(md.check_input("u").unwrap().name, "u");
        assert_eq!(md.check_readable("x1").unwrap().name, "x1");
        assert_eq!(md.check_readable("x2").unwrap().name, "x2");
        assert_eq!(md.check_parameter("delta").unwrap().name, "delta");
        assert_eq!(md.check_parameter("h").unwrap().name, "h");
        assert_eq!(md.check_start("x1").unwrap().name, "x1");
        assert_eq!(md.check_start("delta").unwrap().name, "delta");
    }

    #[test]
    fn checks_refuse_the_wrong_causality_and_say_what_is_wanted() {
        let md = parse(DUFFING).unwrap();
        let refused = |r: Result<&ScalarVariable>| match r {
            Err(ImportError::WrongCausality { name, wanted, .. }) => (name, wanted),
            other => panic!("expected WrongCausality, got {other:?}"),
        };
        assert_eq!(refused(md.check_input("x1")).0, "x1");
        let (name, wanted) = refused(md.check_parameter("g"));
        assert_eq!(name, "g");
        assert!(wanted.contains("fixed or tunable"));
        refused(md.check_parameter("omega"));
        refused(md.check_parameter("u"));
        refused(md.check_readable("delta"));
        refused(md.check_readable("u"));
        refused(md.check_start("x2"));
        refused(md.check_start("g"));
        let e = md.check_parameter("omega").unwrap_err().to_string();
        assert!(
            e.contains("`omega` has causality calculatedParameter"),
            "{e}"
        );
        assert!(e.starts_with("test.fmu: "), "{e}");
    }

    #[test]
    fn checks_refuse_non_real_variables() {
        let md = parse(DUFFING).unwrap();
        match md.check_parameter("mode") {
            Err(ImportError::WrongType { name, kind, .. }) => {
                assert_eq!((name.as_str(), kind), ("mode", VariableKind::Integer))
            }
            other => panic!("expected WrongType, got {other:?}"),
        }
    }

    #[test]
    fn an_unknown_name_gets_a_did_you_mean_among_the_wanted_kind() {
        let md = parse(DUFFING).unwrap();
        match md.check_parameter("detla") {
            Err(ImportError::UnknownVariable {
                name,
                suggestion,
                allowed,
                wanted,
                ..
            }) => {
                assert_eq!(name, "detla");
                assert_eq!(suggestion.as_deref(), Some("delta"));
                assert_eq!(allowed, ["delta", "h"]);
                assert_eq!(wanted, "parameter");
            }
            other => panic!("expected UnknownVariable, got {other:?}"),
        }
        let e = md.check_input("uu").unwrap_err().to_string();
        assert_eq!(
            e,
            "test.fmu: no variable `uu` in modelDescription.xml; did you mean `u`?; the input variables are: u"
        );
        match md.variable("zzzzzz") {
            Err(ImportError::UnknownVariable { suggestion, .. }) => assert_eq!(suggestion, None),
            other => panic!("expected UnknownVariable, got {other:?}"),
        }
    }

    #[test]
    fn fmi3_checks_map_the_causalities_as_2_0_does() {
        let md = parse(DUFFING3).unwrap();
        assert_eq!(md.check_input("u").unwrap().name, "u");
        assert_eq!(md.check_readable("x1").unwrap().name, "x1");
        assert_eq!(md.check_readable("x2").unwrap().name, "x2");
        assert_eq!(md.check_parameter("delta").unwrap().name, "delta");
        assert_eq!(md.check_parameter("h").unwrap().name, "h");
        assert_eq!(md.check_start("x1").unwrap().name, "x1");
        let refused = |r: Result<&ScalarVariable>| match r {
            Err(ImportError::WrongCausality { name, wanted, .. }) => (name, wanted),
            other => panic!("expected WrongCausality, got {other:?}"),
        };
        refused(md.check_input("x1"));
        refused(md.check_parameter("omega"));
        refused(md.check_parameter("g"));
        refused(md.check_readable("delta"));
        refused(md.check_start("x2"));
        match md.check_parameter("f32") {
            Err(ImportError::WrongType { kind, .. }) => assert_eq!(kind, VariableKind::Float32),
            other => panic!("expected WrongType, got {other:?}"),
        }
        let e = md.check_parameter("f32").unwrap_err().to_string();
        assert!(
            e.contains("of type Float32") && e.contains("Float64"),
            "{e}"
        );
        // A structural parameter: settable in configuration mode only, refused saying so.
        let md = parse(&DUFFING3.replace(
            r#"<UInt16 name="n" valueReference="11" causality="structuralParameter" variability="fixed" start="3"/>"#,
            r#"<Float64 name="n" valueReference="11" causality="structuralParameter" variability="tunable" start="3"/>"#,
        ))
        .unwrap();
        let (name, wanted) = refused(md.check_parameter("n"));
        assert_eq!(name, "n");
        assert!(wanted.contains("configuration mode"), "{wanted}");
        refused(md.check_start("n"));
        let e = md.check_parameter("n").unwrap_err().to_string();
        assert!(e.contains("`n` has causality structuralParameter"), "{e}");
        // Did-you-mean among the 3.0 parameters.
        match md.check_parameter("detla") {
            Err(ImportError::UnknownVariable {
                suggestion,
                allowed,
                ..
            }) => {
                assert_eq!(suggestion.as_deref(), Some("delta"));
                assert_eq!(allowed, ["delta", "h"]);
            }
            other => panic!("expected UnknownVariable, got {other:?}"),
        }
    }
}
