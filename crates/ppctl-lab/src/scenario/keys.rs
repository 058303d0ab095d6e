//! The key table: every key a scenario can have, from the declarations, with its type, default
//! or rule, allowed range, meaning and equation — and, for a given scenario, the keys it reads
//! with their resolved values. `ppctl keys` prints it (`--json` for programs: a study's, a
//! tuner's or a page's bounds), and the key tables of `docs/scenarios.md` are its Markdown.

use super::controllers::{self, COMMON, KINDS};
use super::key::{at, join, Key, Range, Type};
use super::sections;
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
    /// Whether the interactive page gives it a slider (one for each entry of an array): its
    /// declaration's [`Key::slider`], and every parameter of `[parameters]`.
    pub slider: bool,
    /// Its name within its table (`observer.c1`), as the Markdown tables name it.
    #[serde(skip)]
    name: String,
}

impl KeyRow {
    fn new(path: &str, table: &str, key: &Key) -> Self {
        let (min, max) = key.range.bounds();
        let range = match key.range {
            Range::Any => String::new(),
            r => r.text(),
        };
        Self {
            key: join(path, key.name),
            name: key.name.to_string(),
            table: table.to_string(),
            ty: key.type_text(),
            default: key.default_text(),
            value: None,
            range,
            min,
            max,
            meaning: key.meaning.to_string(),
            equation: key.equation.to_string(),
            slider: key.slider,
        }
    }
}

/// A group of keys: the keys of a table, read when the key `when.0` is `when.1` (a kind).
struct Group<'a> {
    path: &'a str,
    title: &'a str,
    when: Option<(&'a str, &'a str)>,
    keys: &'a [Key],
}

/// Every group of keys, in the order the docs list them.
fn groups() -> Vec<Group<'static>> {
    let plain = |path, title, keys| Group {
        path,
        title,
        when: None,
        keys,
    };
    let mut g = vec![
        plain("", "top level", sections::TOP),
        plain("simulation", "[simulation]", sections::SIMULATION),
        plain(
            "plant",
            "[plant]",
            &[sections::PLANT_KIND, sections::INITIAL_STATE],
        ),
    ];
    let kinds = |g: &mut Vec<Group<'static>>,
                 path,
                 title,
                 by: &'static str,
                 list: &'static [(&'static str, &'static [Key])]| {
        for (kind, keys) in list {
            g.push(Group {
                path,
                title,
                when: Some((by, kind)),
                keys,
            });
        }
    };
    kinds(&mut g, "plant", "[plant]", "plant.kind", sections::PLANTS);
    g.push(plain("reference", "[reference]", sections::REFERENCE));
    g.push(plain("disturbance", "[disturbance]", sections::DISTURBANCE));
    g.push(plain("actuator", "[actuator]", &[sections::ACTUATOR_KIND]));
    kinds(
        &mut g,
        "actuator",
        "[actuator]",
        "actuator.kind",
        sections::ACTUATORS,
    );
    g.push(plain(
        "controller",
        "[controller]",
        &[controllers::KIND_KEY],
    ));
    g.push(plain("controller", "[controller]", COMMON));
    for law in KINDS {
        for keys in law.keys {
            g.push(Group {
                path: "controller",
                title: "[controller]",
                when: Some(("controller.kind", law.name)),
                keys,
            });
        }
    }
    let funnel = "controller.funnel";
    g.push(plain(
        funnel,
        "[controller.funnel]",
        &[sections::FUNNEL_KIND, sections::FUNNEL_TRANSFORM],
    ));
    kinds(
        &mut g,
        funnel,
        "[controller.funnel]",
        "controller.funnel.transform",
        sections::FUNNEL_BOUNDS,
    );
    kinds(
        &mut g,
        funnel,
        "[controller.funnel]",
        "controller.funnel.kind",
        sections::FUNNEL_SHAPES,
    );
    g.push(plain("sampled", "[sampled]", sections::SAMPLED));
    g
}

/// The title of a group's table in the docs: `[plant], kind = "chain"`.
fn title(g: &Group) -> String {
    match g.when {
        None => g.title.to_string(),
        Some((key, value)) => {
            let by = key.rsplit('.').next().unwrap_or(key);
            format!("{}, {by} = \"{value}\"", g.title)
        }
    }
}

/// Every key of every section and every kind, in the order the docs list them.
pub fn every_key() -> Vec<KeyRow> {
    groups()
        .iter()
        .flat_map(|g| {
            g.keys
                .iter()
                .map(move |k| KeyRow::new(g.path, &title(g), k))
        })
        .collect()
}

/// The keys the resolved scenario `resolved` reads, with their values: the groups of its
/// kinds, and its `[parameters]` after `[plant]`.
pub fn of_scenario(resolved: &toml::Table) -> Vec<KeyRow> {
    let mut rows = Vec::new();
    for g in groups() {
        let read = g.when.is_none_or(|(key, kind)| {
            at(resolved, key).and_then(toml::Value::as_str) == Some(kind)
        });
        if !read || (g.path == "sampled" && !resolved.contains_key("sampled")) {
            continue;
        }
        if g.path == "reference" {
            rows.extend(fmu_parameters(resolved));
            if let Some(toml::Value::Table(params)) = resolved.get("parameters") {
                rows.extend(params.iter().map(|(name, v)| KeyRow {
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
                    slider: true,
                    name: name.clone(),
                }));
            }
        }
        for k in g.keys {
            // `plant.parameters`: its entries are rows of their own (above).
            if k.ty == Type::NumberTable {
                continue;
            }
            let mut row = KeyRow::new(g.path, g.title, k);
            row.value = at(resolved, &row.key).cloned();
            if row.value.is_some() || row.default != "none" {
                rows.push(row);
            }
        }
    }
    rows
}

