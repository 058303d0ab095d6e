//! `--set key=value` overrides on the TOML tree of a scenario, before it is read: the one
//! mechanism by which the command line and a study's axes change a key.
//!
//! A key is a dotted path. A part names a key of a table, or, where the path has reached an
//! array, an element by its index from 0: `plant.initial_state.0`, `controller.k.1`.

use super::error::{Problem, ScenarioError};
use super::key::repr as entry_repr;
use super::resolve;

/// Reads the file of a study or a certificate: parses `text` as TOML, applies to its tree the
/// overrides of `sets` that start with `prefix` (`"study."`, `"certify."`) as `--set` applies
/// them to a scenario, and deserializes the tree, naming the key of the first problem. Returns
/// the file and the other overrides, in order: those are the scenario's.
pub(crate) fn read_with_own_sets<T: serde::de::DeserializeOwned>(
    text: &str,
    origin: &str,
    sets: &[String],
    prefix: &str,
) -> Result<(T, Vec<String>), ScenarioError> {
    let invalid = |problems: Vec<Problem>| ScenarioError::Invalid {
        file: origin.to_string(),
        problems,
    };
    let (own, others): (Vec<String>, Vec<String>) =
        sets.iter().cloned().partition(|s| s.starts_with(prefix));
    let mut tree: toml::Table =
        toml::from_str(text).map_err(|e| super::syntax(origin, text, &e))?;
    for s in &own {
        apply_set(&mut tree, s).map_err(|p| invalid(vec![p]))?;
    }
    let file = serde_path_to_error::deserialize(toml::Value::Table(tree)).map_err(|e| {
        invalid(vec![Problem {
            key: e.path().to_string(),
            value: "(see the file)".into(),
            message: e.inner().message().trim().to_string(),
        }])
    })?;
    Ok((file, others))
}

/// Applies every `key=value` of `sets` in order; returns every problem found.
pub fn apply_sets<S: AsRef<str>>(tree: &mut toml::Table, sets: &[S]) -> Result<(), Vec<Problem>> {
    let problems: Vec<Problem> = sets
        .iter()
        .filter_map(|s| apply_set(tree, s.as_ref()).err())
        .collect();
    if problems.is_empty() {
        Ok(())
    } else {
        Err(problems)
    }
}

/// Applies one `key=value` override. The value is read as TOML (`3`, `1e-4`, `[2, 2, 2]`,
/// `true`, `"rk4"`); anything that is not TOML is taken as a string, so `integrator=dopri5`
/// works unquoted. An empty value (`key=`) removes the key, restoring its default. See
/// [`set_value`] for the path.
pub fn apply_set(tree: &mut toml::Table, set: &str) -> Result<(), Problem> {
    let (key, raw) = set.split_once('=').ok_or_else(|| Problem {
        key: "--set".into(),
        value: set.to_string(),
        message: "expected key=value, e.g. controller.ts=3".into(),
    })?;
    let value = (!raw.trim().is_empty()).then(|| {
        toml::from_str::<toml::Table>(&format!("v = {raw}"))
            .ok()
            .and_then(|mut t| t.remove("v"))
            .unwrap_or_else(|| toml::Value::String(raw.trim().to_string()))
    });
    set_value(tree, key.trim(), value).map_err(|mut p| {
        if p.key == "--set" {
            p.value = set.to_string();
        }
        p
    })
}

