//! Scenario files: a whole run — plant, reference, disturbance, actuator, controller,
//! integrator, sampled-data settings — in one TOML file, validated key by key.
//!
//! Reading goes: TOML text ([`parse_tree`]) → `--set key=value` overrides on the tree
//! ([`apply_set`], [`set_value`]) → serde with the path
//! of every key ([`schema`]) → defaults that depend on other keys and range checks
//! ([`resolve`]) → the closed loop itself ([`build`]). Every failure is a
//! [`ScenarioError`] naming the file, the key and the value; `docs/scenarios.md` documents
//! every key.

pub mod build;
mod error;
mod overrides;
pub mod resolve;
pub mod schema;

pub use build::Built;
pub use error::{Problem, ScenarioError};
pub use overrides::{apply_set, apply_sets, set_value};
pub use schema::ScenarioFile;

use std::path::Path;

/// A scenario read, overridden, defaulted and validated (but not yet built).
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// Where it came from, for messages.
    pub origin: String,
    /// Every key, defaults filled in.
    pub spec: ScenarioFile,
}

impl Scenario {
    /// Reads `path`, applies `sets` (`key=value`, dotted keys), resolves and validates.
    pub fn load(path: &Path, sets: &[String]) -> Result<Self, ScenarioError> {
        let (text, origin) = read_text(path)?;
        Self::parse(&text, &origin, sets)
    }

    /// As [`load`](Self::load), from text; `origin` names it in messages.
    pub fn parse(text: &str, origin: &str, sets: &[String]) -> Result<Self, ScenarioError> {
        let mut tree = parse_tree(text, origin)?;
        apply_sets(&mut tree, sets).map_err(|p| invalid(origin, p))?;
        Self::from_tree(tree, origin)
    }

    /// Reads, resolves and validates a tree (from [`parse_tree`], with overrides applied by
    /// [`apply_set`] or [`set_value`]); `origin` names it in messages. A study parses its
    /// scenario once and calls this for each run's tree.
    pub fn from_tree(tree: toml::Table, origin: &str) -> Result<Self, ScenarioError> {
        let tree = toml::Value::Table(tree);
        let spec: ScenarioFile = serde_path_to_error::deserialize(tree.clone())
            .map_err(|e| invalid(origin, vec![serde_problem(&tree, &e)]))?;
        let spec = resolve::resolve(spec).map_err(|p| invalid(origin, p))?;
        Ok(Self {
            origin: origin.to_string(),
            spec,
        })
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

pub(super) fn entry_repr(v: &toml::Value) -> String {
    match v {
        toml::Value::String(s) => format!("{s:?}"),
        other => other.to_string(),
    }
}

/// The value at a dotted path of the tree, as written, or `(missing)`.
fn value_at(tree: &toml::Value, path: &str) -> String {
    let mut node = tree;
    for part in path.split('.') {
        let (name, index) = match part.split_once('[') {
            Some((n, rest)) => (n, rest.trim_end_matches(']').parse::<usize>().ok()),
            None => (part, None),
        };
        let next = node.get(name).and_then(|v| match index {
            Some(i) => v.get(i),
            None => Some(v),
        });
        match next {
            Some(v) => node = v,
            None => return "(missing)".into(),
        }
    }
    entry_repr(node)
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

/// Turns serde's message into a problem with the key's full path and a suggestion.
fn serde_problem(tree: &toml::Value, e: &serde_path_to_error::Error<toml::de::Error>) -> Problem {
    let path = e.path().to_string();
    let message = e.inner().message().trim().to_string();
    // "unknown field `x`, expected one of `a`, `b`" / "unknown variant `x`, expected …"
    let quoted: Vec<&str> = message.split('`').skip(1).step_by(2).collect();
    let suggestion = |what: &str| {
        let (word, allowed) = quoted.split_first()?;
        let hint = nearest(word, allowed.iter().copied())
            .map(|n| format!("; did you mean `{n}`?"))
            .unwrap_or_default();
        Some(format!(
            "unknown {what} `{word}`{hint} (allowed: {})",
            allowed.join(", ")
        ))
    };
    if message.starts_with("unknown field") {
        let word = quoted.first().copied().unwrap_or("");
        let key = if path == "." || path.is_empty() {
            word.to_string()
        } else if path.ends_with(word) {
            path.clone()
        } else {
            format!("{path}.{word}")
        };
        return Problem {
            value: value_at(tree, &key),
            key,
            message: suggestion("key").unwrap_or(message),
        };
    }
    if message.starts_with("unknown variant") {
        return Problem {
            value: value_at(tree, &path),
            key: path,
            message: suggestion("value").unwrap_or(message),
        };
    }
    let key = if path == "." {
        "(top level)".into()
    } else {
        path
    };
    Problem {
        value: value_at(tree, &key),
        key,
        message,
    }
}
