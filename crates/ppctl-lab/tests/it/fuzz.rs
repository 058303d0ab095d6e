//! Fuzzing of scenario parsing with proptest-generated inputs: nothing panics, every failure
//! is an error whose message names the file, and what is accepted behaves. Expressions on
//! their own are fuzzed in `fuzz_expr.rs`.
//!
//! | input | strategy |
//! |---|---|
//! | scenario text | arbitrary strings and bytes; TOML-shaped fragments (headers, keys, values) |
//! | scenario tree | five valid scenarios, each mutated 1–4 times: a key dropped, renamed by a typo, added, or its value replaced by a wrong type, NaN, ±inf, 0, a negative, huge or tiny number, an array of another length, an expression; plus random `--set` overrides |
//!
//! The properties: `Scenario::parse` and `build` return errors naming `fuzz.toml`; a scenario
//! that parses prints (`to_toml`) and reads back to itself; one that builds and is short
//! starts (what stops a run before its first step is bad input, which `build` must refuse)
//! and records only finite values.
//!
//! Each property runs a few hundred cases by default; `PROPTEST_CASES` raises it for a long
//! fuzzing run, e.g. `PROPTEST_CASES=200000 cargo test -p ppctl-lab --release --test it fuzz`.

use crate::fuzz_support::{config, expression, expression_text};
use ppctl_lab::scenario::spec::{IntegratorKind, PlantModel};
use ppctl_lab::scenario::{Scenario, ScenarioError};
use ppctl_sim::integrate::Method;
use proptest::prelude::*;

const ORIGIN: &str = "fuzz.toml";

// ---------------------------------------------------------------------------------------------
// Valid scenarios to mutate: short, and between them every kind of every section.

const BASES: [&str; 5] = [
    r#"
name = "one-link-proposed"
[simulation]
duration = 0.02
integrator = "rk4"
dt = 1e-4
record_interval = 0.01
[plant]
kind = "one-link"
initial_state = [5.0, 0.2]
[reference]
yd = "sin(t)"
[disturbance]
d = "3*sin(2*pi*t)"
[actuator]
kind = "dead-zone"
slope = 5.0
right = 6.0
left = 6.0
[controller]
kind = "proposed"
ts = 15.0
k = [5.0, 5.0]
tau = [20.0]
w0 = 0.0
[controller.funnel]
kind = "polynomial"
transform = "log"
order = 2
lower0 = 3.6
lower_inf = -0.05
upper0 = 6.4
upper_inf = 0.05
[controller.observer]
c1 = 5.0
c2 = 5.0
p1 = 0.9215686274509803
q1 = 1.0784313725490196
gamma = 0.5
[controller.fuzzy]
centres = [-2.0, -1.0, 0.0, 1.0, 2.0]
widths = [1.0]
rules = "paired"
"#,
    r#"
[simulation]
duration = 0.02
integrator = "euler"
dt = 1e-4
record_interval = 0.01
[plant]
kind = "one-link"
initial_state = [1.0, 0.0]
damping = 1.0
[actuator]
kind = "dead-zone"
[controller]
kind = "qiu"
ts = 10.0
c1 = 5.0
c2 = 5.0
eta = 0.7
tau1 = 20.0
kappa0 = 0.0
[controller.funnel]
kind = "fractional"
transform = "tan"
q0 = 5.9
q_inf = 0.05
l = 0.7692307692307693
[controller.observer]
delta = 5.0
gamma = 0.5
"#,
    r#"
[simulation]
duration = 0.05
integrator = "dopri5"
rtol = 1e-6
atol = 1e-8
h_min = 1e-12
max_steps = 100000
record_interval = 0.01
[plant]
kind = "third-order"
initial_state = [0.3, 0.0, 0.0]
a1 = 2.0
b = 0.5
[reference]
yd = "0.5*sin(t)"
[actuator]
kind = "saturation"
min = -50.0
max = 50.0
[controller]
kind = "proposed"
ts = 5.0
k = [2.0, 2.0, 2.0]
tau = [50.0, 50.0]
[controller.funnel]
kind = "exponential"
rate = 0.5
lower0 = -1.0
lower_inf = -0.05
upper0 = 1.0
upper_inf = 0.05
paper_ordering = false
"#,
    r#"
[simulation]
duration = 0.02
dt = 1e-4
record_interval = 0.01
[plant]
kind = "chain"
order = 4
f = "-x1 - 2*x2 - x3^2 + 0.1*cos(x4*t)"
initial_state = [0.2, 0.0, 0.0, 0.0]
[reference]
yd = "0.2*cos(t) + 0.1"
[disturbance]
d = "0.1*sin(3*t)*x1"
[controller]
kind = "proposed"
k = [2.0, 2.0, 2.0, 2.0]
[controller.funnel]
lower0 = -2.0
upper0 = 2.0
paper_ordering = false
[sampled]
rate = 1000.0
noise_std = [1e-4, 1e-3, 1e-3, 0.0]
seed = 3
"#,
    r#"
[simulation]
duration = 0.02
dt = 1e-4
record_interval = 0.01
[plant]
kind = "chain"
order = 2
f = "-x2 - sin(x1)"
initial_state = [5.0, 0.0]
[controller]
kind = "proposed"
[controller.fuzzy]
centres = [-1.0, 0.0, 1.0]
widths = [1.0, 0.5, 1.0]
rules = "grid"
"#,
];

