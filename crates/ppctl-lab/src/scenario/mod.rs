//! Scenario files: a whole run — plant, reference, disturbance, actuator, controller,
//! integrator, sampled-data settings — in one TOML file, validated key by key.
//!
//! Reading goes: TOML text ([`parse_tree`]) → `--set key=value` overrides on the tree
//! ([`apply_set`], [`set_value`]) → resolution by the key declarations ([`resolve`]: every
//! default filled, every type, range and rule across keys checked, into a typed [`Spec`]) →
//! the closed loop itself ([`build`]). Every key is declared once, in [`sections`] or in its
//! controller kind's module of [`controllers`]; [`keys`] lists them for a scenario, and the key
//! tables of `docs/scenarios.md` are made from that list. Every failure is a
//! [`ScenarioError`] naming the file, the key and the value.

pub mod build;
pub mod controllers;
mod error;
pub(crate) mod fmu_plant;
pub mod key;
pub mod keys;
mod overrides;
pub mod resolve;
pub mod sections;
pub mod spec;

pub use build::Built;
pub use error::{Problem, ScenarioError};
pub(crate) use overrides::read_with_own_sets;
pub use overrides::{apply_set, apply_sets, set_value};
pub use spec::{ControllerKind, Spec};

use std::path::Path;

/// A scenario read, overridden, defaulted and validated (but not yet built).
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// Where it came from, for messages.
    pub origin: String,
    /// Every key, defaults filled in.
    pub spec: Spec,
    /// The `--set key=value` overrides it was made with, in order.
    pub overrides: Vec<String>,
}

/// What produced a run beyond its scenario file, as every output records it: the overrides,
/// the integrator, the sampling and the noise.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Provenance {
    /// The `--set` overrides, in order.
    pub overrides: Vec<String>,
    /// `rk4, dt = 0.0001`, `dopri5, rtol = 1e-8, atol = 1e-10`, …
    pub integrator: String,
    /// `continuous`, or the controller's rate: `sampled at 50 Hz`.
    pub sampling: String,
    /// `none`, or the standard deviations on ξ₁…ξₙ and the seed.
    pub noise: String,
}

impl Provenance {
    /// One line for a figure's subtitle or a report: `rk4, dt = 0.0001 · continuous · noise
    /// none · --set a=1 --set b=2`.
    pub fn line(&self) -> String {
        let mut s = format!(
            "{} · {} · noise {}",
            self.integrator, self.sampling, self.noise
        );
        if !self.overrides.is_empty() {
            let sets: Vec<String> = self
                .overrides
                .iter()
                .map(|o| format!("--set {o}"))
                .collect();
            s.push_str(" · ");
            s.push_str(&sets.join(" "));
        }
        s
    }
}

impl Scenario {
    /// Reads `path`, applies `sets` (`key=value`, dotted keys), resolves and validates.
    pub fn load(path: &Path, sets: &[String]) -> Result<Self, ScenarioError> {
        let (text, origin) = read_text(path)?;
        let mut tree = parse_tree(&text, &origin)?;
        anchor_paths(&mut tree, path.parent().unwrap_or(Path::new("")));
        Self::from_tree_with_sets(tree, &origin, sets)
    }

    /// As [`load`](Self::load), from text; `origin` names it in messages.
    pub fn parse(text: &str, origin: &str, sets: &[String]) -> Result<Self, ScenarioError> {
        Self::from_tree_with_sets(parse_tree(text, origin)?, origin, sets)
    }

    /// As [`from_tree`](Self::from_tree), after applying `sets` (`key=value`) to `tree`, and
    /// recording them as its overrides.
    pub fn from_tree_with_sets(
        mut tree: toml::Table,
        origin: &str,
        sets: &[String],
    ) -> Result<Self, ScenarioError> {
        apply_sets(&mut tree, sets).map_err(|p| invalid(origin, p))?;
        Ok(Self::from_tree(tree, origin)?.with_overrides(sets))
    }

    /// The scenario, recording `sets` as the overrides it was made with (for a tree to which
    /// the caller applied them).
    pub fn with_overrides(mut self, sets: &[String]) -> Self {
        self.overrides = sets.to_vec();
        self
    }

    /// What produced its runs beyond the file (see [`Provenance`]).
    pub fn provenance(&self) -> Provenance {
        let sim = &self.spec.simulation;
        let integrator = match sim.integrator {
            spec::IntegratorKind::Rk4 => format!("rk4, dt = {}", sim.dt),
            spec::IntegratorKind::Euler => format!("euler, dt = {}", sim.dt),
            spec::IntegratorKind::Dopri5 => {
                format!("dopri5, rtol = {:e}, atol = {:e}", sim.rtol, sim.atol)
            }
        };
        let (sampling, noise) = match &self.spec.sampled {
            None => ("continuous".to_string(), "none".to_string()),
            Some(z) => (
                format!("sampled at {} Hz", z.rate),
                if z.noise_std.iter().all(|&s| s == 0.0) {
                    "none".to_string()
                } else {
                    let sd: Vec<String> = z.noise_std.iter().map(f64::to_string).collect();
                    format!("σ = [{}], seed {}", sd.join(", "), z.seed)
                },
            ),
        };
        Provenance {
            overrides: self.overrides.clone(),
            integrator,
            sampling,
            noise,
        }
    }

