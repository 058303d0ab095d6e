//! The key table: every key a scenario can have, from the declarations, with its type, default
//! or rule, allowed range, meaning and equation — and, for a given scenario, the keys it reads
//! with their resolved values. `ppctl keys` prints it (`--json` for programs: a study's, a
//! tuner's or a page's bounds), and the key tables of `docs/scenarios.md` are its Markdown.

use super::controllers::{self, COMMON, KINDS};
use super::key::{Key, Range};
use super::sections::{self, of_kind};
use serde::Serialize;

/// One key, as the table lists it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct KeyRow {
    /// Its dotted path from the top of the scenario: `controller.observer.c1`.
    pub key: String,
    /// The table it is in and the kind that reads it: `[controller]`, kind = "pid".
    pub table: String,
    /// What it holds: `number`, `n numbers`, a list of names.
    #[serde(rename = "type")]
    pub ty: String,
    /// Its default, or the rule that derives it.
    pub default: String,
    /// Its value in the scenario, every default resolved (absent in the table of every key).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub value: Option<toml::Value>,
    /// Its allowed values (each entry's, for an array), as text.
    pub range: String,
    /// The lower end of the allowed range, where it has one.
    pub min: Option<f64>,
    /// The upper end of the allowed range, where it has one.
    pub max: Option<f64>,
    /// What it means, with its unit.
    pub meaning: String,
    /// The paper's equations it enters, or its source.
    pub equation: String,
}

impl KeyRow {
    fn new(path: &str, table: &str, key: &Key) -> Self {
        let (min, max) = key.range.bounds();
        let range = match key.range {
            Range::Any => String::new(),
            r => r.text(),
        };
        Self {
            key: if path.is_empty() {
                key.name.to_string()
            } else {
                format!("{path}.{}", key.name)
            },
            table: table.to_string(),
            ty: key.type_text(),
            default: key.default_text(),
            value: None,
            range,
            min,
            max,
            meaning: key.meaning.to_string(),
            equation: key.equation.to_string(),
        }
    }
}

/// A group of keys: a table, for one kind of it.
fn group(rows: &mut Vec<KeyRow>, path: &str, table: &str, keys: &[Key]) {
    rows.extend(keys.iter().map(|k| KeyRow::new(path, table, k)));
}

/// Every key of every section and every kind, in the order the docs list them.
pub fn every_key() -> Vec<KeyRow> {
    let mut rows = Vec::new();
    group(&mut rows, "", "top level", sections::TOP);
    group(
        &mut rows,
        "simulation",
        "[simulation]",
        sections::SIMULATION,
    );
    group(
        &mut rows,
        "plant",
        "[plant]",
        &[sections::PLANT_KIND, sections::INITIAL_STATE],
    );
    for (kind, keys) in sections::PLANTS {
        group(
            &mut rows,
            "plant",
            &format!("[plant], kind = \"{kind}\""),
            keys,
        );
    }
    group(&mut rows, "reference", "[reference]", sections::REFERENCE);
    group(
        &mut rows,
        "disturbance",
        "[disturbance]",
        sections::DISTURBANCE,
    );
    group(
        &mut rows,
        "actuator",
        "[actuator]",
        &[sections::ACTUATOR_KIND],
    );
    for (kind, keys) in sections::ACTUATORS {
        group(
            &mut rows,
            "actuator",
            &format!("[actuator], kind = \"{kind}\""),
            keys,
        );
    }
    group(
        &mut rows,
        "controller",
        "[controller]",
        &[controllers::KIND_KEY],
    );
    group(&mut rows, "controller", "[controller]", COMMON);
    for law in KINDS {
        let table = format!("[controller], kind = \"{}\"", law.name);
        for keys in law.keys {
            group(&mut rows, "controller", &table, keys);
        }
    }
    let funnel = "controller.funnel";
    group(
        &mut rows,
        funnel,
        "[controller.funnel]",
        &[sections::FUNNEL_KIND, sections::FUNNEL_TRANSFORM],
    );
    for (t, keys) in sections::FUNNEL_BOUNDS {
        group(
            &mut rows,
            funnel,
            &format!("[controller.funnel], transform = \"{t}\""),
            keys,
        );
    }
    for (k, keys) in sections::FUNNEL_SHAPES {
        group(
            &mut rows,
            funnel,
            &format!("[controller.funnel], kind = \"{k}\""),
            keys,
        );
    }
    group(&mut rows, "sampled", "[sampled]", sections::SAMPLED);
    rows
}