fn base(i: usize) -> toml::Table {
    toml::from_str(BASES[i % BASES.len()]).expect("the bases are TOML")
}

/// Every dotted key of the schema, for renames, additions and `--set`.
const KEYS: &[&str] = &[
    "name",
    "description",
    "simulation.duration",
    "simulation.integrator",
    "simulation.dt",
    "simulation.rtol",
    "simulation.atol",
    "simulation.h_min",
    "simulation.max_steps",
    "simulation.record_interval",
    "plant.kind",
    "plant.initial_state",
    "plant.order",
    "plant.f",
    "plant.inertia",
    "plant.damping",
    "plant.mass",
    "plant.gravity",
    "plant.length",
    "plant.a1",
    "plant.a2",
    "plant.a3",
    "plant.b",
    "reference.yd",
    "disturbance.d",
    "actuator.kind",
    "actuator.slope",
    "actuator.right",
    "actuator.left",
    "actuator.min",
    "actuator.max",
    "controller.kind",
    "controller.ts",
    "controller.slope",
    "controller.k",
    "controller.tau",
    "controller.w0",
    "controller.c1",
    "controller.c2",
    "controller.eta",
    "controller.tau1",
    "controller.kappa0",
    "controller.funnel.kind",
    "controller.funnel.transform",
    "controller.funnel.lower0",
    "controller.funnel.lower_inf",
    "controller.funnel.upper0",
    "controller.funnel.upper_inf",
    "controller.funnel.q0",
    "controller.funnel.q_inf",
    "controller.funnel.order",
    "controller.funnel.l",
    "controller.funnel.rate",
    "controller.funnel.paper_ordering",
    "controller.observer.c1",
    "controller.observer.c2",
    "controller.observer.p1",
    "controller.observer.q1",
    "controller.observer.gamma",
    "controller.observer.delta",
    "controller.fuzzy.centres",
    "controller.fuzzy.widths",
    "controller.fuzzy.rules",
    "sampled.rate",
    "sampled.noise_std",
    "sampled.seed",
];

/// The names every enumerated key accepts, and a few near misses.
const WORDS: &[&str] = &[
    "rk4",
    "euler",
    "dopri5",
    "one-link",
    "third-order",
    "chain",
    "none",
    "dead-zone",
    "saturation",
    "proposed",
    "qiu",
    "polynomial",
    "fractional",
    "exponential",
    "log",
    "tan",
    "paired",
    "grid",
    "RK4",
    "one_link",
    "",
    " ",
    "rk4 ",
    "ünïcödé",
];

// ---------------------------------------------------------------------------------------------
// Mutations of a scenario tree

/// Numbers worth trying on any numeric key.
fn special_float() -> impl Strategy<Value = f64> {
    prop_oneof![
        prop::sample::select(
            &[
                f64::NAN,
                f64::INFINITY,
                f64::NEG_INFINITY,
                0.0,
                -0.0,
                -1.0,
                1.0,
                2.0,
                0.5,
                1e300,
                -1e300,
                1e-300,
                5e-324,
                1e-4,
                0.01,
                0.05,
                3.6,
                6.4,
                1e10,
            ][..]
        ),
        prop::num::f64::ANY,
        -10.0..10.0_f64,
    ]
}

/// Any value: usually wrong for the key it lands on, sometimes plausible.
fn value() -> impl Strategy<Value = toml::Value> {
    prop_oneof![3 => wild_value(), 2 => plausible_value()]
}