/// Sets the key at the dotted path `key` to `value`, or removes it (restoring its default) for
/// `None`. Missing tables are created. A part that meets an array is an index from 0 and sets
/// that element; an array the tree does not hold yet (`controller.k` left to its default) is
/// first filled with its default, so that `controller.k.1=3` changes one gain of the default
/// gains.
///
/// # Errors
///
/// A [`Problem`] naming the key: a path with an empty part; a path through a value that is
/// neither a table nor an array; an index that is not a number or beyond the array (the
/// message gives its length); the removal of an array element. Every other key is checked
/// when the tree is resolved, where an unknown one is refused with the nearest known, and when
/// it is built, where a parameter no expression reads is refused.
pub fn set_value(
    tree: &mut toml::Table,
    key: &str,
    value: Option<toml::Value>,
) -> Result<(), Problem> {
    let parts: Vec<&str> = key.split('.').collect();
    if parts.iter().any(|p| p.is_empty()) {
        return Err(Problem {
            key: "--set".into(),
            value: key.to_string(),
            message: "the key is empty or has an empty part".into(),
        });
    }
    if let Some(i) = missing_array(tree, &parts) {
        let array = parts[..i].join(".");
        match default_at(tree, &parts[..i]) {
            Some(default) if default.is_array() => set_value(tree, &array, Some(default))?,
            Some(other) => {
                return Err(Problem {
                    key: array,
                    value: entry_repr(&other),
                    message: format!("is not an array, so `{key}` cannot be set"),
                })
            }
            None => {
                return Err(Problem {
                    key: array.clone(),
                    value: "(missing)".into(),
                    message: format!(
                        "is not in the scenario and has no default here to index by `{key}`; \
                         set the whole array, e.g. `{array}=[…]`"
                    ),
                })
            }
        }
    }
    let mut node = Node::Table(tree);
    for (i, part) in parts.iter().enumerate() {
        let here = parts[..i].join(".");
        let last = i + 1 == parts.len();
        node = match node {
            Node::Table(t) if last => {
                match value {
                    Some(v) => t.insert(part.to_string(), v),
                    None => t.remove(*part),
                };
                return Ok(());
            }
            Node::Table(t) => {
                let entry = t
                    .entry(part.to_string())
                    .or_insert_with(|| toml::Value::Table(toml::Table::new()));
                Node::of(entry, &parts[..=i].join("."), key)?
            }
            Node::Array(a) => {
                let len = a.len();
                let index = index(part).filter(|&j| j < len).ok_or_else(|| Problem {
                    key: here.clone(),
                    value: entry_repr(&toml::Value::Array(a.clone())),
                    message: match index(part) {
                        Some(j) => format!(
                            "has {len} elements, so index {j} of `{key}` is beyond it ({})",
                            indices(len)
                        ),
                        None => format!(
                            "is an array of {len} elements: `{part}` in `{key}` must be an \
                             index ({})",
                            indices(len)
                        ),
                    },
                })?;
                if last {
                    let Some(v) = value else {
                        return Err(Problem {
                            key: here.clone(),
                            value: entry_repr(&toml::Value::Array(a.clone())),
                            message: format!(
                                "an element cannot be removed (`{key}=`); set the whole array \
                                 instead, e.g. `{here}=[…]`"
                            ),
                        });
                    };
                    a[index] = v;
                    return Ok(());
                }
                Node::of(&mut a[index], &parts[..=i].join("."), key)?
            }
        };
    }
    unreachable!("the last part returns")
}

