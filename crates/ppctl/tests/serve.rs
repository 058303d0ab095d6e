//! `ppctl serve`'s API end to end: the server started as a user starts it, spoken to over
//! plain HTTP. A run equals `ppctl run --set`, sample for sample; bad, huge, concurrent and
//! superseded requests get their stated answers and never bring the server down.

mod common;

use common::{ppctl, scenarios, temp_dir, text};
use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpStream;
use std::process::{Child, Stdio};

/// A server on a free port, stopped when dropped.
struct Server {
    child: Child,
    addr: String,
}

impl Server {
    fn start(extra: &[&str]) -> Self {
        let mut child = common::ppctl_command()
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
        Self { child, addr }
    }

    /// One request; the status and the body.
    fn request(&self, method: &str, path: &str, body: &[u8]) -> (u16, String) {
        let mut s = TcpStream::connect(&self.addr).unwrap();
        let head = format!(
            "{method} {path} HTTP/1.1\r\nHost: {}\r\nContent-Type: application/json\r\n\
             Content-Length: {}\r\nConnection: close\r\n\r\n",
            self.addr,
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
    assert!(keys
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
    let (status, _) = server.request("POST", "/api/run", &huge);
    assert_eq!(status, 413);
    // A run that would record a million samples is refused before it starts.
    let (status, answer) = server.post(
        "/api/run",
        &serde_json::json!({ "scenario": "paper-proposed", "set": { "simulation.duration": 10000.0 } }),
    );
    assert_eq!(status, 400, "{answer}");
    assert_eq!(answer["key"], "simulation.record_interval");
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
    // A run far over the limit (3·10^7 steps) is cut, with an error.
    let (status, answer) = server.post(
        "/api/run",
        &serde_json::json!({
            "scenario": "paper-proposed",
            "set": { "simulation.dt": 1e-6 }
        }),
    );
    assert_eq!(status, 503, "{answer}");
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
        "set": { "simulation.dt": 1e-6 },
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
    for law in laws {
        assert_eq!(
            law["t"].as_array().unwrap().len(),
            law["e"].as_array().unwrap().len()
        );
    }
    assert!(answer["funnel"]["upper"].as_array().is_some());
    let (status, answer) = server.post(
        "/api/compare",
        &serde_json::json!({ "scenario": "third-order-chain", "controllers": ["nosuch"] }),
    );
    assert_eq!(status, 400, "{answer}");
}