/// Values of the right shape and a sensible size for many keys, so that mutated scenarios
/// get past validation and run often enough.
fn plausible_value() -> impl Strategy<Value = toml::Value> {
    use toml::Value;
    prop_oneof![
        3 => (0.01..10.0_f64).prop_map(Value::Float),
        1 => (-5.0..5.0_f64).prop_map(Value::Float),
        1 => (1..9_i64).prop_map(Value::Integer),
        1 => any::<bool>().prop_map(Value::Boolean),
        2 => prop::sample::select(&WORDS[..18]).prop_map(|w| Value::String(w.to_string())),
        2 => expression().prop_map(Value::String),
        2 => prop::collection::vec(0.1..10.0_f64, 1..5)
            .prop_map(|v| Value::Array(v.into_iter().map(Value::Float).collect())),
    ]
}

/// Values of the wrong type or out of range.
fn wild_value() -> impl Strategy<Value = toml::Value> {
    use toml::Value;
    prop_oneof![
        4 => special_float().prop_map(Value::Float),
        2 => prop_oneof![
            any::<i64>(),
            -3..40_i64,
            Just(i64::MAX),
            Just(i64::from(u32::MAX) + 1),
        ]
        .prop_map(Value::Integer),
        1 => any::<bool>().prop_map(Value::Boolean),
        2 => prop::sample::select(WORDS).prop_map(|w| Value::String(w.to_string())),
        2 => expression_text().prop_map(Value::String),
        2 => prop::collection::vec(special_float(), 0..12)
            .prop_map(|v| Value::Array(v.into_iter().map(Value::Float).collect())),
        1 => prop::collection::vec(-3..3_i64, 0..4)
            .prop_map(|v| Value::Array(v.into_iter().map(Value::Integer).collect())),
        1 => Just(Value::Table(toml::Table::new())),
        1 => Just(Value::Array(vec![Value::String("x".into())])),
    ]
}

#[derive(Debug, Clone)]
enum Mutation {
    /// Removes the key (or array entry) at a chosen path.
    Drop(usize),
    /// Renames the key at a chosen path by a typo.
    Rename(usize, Typo),
    /// Replaces the value at a chosen path.
    Replace(usize, toml::Value),
    /// Sets a schema key (`KEYS`), creating tables as needed.
    Set(usize, toml::Value),
    /// Adds an unknown key to a chosen table.
    Add(usize, String, toml::Value),
    /// Multiplies the number at a chosen path (rounding integers).
    Scale(usize, f64),
    /// Replaces the value at a chosen path if the new one is of the same TOML type.
    SameType(usize, toml::Value),
}

#[derive(Debug, Clone)]
enum Typo {
    Insert(usize, char),
    Delete(usize),
    Swap(usize),
    Case,
}

fn typo() -> impl Strategy<Value = Typo> {
    prop_oneof![
        (
            any::<usize>(),
            prop::sample::select(&['a', '_', '-', '1', '.', ' ', 'é'][..])
        )
            .prop_map(|(i, c)| Typo::Insert(i, c)),
        any::<usize>().prop_map(Typo::Delete),
        any::<usize>().prop_map(Typo::Swap),
        Just(Typo::Case),
    ]
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        2 => any::<usize>().prop_map(Mutation::Drop),
        2 => (any::<usize>(), typo()).prop_map(|(p, t)| Mutation::Rename(p, t)),
        5 => (any::<usize>(), value()).prop_map(|(p, v)| Mutation::Replace(p, v)),
        4 => (any::<usize>(), value()).prop_map(|(k, v)| Mutation::Set(k, v)),
        1 => (any::<usize>(), "[a-z_]{1,8}", value()).prop_map(|(p, k, v)| Mutation::Add(p, k, v)),
        2 => (any::<usize>(), special_float()).prop_map(|(p, f)| Mutation::Scale(p, f)),
    ]
}

#[derive(Debug, Clone, PartialEq)]
enum Seg {
    Key(String),
    Index(usize),
}

/// Every path in the tree, tables and arrays included, in a fixed order.
fn paths(v: &toml::Value, prefix: &mut Vec<Seg>, out: &mut Vec<Vec<Seg>>) {
    match v {
        toml::Value::Table(t) => {
            for (k, child) in t {
                prefix.push(Seg::Key(k.clone()));
                out.push(prefix.clone());
                paths(child, prefix, out);
                prefix.pop();
            }
        }
        toml::Value::Array(a) => {
            for (i, child) in a.iter().enumerate() {
                prefix.push(Seg::Index(i));
                out.push(prefix.clone());
                paths(child, prefix, out);
                prefix.pop();
            }
        }
        _ => {}
    }
}