/// The parameters of a plant FMU as keys `plant.parameters.NAME`, from its model description:
/// start, min, max and description, with the scenario's value where it sets one. None for
/// another plant, or an FMU that cannot be opened (building the loop says why).
fn fmu_parameters(resolved: &toml::Table) -> Vec<KeyRow> {
    let plant = resolved.get("plant").and_then(toml::Value::as_table);
    let Some(plant) = plant.filter(|p| p.get("kind").and_then(|k| k.as_str()) == Some("fmu"))
    else {
        return Vec::new();
    };
    let path = plant
        .get("path")
        .and_then(toml::Value::as_str)
        .unwrap_or("");
    let Ok(fmu) = super::fmu_plant::open(std::path::Path::new(path)) else {
        return Vec::new();
    };
    let set = plant.get("parameters").and_then(toml::Value::as_table);
    let md = fmu.description();
    md.variables
        .iter()
        .filter(|v| md.check_parameter(&v.name).is_ok())
        .map(|v| {
            let range = match (v.min, v.max) {
                (None, None) => "finite".to_string(),
                (lo, hi) => format!(
                    "[{}, {}]",
                    lo.map_or("-inf".into(), |x| x.to_string()),
                    hi.map_or("inf".into(), |x| x.to_string())
                ),
            };
            KeyRow {
                key: format!("plant.parameters.{}", v.name),
                table: "[plant.parameters]".into(),
                ty: "number".into(),
                default: v.start.map_or("the FMU's".into(), |x| x.to_string()),
                value: set.and_then(|t| t.get(&v.name)).cloned(),
                range,
                min: v.min,
                max: v.max,
                meaning: v
                    .description
                    .clone()
                    .unwrap_or_else(|| "a parameter of the plant FMU".into()),
                equation: String::new(),
                slider: true,
                name: v.name.clone(),
            }
        })
        .collect()
}

/// `text` for a terminal: its inline math (`$…$`, written for the Markdown docs) in plain
/// characters, e.g. `$3\omega^2/b_0$` as `3ω²/b_0` and `$1.5\sqrt L$` as `1.5√L`.
pub fn plain(text: &str) -> String {
    const SYMBOLS: [(&str, &str); 14] = [
        ("\\omega", "ω"),
        ("\\mu", "μ"),
        ("\\tau", "τ"),
        ("\\rho", "ρ"),
        ("\\psi", "ψ"),
        ("\\kappa", "κ"),
        ("\\lambda", "λ"),
        ("\\varepsilon", "ε"),
        ("\\epsilon", "ε"),
        ("\\sqrt", "√"),
        ("\\cdot", "·"),
        ("\\le", "≤"),
        ("^2", "²"),
        ("^3", "³"),
    ];
    let mut out = String::with_capacity(text.len());
    for (i, part) in text.split('$').enumerate() {
        if i % 2 == 0 {
            out.push_str(part);
            continue;
        }
        let mut math = part.replace("{(", "(").replace(")}", ")");
        for (from, to) in SYMBOLS {
            math = math.replace(from, to);
        }
        // `√{T_iT_d}` as `√(T_i·T_d)` would guess; braces as parentheses keep it readable.
        math = math.replace("√ ", "√").replace('{', "(").replace('}', ")");
        out.push_str(&math.replace('\\', ""));
    }
    out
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
        let name = &r.name;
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_terminal_gets_the_math_in_plain_characters() {
        assert_eq!(
            plain("`15` ($T_s$ of the funnel)"),
            "`15` (T_s of the funnel)"
        );
        assert_eq!(plain("$3\\omega^2/b_0$"), "3ω²/b_0");
        assert_eq!(
            plain("$1.5\\sqrt L$ and $\\sqrt{T_iT_d}$"),
            "1.5√L and √(T_iT_d)"
        );
        assert_eq!(plain("no math"), "no math");
        // Every rule text of every kind comes out without TeX.
        for r in every_key() {
            for text in [plain(&r.default), plain(&r.range)] {
                assert!(
                    !text.contains('$') && !text.contains('\\'),
                    "{}: {text}",
                    r.key
                );
            }
        }
    }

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
    fn a_slider_is_on_numbers_only_and_every_kind_has_some() {
        let rows = every_key();
        for r in rows.iter().filter(|r| r.slider) {
            assert!(
                r.ty.ends_with("number") || r.ty.ends_with("numbers"),
                "{}: {}",
                r.key,
                r.ty
            );
        }
        for law in KINDS {
            assert!(
                law.own_keys().any(|k| k.slider),
                "{}: no key to move",
                law.name
            );
        }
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
