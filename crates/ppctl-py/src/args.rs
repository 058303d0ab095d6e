//! The arguments that stand for the command line's flags (`--set`, `--threads`, `--budget`,
//! `--shard`), read and refused as it reads them.

use ppctl_lab::scenario::Problem;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::{to_toml, type_name};
use crate::errors::invalid;

/// `set` as `key=value` strings, the way `--set` takes them: a dict `{key: value}` with its
/// values written as TOML (None as `key=`, which restores the default), a list of
/// `"key=value"` strings, or one such string. The one reading of `set`, for a run and for
/// the commands.
pub(crate) fn set_strings(py: Python<'_>, set: Option<&Bound<'_, PyAny>>) -> PyResult<Vec<String>> {
    let Some(set) = set.filter(|s| !s.is_none()) else {
        return Ok(Vec::new());
    };
    if let Ok(d) = set.cast::<PyDict>() {
        let mut out = Vec::new();
        let mut problems = Vec::new();
        for (k, v) in d.iter() {
            let key: String = match k.extract() {
                Ok(key) => key,
                Err(_) => {
                    problems.push(Problem {
                        key: "set".into(),
                        value: k
                            .repr()
                            .map_or_else(|_| "?".into(), |r| r.to_string_lossy().into_owned()),
                        message: "a key of `set` must be a string, e.g. \"controller.ts\"".into(),
                    });
                    continue;
                }
            };
            if v.is_none() {
                out.push(format!("{key}="));
                continue;
            }
            match to_toml(&v, &key) {
                Ok(value) => out.push(format!("{key}={value}")),
                Err(p) => problems.push(p),
            }
        }
        if !problems.is_empty() {
            return Err(invalid(py, "set", problems));
        }
        return Ok(out);
    }
    if let Ok(s) = set.extract::<String>() {
        return Ok(vec![s]);
    }
    set.extract::<Vec<String>>().map_err(|_| {
        invalid(
            py,
            "set",
            vec![Problem {
                key: "set".into(),
                value: set
                    .repr()
                    .map_or_else(|_| "?".into(), |r| r.to_string_lossy().into_owned()),
                message: format!(
                    "`set` is a {}; allowed: a dict {{\"key\": value}}, a list of \"key=value\" \
                     strings, or None",
                    type_name(set)
                ),
            }],
        )
    })
}

/// `threads` or `budget` (`key`) as a count: below 1 (a Python int may be negative) refused as
/// the command line refuses it, naming the value; `none` says what None means.
pub(crate) fn at_least_one(
    py: Python<'_>,
    key: &str,
    value: Option<i64>,
    none: &str,
) -> PyResult<Option<usize>> {
    match value {
        None => Ok(None),
        Some(v) if v >= 1 => Ok(usize::try_from(v).ok()),
        Some(v) => Err(invalid(
            py,
            "(arguments)",
            vec![Problem {
                key: key.into(),
                value: v.to_string(),
                message: format!("must be at least 1, or None for {none}"),
            }],
        )),
    }
}

/// `(k, n)` as a shard, refused as `--shard K/N` is unless $1 \le k \le n$.
pub(crate) fn shard_of(
    py: Python<'_>,
    shard: Option<(i64, i64)>,
) -> PyResult<Option<ppctl::study::Shard>> {
    match shard {
        None => Ok(None),
        Some((k, n)) if k >= 1 && k <= n => Ok(Some(ppctl::study::Shard {
            k: k as u64,
            n: n as u64,
        })),
        Some((k, n)) => Err(invalid(
            py,
            "(arguments)",
            vec![Problem {
                key: "shard".into(),
                value: format!("({k}, {n})"),
                message: "must be (K, N) with 1 <= K <= N".into(),
            }],
        )),
    }
}