    /// Reads, resolves and validates a tree (from [`parse_tree`], with overrides applied by
    /// [`apply_set`] or [`set_value`]); `origin` names it in messages. A study parses its
    /// scenario once and calls this for each run's tree.
    pub fn from_tree(tree: toml::Table, origin: &str) -> Result<Self, ScenarioError> {
        let spec = resolve::resolve(&tree).map_err(|p| invalid(origin, p))?;
        Ok(Self {
            origin: origin.to_string(),
            spec,
            overrides: Vec::new(),
        })
    }

    /// What is valid but likely not meant, one sentence each: in a sampled run, a bandwidth
    /// of the law's internal dynamics $\omega$ with $\omega T_s > 0.2$, where forward Euler
    /// over a period turns marginal (it is unstable from 2).
    pub fn warnings(&self) -> Vec<String> {
        let Some(sampled) = &self.spec.sampled else {
            return Vec::new();
        };
        let ts = 1.0 / sampled.rate;
        let c = &self.spec.controller;
        let mut out = Vec::new();
        for key in c.kind.law().bandwidths {
            let values = c
                .numbers(key)
                .or_else(|| c.number(key).map(|v| vec![v]))
                .unwrap_or_default();
            for (i, w) in values.iter().enumerate() {
                if w * ts > 0.2 {
                    let name = if c.get(key).is_some_and(toml::Value::is_array) {
                        format!("controller.{key}[{i}]")
                    } else {
                        format!("controller.{key}")
                    };
                    out.push(format!(
                        "{}: {name} = {w} at sampled.rate = {} gives {name}·Ts = {:.3} > 0.2: \
                         its forward-Euler discretisation is marginal; raise the rate or lower \
                         the bandwidth",
                        self.origin,
                        sampled.rate,
                        w * ts
                    ));
                }
            }
        }
        out
    }

    /// The resolved scenario as a TOML tree, every default written out.
    pub fn resolved_tree(&self) -> toml::Table {
        match toml::Value::try_from(&self.spec) {
            Ok(toml::Value::Table(t)) => t,
            _ => toml::Table::new(),
        }
    }

    /// The resolved scenario as TOML, every default written out.
    pub fn to_toml(&self) -> String {
        toml::to_string(&self.spec).unwrap_or_else(|e| format!("# cannot print: {e}\n"))
    }

    /// Builds the closed loop, parsing the expressions and checking the initial point.
    pub fn build(&self) -> Result<Built, ScenarioError> {
        build::build(&self.spec).map_err(|p| invalid(&self.origin, p))
    }
}

/// The TOML tree of a scenario's text, not yet read as a scenario; `origin` names it in
/// messages.
pub fn parse_tree(text: &str, origin: &str) -> Result<toml::Table, ScenarioError> {
    toml::from_str(text).map_err(|e| syntax(origin, text, &e))
}

fn invalid(origin: &str, problems: Vec<Problem>) -> ScenarioError {
    ScenarioError::Invalid {
        file: origin.to_string(),
        problems,
    }
}

/// Makes a relative `plant.path` (an FMU plant's file) start at `dir`, the scenario file's
/// folder, so that the scenario means the same file from wherever it is run. A path given by
/// `--set` afterwards is the caller's, relative to the working folder.
pub fn anchor_paths(tree: &mut toml::Table, dir: &Path) {
    let Some(toml::Value::Table(plant)) = tree.get_mut("plant") else {
        return;
    };
    if plant.get("kind").and_then(toml::Value::as_str) != Some("fmu") {
        return;
    }
    if let Some(toml::Value::String(path)) = plant.get_mut("path") {
        if Path::new(path.as_str()).is_relative() {
            let joined = dir.join(path.as_str());
            *path = std::path::absolute(&joined)
                .unwrap_or(joined)
                .display()
                .to_string();
        }
    }
}

/// The text of `path` and its name for messages; a file that cannot be read is
/// [`ScenarioError::Io`].
pub(crate) fn read_text(path: &Path) -> Result<(String, String), ScenarioError> {
    let origin = path.display().to_string();
    match std::fs::read_to_string(path) {
        Ok(text) => Ok((text, origin)),
        Err(e) => Err(ScenarioError::Io {
            file: origin,
            message: e.to_string(),
        }),
    }
}

pub(crate) fn syntax(origin: &str, text: &str, e: &toml::de::Error) -> ScenarioError {
    let (line, column) = e.span().map_or((1, 1), |span| {
        let before = &text[..span.start.min(text.len())];
        let line = before.matches('\n').count() + 1;
        let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
        (line, column)
    });
    ScenarioError::Syntax {
        file: origin.to_string(),
        line,
        column,
        message: e.message().trim().to_string(),
    }
}

/// The nearest of `candidates` to `word`, if near enough to be a likely typo.
pub(crate) fn nearest<'a>(
    word: &str,
    candidates: impl IntoIterator<Item = &'a str>,
) -> Option<&'a str> {
    candidates
        .into_iter()
        .map(|c| (strsim::damerau_levenshtein(word, c), c))
        .filter(|&(d, c)| d <= 2.max(c.len() / 3))
        .min_by_key(|&(d, _)| d)
        .map(|(_, c)| c)
}