/// The keys the resolved scenario `resolved` reads, with their values.
pub fn of_scenario(resolved: &toml::Table) -> Vec<KeyRow> {
    let text = |path: &str| {
        let mut node = resolved.get(path.split('.').next().unwrap_or(""));
        for part in path.split('.').skip(1) {
            node = node.and_then(|v| v.get(part));
        }
        node.and_then(toml::Value::as_str).unwrap_or("").to_string()
    };
    let plant = text("plant.kind");
    let actuator = text("actuator.kind");
    let law = controllers::find(&text("controller.kind"));
    let (fkind, transform) = (
        text("controller.funnel.kind"),
        text("controller.funnel.transform"),
    );
    let mut rows = Vec::new();
    group(&mut rows, "", "top level", sections::TOP);
    group(
        &mut rows,
        "simulation",
        "[simulation]",
        sections::SIMULATION,
    );
    group(&mut rows, "plant", "[plant]", &[sections::PLANT_KIND]);
    group(
        &mut rows,
        "plant",
        "[plant]",
        of_kind(sections::PLANTS, &plant),
    );
    group(&mut rows, "plant", "[plant]", &[sections::INITIAL_STATE]);
    if let Some(toml::Value::Table(params)) = resolved.get("parameters") {
        for (name, v) in params {
            rows.push(KeyRow {
                key: format!("parameters.{name}"),
                table: "[parameters]".into(),
                ty: "number".into(),
                default: "the file's".into(),
                value: Some(v.clone()),
                range: "finite".into(),
                min: None,
                max: None,
                meaning: "a parameter of the expressions".into(),
                equation: String::new(),
            });
        }
    }
    group(&mut rows, "reference", "[reference]", sections::REFERENCE);
    group(
        &mut rows,
        "disturbance",
        "[disturbance]",
        sections::DISTURBANCE,
    );
    group(
        &mut rows,
        "actuator",
        "[actuator]",
        &[sections::ACTUATOR_KIND],
    );
    group(
        &mut rows,
        "actuator",
        "[actuator]",
        of_kind(sections::ACTUATORS, &actuator),
    );
    group(
        &mut rows,
        "controller",
        "[controller]",
        &[controllers::KIND_KEY],
    );
    group(&mut rows, "controller", "[controller]", COMMON);
    if let Some(law) = law {
        for keys in law.keys {
            group(&mut rows, "controller", "[controller]", keys);
        }
    }
    let funnel = "controller.funnel";
    group(
        &mut rows,
        funnel,
        "[controller.funnel]",
        &[sections::FUNNEL_KIND, sections::FUNNEL_TRANSFORM],
    );
    group(
        &mut rows,
        funnel,
        "[controller.funnel]",
        of_kind(sections::FUNNEL_BOUNDS, &transform),
    );
    group(
        &mut rows,
        funnel,
        "[controller.funnel]",
        of_kind(sections::FUNNEL_SHAPES, &fkind),
    );
    if resolved.contains_key("sampled") {
        group(&mut rows, "sampled", "[sampled]", sections::SAMPLED);
    }
    for row in &mut rows {
        if row.value.is_none() {
            let mut node = resolved.get(row.key.split('.').next().unwrap_or(""));
            for part in row.key.split('.').skip(1) {
                node = node.and_then(|v| v.get(part));
            }
            row.value = node.cloned();
        }
    }
    rows.retain(|r| r.value.is_some() || r.default != "none");
    rows
}

fn cell(s: &str) -> String {
    s.replace('|', "\\|").replace('\n', " ")
}

/// The table as Markdown: one table for each table of the scenario and each kind of it, with
/// a column for the resolved value when the rows have one.
pub fn markdown(rows: &[KeyRow]) -> String {
    let with_values = rows.iter().any(|r| r.value.is_some());
    let mut out = String::new();
    let mut current = None;
    for r in rows {
        if current != Some(&r.table) {
            if current.is_some() {
                out.push('\n');
            }
            current = Some(&r.table);
            let title = r.table.replacen('[', "`[", 1).replacen(']', "]`", 1);
            out.push_str(&format!("#### {title}\n\n"));
            if with_values {
                out.push_str("| key | value | type | default | allowed | meaning | equations |\n|---|---|---|---|---|---|---|\n");
            } else {
                out.push_str(
                    "| key | type | default | allowed | meaning | equations |\n\
                     |---|---|---|---|---|---|\n",
                );
            }
        }
        let name = r
            .key
            .rsplit_once(&format!("{}.", table_path(&r.key, &r.table)))
            .map_or(r.key.as_str(), |(_, n)| n);
        let meaning = format!("{} | {}", cell(&r.meaning), cell(&r.equation));
        let value = r
            .value
            .as_ref()
            .map(|v| format!("`{}` | ", super::key::repr(v)))
            .unwrap_or_default();
        out.push_str(&format!(
            "| `{name}` | {value}{} | {} | {} | {meaning} |\n",
            cell(&r.ty),
            cell(&r.default),
            cell(&r.range),
        ));
    }
    out
}

/// The dotted path of the table a row's key is in (`controller.funnel`), from its title.
fn table_path<'a>(key: &'a str, table: &str) -> &'a str {
    let inner = table
        .trim_start_matches('[')
        .split(']')
        .next()
        .unwrap_or("");
    if table.starts_with('[') && key.starts_with(inner) {
        &key[..inner.len()]
    } else {
        ""
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_key_is_listed_once_per_table() {
        let rows = every_key();
        for (i, a) in rows.iter().enumerate() {
            assert!(
                !rows[i + 1..]
                    .iter()
                    .any(|b| b.key == a.key && b.table == a.table),
                "{} twice in {}",
                a.key,
                a.table
            );
            assert!(!a.meaning.is_empty(), "{} has no meaning", a.key);
        }
        assert!(rows.iter().any(|r| r.key == "controller.observer.p1"));
        assert!(rows.iter().any(|r| r.key == "controller.funnel.q0"));
    }

    #[test]
    fn markdown_names_keys_within_their_table() {
        let md = markdown(&every_key());
        assert!(md.contains("#### `[controller]`, kind = \"pid\""), "{md}");
        assert!(md.contains("| `observer.p1` |"), "{md}");
        assert!(md.contains("| `lower0` |"), "{md}");
        assert!(!md.contains("| `controller.k` |"), "{md}");
    }
}