fn at<'a>(v: &'a mut toml::Value, path: &[Seg]) -> Option<&'a mut toml::Value> {
    let mut node = v;
    for seg in path {
        node = match seg {
            Seg::Key(k) => node.as_table_mut()?.get_mut(k)?,
            Seg::Index(i) => node.as_array_mut()?.get_mut(*i)?,
        };
    }
    Some(node)
}

fn apply_typo(word: &str, t: &Typo) -> String {
    let mut chars: Vec<char> = word.chars().collect();
    match *t {
        Typo::Insert(i, c) => chars.insert(i % (chars.len() + 1), c),
        Typo::Delete(i) if !chars.is_empty() => {
            chars.remove(i % chars.len());
        }
        Typo::Swap(i) if chars.len() >= 2 => {
            let i = i % (chars.len() - 1);
            chars.swap(i, i + 1);
        }
        Typo::Case => return word.to_uppercase(),
        _ => {}
    }
    chars.into_iter().collect()
}

fn mutate(tree: &mut toml::Value, m: &Mutation) {
    let mut all = Vec::new();
    paths(tree, &mut Vec::new(), &mut all);
    let pick = |i: usize| all.get(i % all.len().max(1)).cloned().unwrap_or_default();
    match m {
        Mutation::Drop(i) | Mutation::Rename(i, _) => {
            let path = pick(*i);
            let Some((last, parent)) = path.split_last() else {
                return;
            };
            let Some(parent) = at(tree, parent) else {
                return;
            };
            match (last, parent) {
                (Seg::Key(k), toml::Value::Table(t)) => {
                    if let Some(v) = t.remove(k) {
                        if let Mutation::Rename(_, typo) = m {
                            t.insert(apply_typo(k, typo), v);
                        }
                    }
                }
                (Seg::Index(j), toml::Value::Array(a)) if matches!(m, Mutation::Drop(_)) => {
                    a.remove(*j);
                }
                _ => {}
            }
        }
        Mutation::Replace(i, v) => {
            if let Some(node) = at(tree, &pick(*i)) {
                *node = v.clone();
            }
        }
        Mutation::Scale(i, factor) => match at(tree, &pick(*i)) {
            Some(toml::Value::Float(x)) => *x *= factor,
            Some(toml::Value::Integer(k)) => *k = (*k as f64 * factor).round() as i64,
            _ => {}
        },
        Mutation::SameType(i, v) => {
            if let Some(node) = at(tree, &pick(*i)) {
                if node.same_type(v) {
                    *node = v.clone();
                }
            }
        }
        Mutation::Set(k, v) => {
            let key = KEYS[k % KEYS.len()];
            let parts: Vec<&str> = key.split('.').collect();
            let (last, tables) = parts.split_last().expect("keys are not empty");
            let mut node = tree;
            for p in tables {
                let toml::Value::Table(t) = node else { return };
                node = t
                    .entry(p.to_string())
                    .or_insert_with(|| toml::Value::Table(toml::Table::new()));
            }
            if let toml::Value::Table(t) = node {
                t.insert(last.to_string(), v.clone());
            }
        }
        Mutation::Add(i, k, v) => {
            let tables: Vec<Vec<Seg>> = std::iter::once(Vec::new())
                .chain(all.iter().cloned())
                .filter(|p| {
                    let mut t = tree.clone();
                    at(&mut t, p).is_some_and(|n| n.is_table())
                })
                .collect();
            let path = &tables[i % tables.len()];
            if let Some(toml::Value::Table(t)) = at(tree, path) {
                t.insert(k.clone(), v.clone());
            }
        }
    }
}

/// `--set` arguments: mostly `key=value` on schema keys, sometimes malformed.
fn set_arg() -> impl Strategy<Value = String> {
    let key = prop::sample::select(KEYS).prop_map(str::to_string);
    let raw = prop_oneof![
        plausible_value().prop_map(|v| v.to_string()),
        special_float().prop_map(|x| format!("{x}")),
        prop::sample::select(WORDS).prop_map(str::to_string),
        expression_text(),
        Just(String::new()),
        Just("[1, 2, 3]".to_string()),
        Just("[".to_string()),
        Just("{ a = 1 }".to_string()),
        Just("\"unterminated".to_string()),
        ".{0,12}",
    ];
    prop_oneof![
        8 => (key, raw).prop_map(|(k, v)| format!("{k}={v}")),
        1 => ".{0,20}",
        1 => prop::sample::select(
            &["=", "=1", ".=1", "a..b=1", "plant.kind.x=1", "plant.initial_state.x=1", "controller"][..]
        )
        .prop_map(str::to_string),
    ]
}

