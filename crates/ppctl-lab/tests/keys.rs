//! The key tables of `docs/scenarios.md` are the key table's Markdown, and the key table of a
//! scenario is the keys it reads with their resolved values.

use ppctl_lab::scenario::keys::{every_key, markdown, of_scenario};
use ppctl_lab::scenario::Scenario;

const DOC: &str = include_str!("../../../docs/scenarios.md");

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
    let text = include_str!("../../../scenarios/paper-proposed.toml");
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