/// A table or an array the path walks through.
enum Node<'a> {
    Table(&'a mut toml::Table),
    Array(&'a mut Vec<toml::Value>),
}

impl<'a> Node<'a> {
    /// The value at `path` as a node to walk on to `key`, or why it cannot be.
    fn of(v: &'a mut toml::Value, path: &str, key: &str) -> Result<Node<'a>, Problem> {
        match v {
            toml::Value::Table(t) => Ok(Node::Table(t)),
            toml::Value::Array(a) => Ok(Node::Array(a)),
            other => Err(Problem {
                key: path.to_string(),
                value: entry_repr(other),
                message: format!("is not a table or an array, so `{key}` cannot be set"),
            }),
        }
    }
}

fn index(part: &str) -> Option<usize> {
    part.bytes()
        .all(|b| b.is_ascii_digit())
        .then(|| part.parse().ok())
        .flatten()
}

fn indices(len: usize) -> String {
    match len {
        0 => "it has no index".into(),
        1 => "the index is 0".into(),
        n => format!("indices 0..={}", n - 1),
    }
}

/// Where the path indexes (a numeric part) into a key the tree does not hold yet: the position
/// of that numeric part.
fn missing_array(tree: &toml::Table, parts: &[&str]) -> Option<usize> {
    let mut table = tree;
    for (i, part) in parts.iter().enumerate() {
        match table.get(*part) {
            Some(toml::Value::Table(t)) => table = t,
            Some(_) => return None,
            None => return (i + 1..parts.len()).find(|&j| index(parts[j]).is_some()),
        }
    }
    None
}

/// The value the resolved scenario gives the key at `parts` (a default filled in by
/// [`resolve`]), if the tree as it stands reads and resolves.
fn default_at(tree: &toml::Table, parts: &[&str]) -> Option<toml::Value> {
    let mut node = toml::Value::Table(resolve::resolve_tree(tree).ok()?);
    for part in parts {
        node = node.as_table_mut()?.remove(*part)?;
    }
    Some(node)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::{parse_tree, Scenario};

    const BASE: &str = "[plant]\nkind = \"one-link\"\ninitial_state = [5.0, 0.2]\n\
                        [controller]\nkind = \"proposed\"\n";

    fn tree() -> toml::Table {
        parse_tree(BASE, "test.toml").unwrap()
    }

    fn scenario(sets: &[&str]) -> Scenario {
        let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        Scenario::parse(BASE, "test.toml", &sets).unwrap_or_else(|e| panic!("{e}"))
    }

    fn problem(sets: &[&str]) -> Problem {
        let mut t = tree();
        let mut p = apply_sets(&mut t, sets).unwrap_err();
        assert_eq!(p.len(), 1, "{p:?}");
        p.remove(0)
    }

    #[test]
    fn an_index_sets_one_element_of_an_array_from_the_file() {
        let s = scenario(&["plant.initial_state.0=4.5"]);
        assert_eq!(s.spec.plant.initial_state, [4.5, 0.2]);
        let s = scenario(&["plant.initial_state.1=-1", "plant.initial_state.0=4"]);
        assert_eq!(s.spec.plant.initial_state, [4.0, -1.0]);
    }

    #[test]
    fn an_index_into_a_default_array_fills_the_default_first() {
        let s = scenario(&["controller.k.1=3"]);
        assert_eq!(s.spec.controller.numbers("k").unwrap(), [5.0, 3.0]);
        let s = scenario(&["controller.fuzzy.centres.0=-6"]);
        assert_eq!(
            s.spec.controller.numbers("fuzzy.centres").unwrap()[..2],
            [-6.0, -4.0]
        );
        // An array set whole by an earlier --set is indexed like one from the file.
        let s = scenario(&["controller.k=[1, 2]", "controller.k.0=7"]);
        assert_eq!(s.spec.controller.numbers("k").unwrap(), [7.0, 2.0]);
    }

    #[test]
    fn set_value_takes_a_toml_value() {
        let mut t = tree();
        set_value(
            &mut t,
            "plant.initial_state.1",
            Some(toml::Value::Float(0.5)),
        )
        .unwrap();
        set_value(&mut t, "parameters.a", Some(toml::Value::Float(1e300))).unwrap();
        let s = Scenario::from_tree(t, "test.toml").unwrap();
        assert_eq!(s.spec.plant.initial_state, [5.0, 0.5]);
        assert_eq!(s.spec.parameters["a"], 1e300);
    }

    #[test]
    fn an_index_beyond_the_array_names_its_length() {
        let p = problem(&["plant.initial_state.2=1"]);
        assert_eq!(p.key, "plant.initial_state");
        assert_eq!(p.value, "[5.0, 0.2]");
        assert_eq!(
            p.message,
            "has 2 elements, so index 2 of `plant.initial_state.2` is beyond it (indices 0..=1)"
        );
        let p = problem(&["controller.k.5=1"]);
        assert_eq!(p.key, "controller.k");
        assert!(p.message.starts_with("has 2 elements"), "{}", p.message);
        let p = problem(&["plant.initial_state.x=1"]);
        assert!(p.message.contains("must be an index"), "{}", p.message);
        let p = problem(&["plant.initial_state.0="]);
        assert!(p.message.contains("cannot be removed"), "{}", p.message);
    }

    #[test]
    fn an_index_into_what_is_not_an_array_is_refused() {
        let p = problem(&["plant.kind.0=1"]);
        assert_eq!(
            (p.key.as_str(), p.value.as_str()),
            ("plant.kind", "\"one-link\"")
        );
        assert_eq!(
            p.message,
            "is not a table or an array, so `plant.kind.0` cannot be set"
        );
        // A key left to a default that is not an array.
        let p = problem(&["controller.ts.0=3"]);
        assert_eq!(
            (p.key.as_str(), p.value.as_str()),
            ("controller.ts", "15.0")
        );
        assert!(p.message.contains("is not an array"), "{}", p.message);
        // A key with no default at all.
        let p = problem(&["controller.nothing.0=3"]);
        assert_eq!(p.key, "controller.nothing");
        assert!(p.message.contains("set the whole array"), "{}", p.message);
    }

    #[test]
    fn malformed_sets_name_the_whole_argument() {
        let p = problem(&["simulation..dt=1"]);
        assert_eq!(
            (p.key.as_str(), p.value.as_str()),
            ("--set", "simulation..dt=1")
        );
        let p = problem(&["simulation.dt"]);
        assert!(p.message.contains("key=value"));
    }
}
