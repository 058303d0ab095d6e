//! `ppctl serve`'s API end to end: the server started as a user starts it, spoken to over
//! plain HTTP. A run equals `ppctl run --set`, sample for sample, a search the search of
//! `ppctl tune SCENARIO.toml`; bad, huge, concurrent and superseded requests get their stated
//! answers and never bring the server down.

use crate::common::{ppctl, scenarios, temp_dir, text};
use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpStream;
use std::process::{Child, Stdio};

/// A server on a free port, stopped when dropped.
struct Server {
    child: Child,
    addr: String,
    /// This launch's token, from the address it printed.
    token: String,
}

impl Server {
    fn start(extra: &[&str]) -> Self {
        let mut child = crate::common::ppctl_command()
            .args(["serve", "--port", "0"])
            .args(extra)
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .expect("ppctl serve starts");
        let mut line = String::new();
        BufReader::new(child.stdout.take().unwrap())
            .read_line(&mut line)
            .unwrap();
        let addr = line
            .split("http://")
            .nth(1)
            .and_then(|rest| rest.split('/').next())
            .unwrap_or_else(|| panic!("no address in {line:?}"))
            .to_string();
        let token = line
            .split("?token=")
            .nth(1)
            .map(|t| t.split_whitespace().next().unwrap_or("").to_string())
            .unwrap_or_else(|| panic!("no token in {line:?}"));
        Self { child, addr, token }
    }

    /// One request as the page sends it (its host, JSON, the token); the status and the body.
    fn request(&self, method: &str, path: &str, body: &[u8]) -> (u16, String) {
        let headers = format!(
            "Host: {}\r\nContent-Type: application/json\r\nX-Ppctl-Token: {}\r\n",
            self.addr, self.token
        );
        self.raw(method, path, &headers, body)
    }

    /// One request with exactly `headers` (each line ending in CRLF); the status and the body.
    fn raw(&self, method: &str, path: &str, headers: &str, body: &[u8]) -> (u16, String) {
        let mut s = TcpStream::connect(&self.addr).unwrap();
        let head = format!(
            "{method} {path} HTTP/1.1\r\n{headers}Content-Length: {}\r\nConnection: close\r\n\r\n",
            body.len()
        );
        s.write_all(head.as_bytes()).unwrap();
        // A body over the limit may be refused before it is all sent.
        let _ = s.write_all(body);
        let mut answer = Vec::new();
        let _ = s.read_to_end(&mut answer);
        let answer = String::from_utf8_lossy(&answer).into_owned();
        let status = answer
            .split(' ')
            .nth(1)
            .and_then(|c| c.parse().ok())
            .unwrap_or_else(|| panic!("no status in {answer:?}"));
        let body = answer
            .split_once("\r\n\r\n")
            .map_or(String::new(), |(_, b)| b.to_string());
        (status, body)
    }

