//! The key tables of `docs/scenarios.md` are the key table's Markdown, and the key table of a
//! scenario is the keys it reads with their resolved values.

use ppctl_lab::scenario::keys::{every_key, markdown, of_scenario};
use ppctl_lab::scenario::Scenario;

const DOC: &str = include_str!("../../../../docs/scenarios.md");

#[test]
fn the_docs_key_tables_are_generated_from_the_declarations() {
    let begin = DOC
        .find("<!-- keys:begin")
        .expect("docs/scenarios.md has a keys:begin marker");
    let begin = begin + DOC[begin..].find('\n').unwrap() + 1;
    let end = DOC.find("<!-- keys:end -->").expect("a keys:end marker");
    let expected = markdown(&every_key());
    assert!(
        DOC[begin..end] == expected,
        "docs/scenarios.md's key tables differ from the declarations: replace the lines between \
         the markers by the output of `cargo run -p ppctl -- keys --markdown`"
    );
}

#[test]
fn a_scenario_lists_the_keys_of_its_kinds_with_their_values() {
    let text = include_str!("../../../../scenarios/paper-proposed.toml");
    let s = Scenario::parse(
        text,
        "paper",
        &[
            "controller.kind=pid".into(),
            "controller.k=".into(),
            "controller.tau=".into(),
            "controller.w0=".into(),
            "controller.observer=".into(),
            "controller.fuzzy=".into(),
        ],
    )
    .unwrap();
    let rows = of_scenario(&s.resolved_tree());
    let value = |k: &str| {
        rows.iter()
            .find(|r| r.key == k)
            .and_then(|r| r.value.clone())
    };
    // PID's gains from (s + 1.8)^3 on b0 = m = 5 (the dead-zone's slope).
    assert_eq!(
        value("controller.kp"),
        Some(toml::Value::Float(3.0 * 1.8 * 1.8 / 5.0))
    );
    assert_eq!(value("controller.slope"), Some(toml::Value::Float(5.0)));
    assert!(value("controller.k").is_none() && value("controller.observer.c1").is_none());
    assert!(
        value("actuator.min").is_none(),
        "a saturation key of a dead-zone"
    );
    let kp = rows.iter().find(|r| r.key == "controller.kp").unwrap();
    assert_eq!((kp.min, kp.max), (Some(0.0), None));
    assert_eq!(kp.table, "[controller]");
    // Every row of a resolved scenario has its value.
    assert!(rows
        .iter()
        .all(|r| r.value.is_some() || r.key == "name" || r.key == "description"));
}

/// Every list of kinds is the registry's: the key table's `[controller], kind = "…"` groups
/// (what `ppctl keys` and the page read), the core's kinds, each kind's tuning boxes. (The
/// page's menu as served and the FMU export are held to it in `crates/ppctl/tests`.)
#[test]
fn every_list_of_kinds_is_the_registrys() {
    use ppctl_lab::scenario::controllers::KINDS;
    let registry: Vec<&str> = KINDS.iter().map(|k| k.name).collect();
    let mut in_the_key_table: Vec<String> = Vec::new();
    for row in every_key() {
        if let Some(kind) = row
            .table
            .strip_prefix("[controller], kind = \"")
            .and_then(|rest| rest.strip_suffix('"'))
        {
            if !in_the_key_table.iter().any(|k| k == kind) {
                in_the_key_table.push(kind.to_string());
            }
        }
    }
    assert_eq!(in_the_key_table, registry, "the key table's kinds");
    assert_eq!(
        ppctl_core::controller::KINDS,
        registry.as_slice(),
        "the core's kinds"
    );
    for kind in KINDS {
        assert_eq!(
            ppctl_lab::tune::comparison::main_gains(kind.name),
            kind.main_gains,
            "{}",
            kind.name
        );
        assert!(
            !kind.main_gains.is_empty(),
            "{} has tuning boxes",
            kind.name
        );
    }
}