// ---------------------------------------------------------------------------------------------
// The properties

/// A scenario error is a message naming the file, and every problem names its key.
fn check_error(e: &ScenarioError, what: &str) {
    let text = e.to_string();
    assert!(!text.trim().is_empty(), "{what}: empty message: {e:?}");
    assert!(
        text.contains(ORIGIN),
        "{what}: the message does not name {ORIGIN}: {text}"
    );
    if let ScenarioError::Invalid { problems, .. } = e {
        assert!(!problems.is_empty(), "{what}: Invalid with no problem");
        for p in problems {
            assert!(!p.key.is_empty() && !p.message.is_empty(), "{what}: {p:?}");
        }
    }
}

/// Whether a built scenario is cheap enough to run in a fuzz case.
fn short_enough(s: &Scenario) -> bool {
    let sim = &s.spec.simulation;
    let n = s.spec.plant.initial_state.len() as i32;
    let c = &s.spec.controller;
    let centres = c.numbers("fuzzy.centres").map_or(0, |v| v.len()) as f64;
    let rules = match c.get("fuzzy.rules").and_then(|v| v.as_str()) {
        Some("grid") => centres.powi(n),
        _ => centres,
    };
    let steps = match sim.integrator {
        IntegratorKind::Rk4 | IntegratorKind::Euler => sim.duration / sim.dt,
        IntegratorKind::Dopri5 => 0.0,
    };
    let samples = s
        .spec
        .sampled
        .as_ref()
        .map_or(0.0, |sm| sm.rate * sim.duration);
    sim.duration <= 0.05
        && steps <= 5000.0
        && samples <= 5000.0
        && sim.duration / sim.record_interval <= 5000.0
        && rules <= 2000.0
}

/// Parses, checks the messages, builds and (when short) runs one scenario text.
fn exercise(text: &str, sets: &[String]) {
    let scenario = match Scenario::parse(text, ORIGIN, sets) {
        Ok(s) => s,
        Err(e) => return check_error(&e, "parse"),
    };
    // What was accepted prints and reads back to itself.
    let printed = scenario.to_toml();
    match Scenario::parse(&printed, ORIGIN, &[]) {
        Ok(again) => assert_eq!(again.spec, scenario.spec, "to_toml:\n{printed}"),
        Err(e) => panic!("to_toml does not read back: {e}\n{printed}"),
    }
    let mut built = match scenario.build() {
        Ok(b) => b,
        Err(e) => return check_error(&e, "build"),
    };
    if !short_enough(&scenario) {
        return;
    }
    if let Method::Dopri5(d) = &mut built.settings.method {
        d.max_steps = d.max_steps.min(5000);
    }
    let noisy = scenario
        .spec
        .sampled
        .as_ref()
        .is_some_and(|sm| sm.noise_std.iter().any(|&v| v > 0.0));
    match built.run() {
        // Whatever stops a run before its first step (settings the integrators refuse, a
        // control that is not finite at t = 0) is bad input, which `build` must refuse. Only
        // noise can move the measured e(0) out of the funnel after `build` checked it.
        Err(e) if noisy => assert!(!e.to_string().is_empty()),
        Err(e) => panic!("built, but the run cannot start: {e}\n{printed}"),
        Ok(run) => {
            if let Err(e) = &run.outcome {
                assert!(!e.to_string().is_empty());
            }
            let tr = &run.trajectory;
            for name in tr.names() {
                let col = tr.column(name).expect("named column");
                assert!(
                    col.iter().all(|v| v.is_finite()),
                    "column {name} is not finite\n{printed}"
                );
            }
        }
    }
}