    fn post(&self, path: &str, body: &serde_json::Value) -> (u16, serde_json::Value) {
        let (status, text) = self.request("POST", path, body.to_string().as_bytes());
        let json = serde_json::from_str(&text).unwrap_or(serde_json::Value::Null);
        (status, json)
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// `trajectory.csv`'s column `name`, each number as Rust reads it.
fn csv_column(csv: &str, name: &str) -> Vec<f64> {
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let i = header.iter().position(|h| *h == name).unwrap();
    lines
        .map(|l| l.split(',').nth(i).unwrap().parse().unwrap())
        .collect()
}

#[test]
fn a_run_is_the_run_of_ppctl_run_sample_for_sample() {
    let server = Server::start(&[]);
    let (status, list) = server.request("GET", "/api/scenarios", b"");
    assert_eq!(status, 200);
    assert!(list.contains("\"paper-proposed\""), "{list}");
    let (status, keys) = server.request("GET", "/api/keys?scenario=paper-proposed", b"");
    assert_eq!(status, 200);
    let keys: serde_json::Value = serde_json::from_str(&keys).unwrap();
    assert!(keys["limits"]["work"].as_f64().is_some(), "{keys}");
    assert!(keys["keys"]
        .as_array()
        .unwrap()
        .iter()
        .any(|r| r["key"] == "controller.ts" && r["value"] == 15.0));

    let (status, run) = server.post(
        "/api/run",
        &serde_json::json!({
            "scenario": "paper-proposed",
            "set": { "controller.ts": 12.5, "sampled.rate": 500 }
        }),
    );
    assert_eq!(status, 200, "{run}");
    let dir = temp_dir("serve", "same");
    let o = ppctl(&[
        "run",
        scenarios().join("paper-proposed.toml").to_str().unwrap(),
        "--set",
        "controller.ts=12.5",
        "--set",
        "sampled.rate=500",
        "--out",
        dir.to_str().unwrap(),
        "--no-plots",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let csv = std::fs::read_to_string(dir.join("trajectory.csv")).unwrap();
    let names: Vec<String> = serde_json::from_value(run["names"].clone()).unwrap();
    assert_eq!(
        names.join(","),
        csv.lines().next().unwrap(),
        "the columns, in order"
    );
    for name in ["t", "e", "lower", "upper", "u", "mu", "fhat"] {
        let served: Vec<f64> = serde_json::from_value(run["columns"][name].clone()).unwrap();
        assert_eq!(served, csv_column(&csv, name), "column {name}");
    }
    assert_eq!(run["outcome"], "kept");
    let metrics: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("metrics.json")).unwrap()).unwrap();
    assert_eq!(run["metrics"]["iae"], metrics["iae"]);
    // The resolved scenario runs unchanged with `ppctl run`, to the same trajectory.
    let file = dir.join("served.toml");
    std::fs::write(&file, run["scenario"].as_str().unwrap()).unwrap();
    let again = dir.join("again");
    let o = ppctl(&[
        "run",
        file.to_str().unwrap(),
        "--out",
        again.to_str().unwrap(),
        "--no-plots",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    assert_eq!(
        std::fs::read_to_string(again.join("trajectory.csv")).unwrap(),
        csv
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_requests_get_400_with_the_key_and_a_body_over_the_limit_413() {
    let server = Server::start(&[]);
    let cases: [(&[u8], &str, &str); 6] = [
        (b"{not json", "body", "not a request"),
        (
            br#"{"scenario": "paper-proposed", "sett": {}}"#,
            "body",
            "unknown field",
        ),
        (
            br#"{"scenario": "nosuch"}"#,
            "scenario",
            "no scenario named",
        ),
        (
            br#"{"scenario": "paper-proposed", "set": {"controller.ts": -2}}"#,
            "controller.ts",
            "controller.ts",
        ),
        (
            br#"{"scenario": "paper-proposed", "set": {"controller.tss": 2}}"#,
            "controller.tss",
            "did you mean",
        ),
        (
            br#"{"scenario": "[plant]\nkind = \"chain\"\norder = 0\n"}"#,
            "plant.order",
            "plant.order",
        ),
    ];
    for (body, key, says) in cases {
        let (status, text) = server.request("POST", "/api/run", body);
        let json: serde_json::Value = serde_json::from_str(&text).unwrap();
        let shown = String::from_utf8_lossy(body);
        assert_eq!(status, 400, "{shown}: {text}");
        assert_eq!(json["key"], key, "{shown}: {text}");
        assert!(
            json["error"].as_str().unwrap().contains(says),
            "{shown}: {text}"
        );
    }
    let huge = vec![b' '; 2 << 20];
    let (status, text) = server.request("POST", "/api/run", &huge);
    assert_eq!(status, 413);
    let json: serde_json::Value = serde_json::from_str(&text).expect("a JSON 413");
    assert!(json["error"].as_str().unwrap().contains("limit"), "{text}");
    // Work over the limits is refused before it starts, naming the key to change: a run that
    // would record 300 001 samples, the issue's 3·10^7 steps recorded once, a step limit of
    // 1e9 and a thousand-second run.
    for (set, key) in [
        (
            serde_json::json!({ "simulation.record_interval": 1e-4 }),
            "simulation.record_interval",
        ),
        (
            serde_json::json!({ "simulation.duration": 300, "simulation.dt": 1e-5,
                                "simulation.record_interval": 300 }),
            "simulation.dt",
        ),
        (
            serde_json::json!({ "simulation.integrator": "dopri5",
                                "simulation.max_steps": 1_000_000_000u64 }),
            "simulation.max_steps",
        ),
        (
            serde_json::json!({ "simulation.duration": 1001, "simulation.record_interval": 1 }),
            "simulation.dt",
        ),
    ] {
        let started = std::time::Instant::now();
        let (status, answer) = server.post(
            "/api/run",
            &serde_json::json!({ "scenario": "paper-proposed", "set": set }),
        );
        assert_eq!(status, 400, "{set}: {answer}");
        assert_eq!(answer["key"], key, "{set}: {answer}");
        assert!(
            answer["error"]
                .as_str()
                .unwrap()
                .contains("the server takes at most")
                || key == "simulation.record_interval",
            "{answer}"
        );
        // Refused before any run (a run of 3e7 steps takes many seconds).
        assert!(started.elapsed() < std::time::Duration::from_secs(5));
    }
    // And the server still answers.
    let (status, _) = server.request("GET", "/api/scenarios", b"");
    assert_eq!(status, 200);
}

#[test]
fn concurrent_superseded_and_overlong_runs_get_their_answers_and_the_server_stays_up() {
    let server = Server::start(&["--time-limit", "1"]);
    let short = serde_json::json!({
        "scenario": "third-order-chain",
        "set": { "simulation.duration": 2.0 }
    });
    // Eight at once: two run, the others wait for them.
    std::thread::scope(|s| {
        let answers: Vec<_> = (0..8)
            .map(|_| s.spawn(|| server.post("/api/run", &short).0))
            .collect();
        for a in answers {
            assert_eq!(a.join().unwrap(), 200);
        }
    });
    // A run within the work limit (7.5·10^6 steps, recorded once a second) that takes longer
    // than the time limit is cut there, with an error, though it records few samples.
    let slow = serde_json::json!({
        "scenario": "paper-proposed",
        "set": { "simulation.dt": 4e-6, "simulation.record_interval": 30 }
    });
    let started = std::time::Instant::now();
    let (status, answer) = server.post("/api/run", &slow);
    assert_eq!(status, 503, "{answer}");
    assert!(
        started.elapsed() < std::time::Duration::from_millis(2500),
        "cut within the limit, not at a recorded sample: {:?}",
        started.elapsed()
    );
    assert!(
        answer["error"]
            .as_str()
            .unwrap()
            .contains("over its time limit"),
        "{answer}"
    );
    // A page's next run supersedes its run in flight: that one is cut, the next answered.
    let long = serde_json::json!({
        "scenario": "paper-proposed",
        "set": { "simulation.dt": 4e-6 },
        "page": "p1"
    });
    let next = serde_json::json!({
        "scenario": "third-order-chain",
        "set": { "simulation.duration": 1.0 },
        "page": "p1"
    });
    std::thread::scope(|s| {
        let first = s.spawn(|| server.post("/api/run", &long));
        std::thread::sleep(std::time::Duration::from_millis(300));
        let second = server.post("/api/run", &next);
        assert_eq!(second.0, 200, "{}", second.1);
        let (status, answer) = first.join().unwrap();
        assert_eq!(status, 409, "{answer}");
        assert!(answer["error"].as_str().unwrap().contains("superseded"));
    });
    // A search that takes longer than the time limit is cut there and not answered as found;
    // one the page's next run supersedes is cut too.
    let slow = serde_json::json!({
        "scenario": "paper-proposed",
        "set": { "simulation.dt": 1e-5 },
        "budget": 3,
        "page": "p2"
    });
    let started = std::time::Instant::now();
    let (status, answer) = server.post("/api/tune", &slow);
    assert_eq!(status, 503, "{answer}");
    assert!(started.elapsed() < std::time::Duration::from_millis(2500));
    assert!(answer["values"].is_null(), "{answer}");
    assert_eq!(answer["key"], "budget", "{answer}");
    assert!(
        answer["error"]
            .as_str()
            .unwrap()
            .contains("over its time limit"),
        "{answer}"
    );
    std::thread::scope(|s| {
        let search = s.spawn(|| server.post("/api/tune", &slow));
        std::thread::sleep(std::time::Duration::from_millis(300));
        let run = serde_json::json!({
            "scenario": "third-order-chain",
            "set": { "simulation.duration": 1.0 },
            "page": "p2"
        });
        let (status, answer) = server.post("/api/run", &run);
        assert_eq!(status, 200, "{answer}");
        let (status, answer) = search.join().unwrap();
        assert_eq!(status, 409, "{answer}");
        assert!(answer["error"].as_str().unwrap().contains("superseded"));
    });
    let (status, _) = server.post("/api/run", &short);
    assert_eq!(status, 200);
}

#[test]
fn a_comparison_answers_its_rows_and_each_laws_error() {
    let server = Server::start(&[]);
    let (status, answer) = server.post(
        "/api/compare",
        &serde_json::json!({
            "scenario": "third-order-chain",
            "set": { "simulation.duration": 2.0 },
            "controllers": ["proposed", "smc"]
        }),
    );
    assert_eq!(status, 200, "{answer}");
    let rows = answer["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 2);
    let laws = answer["laws"].as_array().unwrap();
    assert_eq!(laws.len(), 2);
    for (law, row) in laws.iter().zip(rows) {
        assert_eq!(
            law["t"].as_array().unwrap().len(),
            law["e"].as_array().unwrap().len()
        );
        // Each law's own outcome, as a run gives it, and the row's agrees.
        let outcome = law["outcome"].as_str().unwrap();
        assert!(
            ["kept", "left", "stopped", "failed"].contains(&outcome),
            "{law}"
        );
        assert!(law["describe"].as_str().is_some() && law["metrics"].is_object());
        assert_eq!(law["end_mark"].is_null(), outcome == "kept", "{law}");
        assert_eq!(row["outcome"].as_str(), Some(outcome), "{row}");
    }
    assert!(answer["funnel"]["upper"].as_array().is_some());
    let (status, answer) = server.post(
        "/api/compare",
        &serde_json::json!({ "scenario": "third-order-chain", "controllers": ["nosuch"] }),
    );
    assert_eq!(status, 400, "{answer}");
}

/// The search `ppctl tune SCENARIO.toml --budget BUDGET --set …` makes, by the library: its
/// searched dimensions and its summary.
fn library_search(
    name: &str,
    sets: &[&str],
    budget: usize,
) -> (
    Vec<ppctl_lab::tune::Dimension>,
    ppctl_lab::tune::results::Summary,
) {
    let text = std::fs::read_to_string(scenarios().join(format!("{name}.toml"))).unwrap();
    let tree = ppctl_lab::scenario::parse_tree(&text, name).unwrap();
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    let search =
        ppctl_lab::tune::of_scenario::tune_of_scenario(tree, name, &sets, Some(budget)).unwrap();
    let evaluations = ppctl_lab::tune::run(&search, Vec::new(), &|_, _| {});
    let summary = ppctl_lab::tune::results::summary(&search, &evaluations);
    (search.dimensions, summary)
}

#[test]
fn a_search_is_the_search_of_ppctl_tune_and_its_set_runs_the_best() {
    let server = Server::start(&[]);
    let (status, tuned) = server.post(
        "/api/tune",
        &serde_json::json!({ "scenario": "paper-proposed", "budget": 8 }),
    );
    assert_eq!(status, 200, "{tuned}");
    let (dimensions, s) = library_search("paper-proposed", &[], 8);
    // The kind's main gains, each within its bounds, and the library's answer to the bit.
    let keys: Vec<&str> = dimensions.iter().map(|d| d.key.as_str()).collect();
    assert_eq!(
        keys,
        [
            "controller.k.0",
            "controller.k.1",
            "controller.observer.c1",
            "controller.observer.c2",
            "controller.tau.0"
        ]
    );
    let gains = ppctl_lab::tune::comparison::main_gains("proposed");
    for d in &dimensions {
        let value = tuned["values"][&d.key].as_f64().unwrap();
        let (_, min, max) = gains
            .iter()
            .find(|(g, _, _)| d.key.starts_with(&format!("controller.{g}")))
            .unwrap();
        assert!((*min..=*max).contains(&value), "{} = {value}", d.key);
    }
    assert_eq!(tuned["values"], serde_json::json!(s.values));
    assert_eq!(tuned["evaluations"], 8);
    assert_eq!(tuned["feasible"], s.feasible);
    assert_eq!(tuned["feasible_found"], s.feasible_found);
    assert_eq!(tuned["best"], serde_json::json!(s.best));
    assert_eq!(tuned["objective"], serde_json::json!(s.objective));
    assert_eq!(tuned["iae"], serde_json::json!(s.metrics.unwrap().iae));
    assert!(tuned["feasible_found"].as_bool().unwrap(), "{tuned}");
    assert_eq!(tuned["describe"], "kept");
    // Every entry of k and τ was searched: the arrays are written whole.
    let set = &tuned["set"];
    assert_eq!(set["controller.k"][1], tuned["values"]["controller.k.1"]);
    assert_eq!(
        set["controller.tau"][0],
        tuned["values"]["controller.tau.0"]
    );
    // The next run takes the set and runs the best candidate: its metrics are the search's.
    let (status, run) = server.post(
        "/api/run",
        &serde_json::json!({ "scenario": "paper-proposed", "set": set }),
    );
    assert_eq!(status, 200, "{run}");
    assert_eq!(run["metrics"]["iae"], tuned["iae"]);
    assert_eq!(run["metrics"]["peak_abs_u"], tuned["peak_abs_u"]);
    assert_eq!(run["describe"], tuned["describe"]);

    // With the page's overrides: the search starts from them, and the set keeps the others
    // and drops the one a found array replaces.
    let page = serde_json::json!({ "simulation.duration": 5.0, "controller.k.1": 3.0 });
    let (status, tuned) = server.post(
        "/api/tune",
        &serde_json::json!({ "scenario": "third-order-chain", "set": page, "budget": 6 }),
    );
    assert_eq!(status, 200, "{tuned}");
    let (_, s) = library_search(
        "third-order-chain",
        &["controller.k.1=3.0", "simulation.duration=5.0"],
        6,
    );
    assert_eq!(tuned["values"], serde_json::json!(s.values));
    let set = tuned["set"].as_object().unwrap();
    let mut keys: Vec<&str> = set.keys().map(String::as_str).collect();
    keys.sort();
    assert_eq!(
        keys,
        [
            "controller.k",
            "controller.observer.c1",
            "controller.observer.c2",
            "controller.tau",
            "simulation.duration"
        ],
        "{tuned}"
    );
    assert_eq!(set["controller.k"].as_array().unwrap().len(), 3);
    let (status, run) = server.post(
        "/api/run",
        &serde_json::json!({ "scenario": "third-order-chain", "set": set }),
    );
    assert_eq!(status, 200, "{run}");
    assert_eq!(run["metrics"]["iae"], tuned["iae"]);
}

#[test]
fn a_search_over_its_limits_is_refused_by_the_key_to_change() {
    let server = Server::start(&[]);
    // The paper's case is 6e5 of work a run: 33 runs fit in the search's 2e7, 34 do not.
    for (budget, says) in [
        (serde_json::json!(0), "1 to 60"),
        (serde_json::json!(61), "1 to 60"),
        (serde_json::json!(34), "at most 33 evaluations"),
        (serde_json::json!(-1), "a number of evaluations"),
        (serde_json::json!("many"), "a number of evaluations"),
    ] {
        let started = std::time::Instant::now();
        let (status, answer) = server.post(
            "/api/tune",
            &serde_json::json!({ "scenario": "paper-proposed", "budget": budget }),
        );
        assert_eq!(status, 400, "{budget}: {answer}");
        assert_eq!(answer["key"], "budget", "{budget}: {answer}");
        assert!(answer["error"].as_str().unwrap().contains(says), "{answer}");
        assert!(started.elapsed() < std::time::Duration::from_secs(2));
    }
    // A run over a run's limits is refused by its own key; the other routes' keys by theirs.
    for (body, key) in [
        (
            serde_json::json!({ "scenario": "paper-proposed",
                                "set": { "simulation.duration": 1001 } }),
            "simulation.dt",
        ),
        (
            serde_json::json!({ "scenario": "paper-proposed", "controllers": ["pid"] }),
            "controllers",
        ),
        (
            serde_json::json!({ "scenario": "paper-proposed", "set": { "controller.ts": -2 } }),
            "controller.ts",
        ),
    ] {
        let (status, answer) = server.post("/api/tune", &body);
        assert_eq!(status, 400, "{body}: {answer}");
        assert_eq!(answer["key"], key, "{body}: {answer}");
    }
    let (status, answer) = server.post(
        "/api/run",
        &serde_json::json!({ "scenario": "paper-proposed", "budget": 8 }),
    );
    assert_eq!((status, answer["key"].as_str()), (400, Some("budget")));
    let (status, limits) = server.request("GET", "/api/keys?scenario=paper-proposed", b"");
    assert_eq!(status, 200);
    let limits: serde_json::Value = serde_json::from_str(&limits).unwrap();
    assert_eq!(limits["limits"]["tune_budget"], 24, "{limits}");
}

/// `text` for a query string: every byte but a letter or a digit as `%XX`.
fn query(text: &str) -> String {
    text.bytes()
        .map(|b| {
            if b.is_ascii_alphanumeric() {
                (b as char).to_string()
            } else {
                format!("%{b:02X}")
            }
        })
        .collect()
}

/// Whether the declaration of the row `row` of a scenario's key table, among `declared` (every
/// key of every kind), is flagged for a slider: the declaration of its path in its table, of
/// the kind the scenario's `rows` read (`[controller], kind = "pid"` when `controller.kind`
/// is `pid`). A parameter of `[parameters]` has no declaration and always has one.
fn declared_slider(
    row: &serde_json::Value,
    rows: &[serde_json::Value],
    declared: &[ppctl_lab::scenario::keys::KeyRow],
) -> bool {
    let (key, table) = (row["key"].as_str().unwrap(), row["table"].as_str().unwrap());
    if table == "[parameters]" {
        return true;
    }
    let value_of = |k: &str| rows.iter().find(|r| r["key"] == k).map(|r| &r["value"]);
    let found: Vec<bool> = declared
        .iter()
        .filter(|d| d.key == key)
        .filter(|d| match d.table.strip_prefix(table) {
            Some("") => true,
            Some(when) => {
                // `, kind = "pid"`: the key `kind` of this table is `pid`.
                let (by, kind) = when
                    .trim_start_matches(", ")
                    .split_once(" = ")
                    .unwrap_or_else(|| panic!("{key}: table {:?}", d.table));
                let section = table.trim_start_matches('[').trim_end_matches(']');
                value_of(&format!("{section}.{by}"))
                    .and_then(|v| v.as_str())
                    .is_some_and(|v| format!("\"{v}\"") == kind)
            }
            None => false,
        })
        .map(|d| d.slider)
        .collect();
    assert_eq!(
        found.len(),
        1,
        "{key} in {table}: {} declarations",
        found.len()
    );
    found[0]
}

#[test]
fn the_page_is_told_the_kinds_and_which_keys_get_a_slider_by_the_key_table() {
    use ppctl_lab::scenario::controllers::KINDS;
    let server = Server::start(&[]);
    let (status, text) = server.request("GET", "/api/kinds", b"");
    assert_eq!(status, 200, "{text}");
    let kinds: Vec<serde_json::Value> = serde_json::from_str(&text).unwrap();
    assert_eq!(kinds.len(), KINDS.len(), "{text}");
    for (served, kind) in kinds.iter().zip(KINDS) {
        assert_eq!(served["name"], kind.name);
        assert_eq!(served["summary"], kind.summary);
        assert_eq!(
            served["orders"],
            serde_json::json!([kind.orders.0, kind.orders.1])
        );
    }

    // Every kind on scenarios of every actuator, with and without [sampled], with parameters,
    // with each funnel transform and shape: a row's `slider` is its declaration's.
    let declared = ppctl_lab::scenario::keys::every_key();
    let mut sliders = std::collections::BTreeSet::new();
    let mut answered = 0;
    for scenario in [
        "paper-proposed",
        "one-link-expression",
        "fourth-order-saturated",
        "third-order-sampled",
    ] {
        for kind in KINDS {
            for extra in [
                serde_json::json!({}),
                serde_json::json!({ "sampled.rate": 1000, "sampled.noise_std": 0.001 }),
                serde_json::json!({ "controller.funnel.kind": "exponential" }),
            ] {
                let mut set = serde_json::json!({ "controller": { "kind": kind.name } });
                set.as_object_mut()
                    .unwrap()
                    .extend(extra.as_object().unwrap().clone());
                let path = format!(
                    "/api/keys?scenario={scenario}&set={}",
                    query(&set.to_string())
                );
                let (status, text) = server.request("GET", &path, b"");
                if status != 200 {
                    // A kind that does not fit the plant's order, or a funnel it does not take.
                    assert!(
                        scenario != "paper-proposed" || extra != serde_json::json!({}),
                        "{}: {text}",
                        kind.name
                    );
                    continue;
                }
                answered += 1;
                let answer: serde_json::Value = serde_json::from_str(&text).unwrap();
                let rows = answer["keys"].as_array().unwrap();
                for row in rows {
                    let served = row["slider"]
                        .as_bool()
                        .unwrap_or_else(|| panic!("no `slider` in {row}"));
                    assert_eq!(
                        served,
                        declared_slider(row, rows, &declared),
                        "{scenario}, {}, {extra}: {}",
                        kind.name,
                        row["key"]
                    );
                    if served {
                        sliders.insert(row["key"].as_str().unwrap().to_string());
                    }
                }
            }
        }
    }
    assert!(answered >= 2 * KINDS.len(), "{answered} answered");
    // What the page showed before the key table said it: the gains, the funnel, the
    // dead-zone, the parameters and the digital loop, not initial states, limits or the fuzzy
    // sets.
    for key in [
        "controller.ts",
        "controller.k",
        "controller.observer.c1",
        "controller.kp",
        "controller.funnel.lower0",
        "controller.funnel.q0",
        "controller.funnel.rate",
        "actuator.slope",
        "sampled.rate",
        "sampled.noise_std",
    ] {
        assert!(sliders.contains(key), "{key}: {sliders:?}");
    }
    assert!(sliders.iter().any(|k| k.starts_with("parameters.")));
    for key in [
        "controller.slope",
        "controller.w0",
        "controller.observer.p1",
        "controller.fuzzy.centres",
        "controller.mu_max",
        "controller.rho0",
        "controller.funnel.order",
        "actuator.max",
        "plant.initial_state",
        "simulation.dt",
    ] {
        assert!(!sliders.contains(key), "{key}");
    }
}

#[test]
fn only_its_own_page_may_drive_it_and_every_answer_is_json() {
    let server = Server::start(&[]);
    let body = br#"{"scenario": "third-order-chain", "set": {"simulation.duration": 1.0}}"#;
    let own = format!("Host: {}\r\n", server.addr);
    let json = "Content-Type: application/json\r\n";
    let token = format!("X-Ppctl-Token: {}\r\n", server.token);
    // A cross-site "simple" request (no preflight), a rebound host name, no token, a wrong one.
    let refused = [
        (
            format!("{own}Content-Type: text/plain\r\nOrigin: http://evil.example\r\n{token}"),
            403,
            "Origin",
        ),
        (
            format!("{own}Content-Type: text/plain\r\n{token}"),
            415,
            "application/json",
        ),
        (format!("Host: evil.example\r\n{json}{token}"), 403, "Host"),
        (
            format!("Host: evil.example:80\r\n{json}{token}"),
            403,
            "Host",
        ),
        (format!("{own}{json}"), 403, "token"),
        (format!("{own}{json}X-Ppctl-Token: 0123\r\n"), 403, "token"),
    ];
    for (headers, status, says) in refused {
        let (got, text) = server.raw("POST", "/api/run", &headers, body);
        assert_eq!(got, status, "{headers:?}: {text}");
        let answer: serde_json::Value = serde_json::from_str(&text).expect("a JSON error");
        assert!(answer["error"].as_str().unwrap().contains(says), "{text}");
    }
    // The page itself is served without a token (its address carries it for the script).
    let (status, page) = server.raw("GET", "/", &own, b"");
    assert_eq!(status, 200);
    assert!(page.contains("<title>ppctl"));
    let (status, _) = server.raw("GET", "/favicon.ico", &own, b"");
    assert_eq!(status, 200);
    // Its own origin with the token is answered, the query's token as the header's.
    let origin = format!("Origin: http://{}\r\n", server.addr);
    let (status, text) = server.raw(
        "POST",
        "/api/run",
        &format!("{own}{json}{origin}{token}"),
        body,
    );
    assert_eq!(status, 200, "{text}");
    let path = format!("/api/keys?scenario=paper-proposed&token={}", server.token);
    let (status, _) = server.raw("GET", &path, &own, b"");
    assert_eq!(status, 200);
    // What no handler takes answers JSON too: a missing scenario, an unreadable query, a wrong
    // method, an unknown route.
    for (method, path, status, says) in [
        ("GET", "/api/keys", 400, "no scenario"),
        (
            "GET",
            "/api/keys?scenario=paper-proposed&set=%7B",
            400,
            "set",
        ),
        ("GET", "/api/run", 405, "does not take GET"),
        ("GET", "/api/nosuch", 404, "no route"),
    ] {
        let (got, text) = server.request(method, path, b"");
        assert_eq!(got, status, "{method} {path}: {text}");
        let answer: serde_json::Value = serde_json::from_str(&text).expect("a JSON error");
        assert!(answer["error"].as_str().unwrap().contains(says), "{text}");
    }
}

#[test]
fn no_request_makes_the_server_load_a_binary() {
    let dir = temp_dir("serve", "fmu");
    crate::fmu_make::duffing_fmu(&dir.join("models"), "duffing", "both");
    let plant = "[plant]\nkind = \"fmu\"\npath = \"models/duffing.fmu\"\ninput = \"u\"\n\
                 disturbance_input = \"d\"\nstates = [\"x1\", \"x2\"]\n\
                 [reference]\nyd = \"sin(t)\"\n[controller]\nkind = \"proposed\"\n\
                 [controller.funnel]\nlower0 = -1.5\nupper0 = 1.5\n\
                 lower_inf = -0.05\nupper_inf = 0.05\npaper_ordering = false\n"
        .to_string();
    let file = dir.join("plant.toml");
    std::fs::write(&file, &plant).unwrap();
    let server = Server::start(&[
        file.to_str().unwrap(),
        scenarios().join("paper-proposed.toml").to_str().unwrap(),
    ]);
    let fmu = dir.join("models/duffing.fmu").display().to_string();
    let refused = [
        // Scenario text sent with an FMU in it.
        serde_json::json!({"scenario": plant.replace("models/duffing.fmu", &fmu)}),
        // A shipped scenario's plant made an FMU by `set`.
        serde_json::json!({"scenario": "paper-proposed", "set": {
            "plant.kind": "fmu", "plant.path": fmu, "plant.input": "u",
            "plant.states": ["x1", "x2"]}}),
        // The command line's FMU scenario with its path moved.
        serde_json::json!({"scenario": "plant", "set": {"plant.path": "/tmp/elsewhere.fmu"}}),
    ];
    // The command line's FMU scenario itself runs: its binary was named by the user.
    let (status, answer) = server.post("/api/run", &serde_json::json!({"scenario": "plant"}));
    assert_eq!(status, 200, "{answer}");
    for body in refused {
        let (status, answer) = server.post("/api/run", &body);
        assert_eq!(status, 400, "{body}: {answer}");
        assert!(
            answer
                .to_string()
                .contains("cannot make the server load a binary"),
            "{answer}"
        );
    }
}
