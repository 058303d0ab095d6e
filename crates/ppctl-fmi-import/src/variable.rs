//! The attributes of a model variable (causality, variability, `initial`, its type) and the
//! standard's version, as the model description reads them and the errors name them.

use std::fmt;

/// Which version of the standard an FMU follows: its `fmiVersion`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FmiVersion {
    /// `2.0` (any 2.0.x).
    Fmi2,
    /// `3.0` (any 3.0.x).
    Fmi3,
}

impl fmt::Display for FmiVersion {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            FmiVersion::Fmi2 => "FMI 2.0",
            FmiVersion::Fmi3 => "FMI 3.0",
        })
    }
}

/// `causality` of a variable.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Causality {
    /// `parameter`: set by the environment before initialisation (fixed) or at events
    /// (tunable).
    Parameter,
    /// `calculatedParameter`: computed by the FMU from parameters; read-only.
    CalculatedParameter,
    /// `structuralParameter` (FMI 3.0): a parameter that may change the FMU's structure (array
    /// sizes); settable only in configuration mode, which ppctl does not enter.
    StructuralParameter,
    /// `input`: set by the environment at any time.
    Input,
    /// `output`: computed by the FMU, to be read.
    Output,
    /// `local` (the default): internal, readable for inspection; continuous states often are.
    Local,
    /// `independent`: the time.
    Independent,
}

impl fmt::Display for Causality {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Causality::Parameter => "parameter",
            Causality::CalculatedParameter => "calculatedParameter",
            Causality::StructuralParameter => "structuralParameter",
            Causality::Input => "input",
            Causality::Output => "output",
            Causality::Local => "local",
            Causality::Independent => "independent",
        })
    }
}

/// `variability` of a variable.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Variability {
    /// `constant`: never changes; cannot be set.
    Constant,
    /// `fixed`: settable only before initialisation (`fmi2EnterInitializationMode`).
    Fixed,
    /// `tunable`: settable before initialisation and at events.
    Tunable,
    /// `discrete`: changes only at events.
    Discrete,
    /// `continuous` (the default): may change at any time; only Real variables can be.
    Continuous,
}

impl fmt::Display for Variability {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Variability::Constant => "constant",
            Variability::Fixed => "fixed",
            Variability::Tunable => "tunable",
            Variability::Discrete => "discrete",
            Variability::Continuous => "continuous",
        })
    }
}

/// `initial` of a variable: how its start value is meant.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Initial {
    /// `exact`: initialised with `start`; settable before initialisation.
    Exact,
    /// `approx`: `start` is an iteration start value; settable before initialisation.
    Approx,
    /// `calculated`: computed by the FMU during initialisation.
    Calculated,
}

impl fmt::Display for Initial {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Initial::Exact => "exact",
            Initial::Approx => "approx",
            Initial::Calculated => "calculated",
        })
    }
}

/// The type element of a variable (FMI 2.0), or the variable's element (FMI 3.0).
///
/// ppctl exchanges `Real` (2.0) and `Float64` (3.0) variables only
/// ([`is_real`](Self::is_real)); the others are listed so that a refusal can name them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum VariableKind {
    /// `<Real>` (FMI 2.0): a C `double`.
    Real,
    /// `<Integer>` (FMI 2.0).
    Integer,
    /// `<Boolean>`.
    Boolean,
    /// `<String>`.
    String,
    /// `<Enumeration>`.
    Enumeration,
    /// `<Float64>` (FMI 3.0): a C `double`, as a 2.0 `Real`.
    Float64,
    /// `<Float32>` (FMI 3.0).
    Float32,
    /// `<Int8>`, `<UInt8>`, … `<UInt64>` (FMI 3.0): the bits and whether signed.
    Int {
        /// 8, 16, 32 or 64.
        bits: u8,
        /// `Int…` (true) or `UInt…` (false).
        signed: bool,
    },
    /// `<Binary>` (FMI 3.0).
    Binary,
    /// `<Clock>` (FMI 3.0).
    Clock,
}

impl VariableKind {
    /// Whether the variable is a C `double` that `fmi2GetReal`/`fmi3GetFloat64` read: `Real`
    /// or `Float64`.
    pub fn is_real(self) -> bool {
        matches!(self, VariableKind::Real | VariableKind::Float64)
    }
}

impl fmt::Display for VariableKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            VariableKind::Real => f.write_str("Real"),
            VariableKind::Integer => f.write_str("Integer"),
            VariableKind::Boolean => f.write_str("Boolean"),
            VariableKind::String => f.write_str("String"),
            VariableKind::Enumeration => f.write_str("Enumeration"),
            VariableKind::Float64 => f.write_str("Float64"),
            VariableKind::Float32 => f.write_str("Float32"),
            VariableKind::Int { bits, signed } => {
                write!(f, "{}Int{bits}", if *signed { "" } else { "U" })
            }
            VariableKind::Binary => f.write_str("Binary"),
            VariableKind::Clock => f.write_str("Clock"),
        }
    }
}

/// The standard's default `initial` for a causality and variability (FMI 2.0.x, §2.2.7, the
/// table after the definition of `initial`; FMI 3.0's table is the same, with
/// `structuralParameter` as `parameter`): cases A (`exact`), B and C (`calculated`);
/// [`None`] for D and E (inputs, the independent variable) and the combinations the standard
/// does not allow.
pub fn default_initial(causality: Causality, variability: Variability) -> Option<Initial> {
    use Causality as C;
    use Variability as V;
    match (variability, causality) {
        (V::Constant, C::Output | C::Local) => Some(Initial::Exact),
        (V::Fixed | V::Tunable, C::Parameter | C::StructuralParameter) => Some(Initial::Exact),
        (V::Fixed | V::Tunable, C::CalculatedParameter | C::Local) => Some(Initial::Calculated),
        (V::Discrete | V::Continuous, C::Output | C::Local) => Some(Initial::Calculated),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_initial_table_of_the_standard() {
        use Causality as C;
        use Variability as V;
        assert_eq!(
            default_initial(C::Parameter, V::Fixed),
            Some(Initial::Exact)
        );
        assert_eq!(
            default_initial(C::Parameter, V::Tunable),
            Some(Initial::Exact)
        );
        assert_eq!(
            default_initial(C::CalculatedParameter, V::Tunable),
            Some(Initial::Calculated)
        );
        assert_eq!(
            default_initial(C::Output, V::Constant),
            Some(Initial::Exact)
        );
        assert_eq!(
            default_initial(C::Output, V::Discrete),
            Some(Initial::Calculated)
        );
        assert_eq!(
            default_initial(C::Local, V::Fixed),
            Some(Initial::Calculated)
        );
        assert_eq!(default_initial(C::Input, V::Continuous), None);
        assert_eq!(default_initial(C::Independent, V::Continuous), None);
        assert_eq!(default_initial(C::Parameter, V::Continuous), None);
    }
}