#[test]
fn every_base_scenario_builds_and_runs_complete() {
    for i in 0..BASES.len() {
        let text = BASES[i];
        let s = Scenario::parse(text, ORIGIN, &[]).unwrap_or_else(|e| panic!("base {i}: {e}"));
        assert!(short_enough(&s), "base {i} is too long to fuzz");
        let run = s.build().unwrap_or_else(|e| panic!("base {i}: {e}")).run();
        let run = run.unwrap_or_else(|e| panic!("base {i}: {e}"));
        assert!(run.is_complete(), "base {i}: {:?}", run.outcome);
        assert!(run.trajectory.len() >= 2, "base {i}");
    }
    // And each kind is covered.
    let kinds: Vec<&str> = (0..BASES.len())
        .map(|i| {
            match Scenario::parse(BASES[i], ORIGIN, &[])
                .unwrap()
                .spec
                .plant
                .model
            {
                PlantModel::OneLink { .. } => "one-link",
                PlantModel::ThirdOrder { .. } => "third-order",
                PlantModel::Chain { .. } => "chain",
                PlantModel::Fmu(_) => "fmu",
            }
        })
        .collect();
    for k in ["one-link", "third-order", "chain"] {
        assert!(kinds.contains(&k), "{k}");
    }
}

proptest! {
    #![proptest_config(config(256))]

    #[test]
    fn arbitrary_text_is_refused_with_a_message(text in ".{0,200}") {
        exercise(&text, &[]);
    }

    #[test]
    fn arbitrary_bytes_are_refused_with_a_message(
        bytes in prop::collection::vec(any::<u8>(), 0..200)
    ) {
        exercise(&String::from_utf8_lossy(&bytes), &[]);
    }

    #[test]
    fn toml_shaped_text_is_refused_with_a_message(
        parts in prop::collection::vec(
            prop_oneof![
                prop::sample::select(
                    &["[simulation]", "[plant]", "[controller]", "[controller.funnel]",
                      "[[plant]]", "[sampled]", "[", "]", "\n", "=", " = ", "\"", "'", "#",
                      "{", "}", ",", "nan", "inf", "-inf", "1e400", "0x10", "true", "[1, 2]",
                      "\"rk4\"", "\"\"\"", "1979-05-27", "+", "."][..]
                ).prop_map(str::to_string),
                prop::sample::select(KEYS).prop_map(|k| k.rsplit('.').next().unwrap().to_string()),
                special_float().prop_map(|x| format!("{x}")),
            ],
            0..40,
        )
    ) {
        exercise(&parts.concat(), &[]);
    }

    #[test]
    fn mutated_scenarios_fail_cleanly_or_run_finite(
        which in 0..BASES.len(),
        mutations in prop::collection::vec(mutation(), 1..5),
        sets in prop::collection::vec(set_arg(), 0..2),
    ) {
        let mut tree = toml::Value::Table(base(which));
        for m in &mutations {
            mutate(&mut tree, m);
        }
        // Values TOML cannot write (none here, but say so rather than skip silently).
        let text = toml::to_string(&tree).expect("a table of plain values prints");
        exercise(&text, &sets);
    }

    #[test]
    fn plausible_changes_fail_cleanly_or_run_finite(
        which in 0..BASES.len(),
        changes in prop::collection::vec(
            prop_oneof![
                (any::<usize>(), plausible_value()).prop_map(|(i, v)| Mutation::SameType(i, v)),
                (
                    any::<usize>(),
                    prop_oneof![
                        prop::sample::select(&[-1.0, 0.0, 0.5, 2.0, 10.0, 0.1, 1e3][..]),
                        0.01..100.0_f64,
                    ],
                )
                    .prop_map(|(i, f)| Mutation::Scale(i, f)),
            ],
            1..4,
        ),
    ) {
        // Existing values changed within their type: most of these build and run, so the
        // runs' own failures (the funnel left, a value blowing up) get exercised.
        let mut tree = toml::Value::Table(base(which));
        for m in &changes {
            mutate(&mut tree, m);
        }
        let text = toml::to_string(&tree).expect("a table of plain values prints");
        exercise(&text, &[]);
    }

    #[test]
    fn overrides_alone_fail_cleanly_or_run_finite(
        which in 0..BASES.len(),
        sets in prop::collection::vec(set_arg(), 1..4),
    ) {
        exercise(BASES[which], &sets);
    }

    #[test]
    fn mutated_text_fails_cleanly(
        which in 0..BASES.len(),
        cut in any::<prop::sample::Index>(),
        insert in ".{0,8}",
    ) {
        // A base cut short (a crash while writing it) or with a stray insertion.
        let text = BASES[which];
        let mut at = cut.index(text.len() + 1);
        while !text.is_char_boundary(at) {
            at -= 1;
        }
        exercise(&text[..at], &[]);
        exercise(&format!("{}{insert}{}", &text[..at], &text[at..]), &[]);
    }
}
