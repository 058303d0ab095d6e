"""`ppctl serve` in a real browser: Debian's Chromium (/usr/bin/chromium) driven by Playwright
for Python with ``executable_path``, so nothing downloads a browser.

Moves the t_s slider and checks that the plotted e(t) equals ``ppctl run --set
controller.ts=…`` sample for sample; enters a bad value and checks the message; opens a view
from its URL; clicks "Tune" and checks that the fields take the gains found (at four
significant digits) and the run of them is drawn; serves a plant FMU named on its command line
and checks its run and a slider of its parameter against ``ppctl run``; saves screenshots (``PPCTL_SCREENSHOTS``, default ``target/screenshots``) and the
times from a slider move to a redrawn plot (``serve-timing.json`` there).

Run: ``python -m pytest crates/ppctl/tests/e2e`` after ``cargo build --release -p ppctl``
(``PPCTL_BIN`` names another binary, ``CHROMIUM`` another browser).
"""

import csv
import json
import os
import pathlib
import re
import statistics
import shutil
import subprocess
import sys

import pytest
from playwright.sync_api import expect, sync_playwright

REPO = pathlib.Path(__file__).resolve().parents[4]
BIN = os.environ.get("PPCTL_BIN", str(REPO / "target" / "release" / "ppctl"))
CHROMIUM = os.environ.get("CHROMIUM", "/usr/bin/chromium")
SHOTS = pathlib.Path(os.environ.get("PPCTL_SCREENSHOTS", REPO / "target" / "screenshots"))
# Chromium as root in a sandbox with a closed network (docs/serve.md).
FLAGS = ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync"]


def start(args):
    """`ppctl serve --port 0 ARGS`, and the address it prints with its token."""
    p = subprocess.Popen([BIN, "serve", "--port", "0", *args], stdout=subprocess.PIPE, text=True)
    line = p.stdout.readline()
    # The address with this launch's token: http://127.0.0.1:PORT/?token=…
    match = re.search(r"http://\S+/\?token=[0-9a-f]+", line)
    assert match, f"no address in {line!r}"
    return p, match.group(0)


@pytest.fixture(scope="module")
def server():
    p, address = start([])
    yield address
    p.terminate()
    p.wait(timeout=10)


@pytest.fixture(scope="module")
def fmu_server(tmp_path_factory):
    """The server with the benchmark's flexible joint given as a plant FMU on its command line:
    the FMU built from C by benchmarks/fmu/build.py, beside a copy of its scenario."""
    tmp = tmp_path_factory.mktemp("fmu-plant")
    (tmp / "plants").mkdir()
    (tmp / "fmu").mkdir()
    subprocess.run([sys.executable, str(REPO / "benchmarks" / "fmu" / "build.py"), "--out",
                    str(tmp / "fmu" / "FlexibleJoint.fmu")], check=True, capture_output=True)
    scenario = tmp / "plants" / "flexible-joint-fmu.toml"
    shutil.copy(REPO / "benchmarks" / "plants" / "flexible-joint-fmu.toml", scenario)
    p, address = start([str(scenario)])
    yield address, scenario
    p.terminate()
    p.wait(timeout=10)


@pytest.fixture(scope="module")
def browser():
    SHOTS.mkdir(parents=True, exist_ok=True)
    with sync_playwright() as pw:
        b = pw.chromium.launch(executable_path=CHROMIUM, headless=True, args=FLAGS)
        yield b
        b.close()


def open_page(browser, url):
    # The server's Content-Security-Policy forbids evaluating strings as script, which is how
    # Playwright evaluates the tests' predicates; the page itself runs under it in
    # test_the_page_runs_under_its_own_content_security_policy.
    page = browser.new_page(viewport={"width": 1440, "height": 900}, bypass_csp=True)
    page.goto(url)
    page.wait_for_function("window.ppctl && window.ppctl.runs >= 1", timeout=60_000)
    return page


def settle(page):
    """Waits until the run drawn is the one of the page's current overrides."""
    page.wait_for_function(
        "JSON.stringify(window.ppctl.set) === window.ppctl.drawn"
        " && document.getElementById('status').textContent === 'done'",
        timeout=60_000,
    )


def cli_column(tmp, sets, name, scenario=REPO / "scenarios" / "paper-proposed.toml"):
    out = tmp / "cli"
    args = [BIN, "run", str(scenario), "--out", str(out), "--no-plots"]
    for s in sets:
        args += ["--set", s]
    done = subprocess.run(args, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    with open(out / "trajectory.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    return [float(r[name]) for r in rows], [float(r["t"]) for r in rows]


def test_moving_the_ts_slider_redraws_what_ppctl_run_gives(server, browser, tmp_path):
    page = open_page(browser, server + "#scenario=paper-proposed")
    slider = page.locator('input[type=range][data-key="controller.ts"]')
    field = page.locator('input[type=text][data-key="controller.ts"]')
    assert field.input_value() == "15"
    slider.focus()
    for _ in range(30):
        slider.press("ArrowLeft")
    settle(page)
    ts = field.input_value()
    assert float(ts) < 15
    plotted = page.evaluate("({t: ppctl.plotted.t, e: ppctl.plotted.e})")
    e, t = cli_column(tmp_path, [f"controller.ts={ts}"], "e")
    assert plotted["t"] == t
    # JSON carries each double exactly (the shortest round-trip form), so equal, not close.
    assert plotted["e"] == e
    assert page.locator("#outcome").text_content().startswith("kept")
    page.screenshot(path=str(SHOTS / "serve-ts.png"), full_page=True)

    # The time of a slider move to a redrawn plot, one key press at a time, by RK4 (the
    # scenario's) and by Dormand-Prince.
    timing = {"rk4": moves(page, slider)}
    page = open_page(browser, server + '#scenario=paper-proposed&set={"simulation.integrator":"dopri5"}')
    timing["dopri5"] = moves(page, page.locator('input[type=range][data-key="controller.ts"]'))
    summary = {k: {"ms": v, "median_ms": statistics.median(v)} for k, v in timing.items()}
    summary["scenario"] = "paper-proposed, 30 s, 3001 samples; RK4 at dt 1e-4, or dopri5"
    (SHOTS / "serve-timing.json").write_text(json.dumps(summary, indent=1))


def moves(page, slider, n=8):
    """The input-to-redraw time of `n` single moves of `slider`, in ms."""
    slider.focus()
    times = []
    for _ in range(n):
        before = page.evaluate("ppctl.runs")
        slider.press("ArrowRight")
        page.wait_for_function(f"ppctl.runs > {before}", timeout=60_000)
        settle(page)
        times.append(page.evaluate("ppctl.lastRedrawMs"))
    return times


def test_a_bad_value_is_refused_with_the_key_named(server, browser):
    page = open_page(browser, server + "#scenario=paper-proposed")
    field = page.locator('input[type=text][data-key="controller.ts"]')
    field.fill("-2")
    field.press("Enter")
    page.wait_for_function(
        "document.getElementById('message').textContent.includes('controller.ts')", timeout=30_000)
    message = page.locator("#message").text_content()
    assert "-2" in message, message
    assert page.locator("#outcome").text_content() == "refused"
    assert "error" in page.locator('.key[data-key="controller.ts"]').get_attribute("class")
    # The last good run's plots stay, faded, and no metrics are shown for the refused input.
    assert "stale" in page.locator("#plots").get_attribute("class")
    assert page.locator("#metrics tr").count() == 0
    page.screenshot(path=str(SHOTS / "serve-error.png"), full_page=True)
    # A good value again clears it.
    field.fill("12")
    field.press("Enter")
    settle(page)
    assert page.locator("#message").text_content() == ""


def test_the_url_reproduces_the_view_with_a_second_controller(server, browser):
    view = server + '#scenario=third-order-chain&set={"controller.k.0":3}&compare=smc'
    page = open_page(browser, view)
    settle(page)
    assert page.locator('input[type=text][data-key="controller.k.0"]').input_value() == "3"
    assert page.evaluate("ppctl.other.laws[0].name") == "smc"
    assert page.locator("#compare").input_value() == "smc"
    # k1 = 3 makes the proposed law stop: the outcome says when, the message the error there.
    outcome = page.locator("#outcome").text_content()
    assert outcome.startswith("stopped at t = "), outcome
    message = page.locator("#message").text_content()
    assert "e = " in message and "is not inside" in message, message
    # The compared law's own outcome is shown, in words the API gives, and each law that did
    # not keep its funnel is marked where it ended, in its own colour.
    law = page.evaluate("ppctl.other.laws[0]")
    assert page.locator("#compare-outcome").text_content() == f"smc: {law['describe']}"
    marks = page.evaluate("ppctl.plotted.marks")
    ends = [m["t"] for m in marks if m["dash"] == [3, 3]]
    assert page.evaluate("ppctl.answer.end_mark") in ends
    if law["outcome"] != "kept":
        assert law["end_mark"] in ends, (law, marks)
    assert page.evaluate("ppctl.answer.ts") in [m["t"] for m in marks]
    page.screenshot(path=str(SHOTS / "serve-compare.png"), full_page=True)


def test_an_address_with_a_refused_override_drops_it_and_says_so(server, browser):
    page = open_page(browser, server + '#scenario=paper-proposed&set={"controller.ts":-5,"controller.k.0":2}')
    settle(page)
    message = page.locator("#message").text_content()
    assert message.startswith("dropped from the address: controller.ts = -5"), message
    # The field shows the value the run used, and the override taken stays.
    assert page.locator('input[type=text][data-key="controller.ts"]').input_value() == "15"
    assert page.evaluate("ppctl.set") == {"controller.k.0": 2}
    assert page.locator("#outcome").text_content() != "refused"
    # A later move runs, instead of being refused for a value no field shows.
    field = page.locator('input[type=text][data-key="controller.ts"]')
    field.fill("12")
    field.press("Enter")
    settle(page)
    assert page.evaluate("ppctl.answer.scenario").count("ts = 12") >= 1
    assert page.locator("#outcome").text_content() != "refused"


def test_the_page_runs_under_its_own_content_security_policy(server, browser):
    # No bypass: the page's script, uPlot and its styles work under `default-src 'self'`.
    page = browser.new_page(viewport={"width": 1440, "height": 900})
    errors = []
    page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
    page.goto(server + "#scenario=paper-proposed")
    expect(page.locator("#status")).to_have_text("done", timeout=60_000)
    expect(page.locator("#outcome")).to_have_text("kept")
    assert page.locator("#plot-e canvas").count() == 1
    assert not [e for e in errors if "Content Security Policy" in e], errors


def test_a_page_without_the_token_is_refused_by_the_api(server, browser):
    bare = server.split("?")[0]
    page = browser.new_page(bypass_csp=True)
    page.goto(bare)
    page.wait_for_function("document.getElementById('message').textContent.includes('token')",
                           timeout=30_000)
    assert "refused" in page.locator("#status").text_content()


def test_another_controller_kind_runs_with_the_scenarios_funnel(server, browser):
    page = open_page(browser, server + "#scenario=paper-proposed")
    page.select_option("#kind", "pid")
    page.wait_for_function("ppctl.answer && ppctl.answer.scenario.includes('kind = \"pid\"')",
                           timeout=60_000)
    settle(page)
    # PID with its defaults leaves the paper's funnel from below (docs/comparison.md).
    outcome = page.locator("#outcome").text_content()
    assert outcome.startswith("left at t = "), outcome
    assert " · e = " in outcome and "against (" in outcome, outcome
    assert page.locator('input[type=text][data-key="controller.kp"]').count() == 1
    assert page.locator('input[type=text][data-key="controller.ts"]').input_value() == "15"
    page.screenshot(path=str(SHOTS / "serve-pid.png"), full_page=True)


def test_the_kinds_and_the_sliders_are_the_servers(server, browser):
    page = open_page(browser, server + "#scenario=paper-proposed")
    settle(page)
    kinds = page.evaluate("(async () => (await (await api('/api/kinds')).json()).map(k => k.name))()")
    assert "proposed" in kinds and "pid" in kinds, kinds
    options = lambda select: page.evaluate(
        f"[...document.querySelectorAll('{select} option')].map(o => o.value)")
    assert options("#kind") == kinds
    assert options("#compare") == [""] + kinds
    # A slider for each number of each key the key table marks, and for no other.
    sliders = page.evaluate("[...document.querySelectorAll('input[type=range]')].map(e => e.dataset.key)")
    marked = page.evaluate("""ppctl.rows.filter(r => r.slider).flatMap(r => Array.isArray(r.value)
        ? r.value.map((x, i) => [`${r.key}.${i}`, x]) : [[r.key, r.value]])
        .filter(([, x]) => typeof x === "number").map(([k]) => k)""")
    assert sorted(sliders) == sorted(marked), (sliders, marked)
    assert "controller.k.0" in sliders and "controller.w0" not in sliders, sliders


def test_tune_puts_the_gains_found_in_the_fields_and_draws_their_run(server, browser):
    page = open_page(browser, server + "#scenario=paper-proposed")
    settle(page)
    field = lambda key: page.locator(f'input[type=text][data-key="{key}"]')
    assert field("controller.k.0").input_value() == "5"
    page.click("#tune")
    expect(page.locator("#status")).to_have_text("tuning… (24 evaluations)")
    page.wait_for_function("ppctl.tuned !== null", timeout=60_000)
    settle(page)
    tuned = page.evaluate("ppctl.tuned")
    assert tuned["evaluations"] == 24 and tuned["feasible_found"], tuned
    # Every field of a gain searched shows the value found at four significant digits (2.967,
    # not 2.967496921053118), and the run drawn is of what the fields show: its metrics are
    # the search's best's but for that rounding.
    for key, value in tuned["values"].items():
        shown = field(key).input_value()
        digits = re.sub(r"e.*$", "", shown).replace("-", "").replace(".", "").strip("0")
        assert len(digits) <= 4, (key, shown)
        assert abs(float(shown) - value) <= 5e-4 * abs(value), (key, shown, value)
    assert any(v != 5.0 for k, v in tuned["values"].items() if k.startswith("controller.k."))
    drawn = page.evaluate("JSON.parse(ppctl.drawn)")
    assert drawn == page.evaluate("ppctl.set") and drawn.keys() == tuned["set"].keys(), drawn
    for key, value in tuned["values"].items():
        name, _, entry = key.rpartition(".")
        taken = drawn[key] if key in drawn else drawn[name][int(entry)]
        assert float(field(key).input_value()) == taken, key
    for metric in ["iae", "peak_abs_u"]:
        got = page.evaluate(f"ppctl.answer.metrics.{metric}")
        assert abs(got - tuned[metric]) <= 1e-2 * abs(tuned[metric]), (metric, got, tuned[metric])
    line = page.locator("#tuned").text_content()
    assert line.startswith(f"tuned: {tuned['feasible']} of 24 feasible; iae "), line
    assert page.locator("#outcome").text_content() == "kept"
    assert "controller.k" in page.evaluate("decodeURIComponent(location.hash)")
    page.screenshot(path=str(SHOTS / "serve-tune.png"), full_page=True)
    # A move after it runs as any move, and the line of the search greys.
    k0 = field("controller.k.0")
    k0.fill("3")
    k0.press("Enter")
    settle(page)
    assert "stale" in page.locator("#tuned").get_attribute("class")


def test_tune_with_no_feasible_design_says_so_and_leaves_the_fields(server, browser):
    # t_s = 1 s: no design of the 24 keeps peak |u| within the scenario's bound of 25.
    page = open_page(browser, server + '#scenario=paper-proposed&set={"controller.ts":1}')
    settle(page)
    runs = page.evaluate("ppctl.runs")
    page.click("#tune")
    page.wait_for_function("ppctl.tuned !== null", timeout=60_000)
    expect(page.locator("#status")).to_have_text("tuned: none feasible")
    tuned = page.evaluate("ppctl.tuned")
    assert not tuned["feasible_found"], tuned
    line = page.locator("#tuned").text_content()
    assert line.startswith("tuned: none of 24 feasible (the least violating: "), line
    assert "peak_abs_u" in line and line.endswith("the fields keep their values"), line
    assert page.evaluate("ppctl.set") == {"controller.ts": 1}
    assert page.locator('input[type=text][data-key="controller.k.0"]').input_value() == "5"
    assert page.evaluate("ppctl.runs") == runs


def test_a_plant_fmu_from_the_command_line_runs_and_its_parameters_have_sliders(
        fmu_server, browser, tmp_path):
    address, scenario = fmu_server
    # The barrier law, which keeps this plant's funnel with its defaults.
    page = open_page(browser, address + '#scenario=flexible-joint-fmu&set={"controller.kind":"blf"}')
    settle(page)
    assert page.locator("#outcome").text_content().startswith("kept")
    # f̄ is not known for an FMU: its panel says so instead of drawing an empty plot.
    expect(page.locator("#plot-f")).to_have_text("f̄: not known for a plant FMU, so not drawn.")
    plotted = page.evaluate("({t: ppctl.plotted.t, e: ppctl.plotted.e})")
    e, t = cli_column(tmp_path, ["controller.kind=blf"], "e", scenario)
    assert plotted["t"] == t
    assert plotted["e"] == e
    # The FMU's parameters are keys of the page like any other, with their sliders.
    sliders = page.evaluate("[...document.querySelectorAll('input[type=range]')].map(e => e.dataset.key)")
    assert {"plant.parameters.a", "plant.parameters.k_i", "plant.parameters.k_j"} <= set(sliders)
    slider = page.locator('input[type=range][data-key="plant.parameters.a"]')
    field = page.locator('input[type=text][data-key="plant.parameters.a"]')
    assert field.input_value() == "10"
    slider.focus()
    for _ in range(5):
        slider.press("ArrowLeft")
    settle(page)
    a = field.input_value()
    assert float(a) < 10
    plotted = page.evaluate("({t: ppctl.plotted.t, e: ppctl.plotted.e})")
    e, t = cli_column(tmp_path, ["controller.kind=blf", f"plant.parameters.a={a}"], "e", scenario)
    assert plotted["t"] == t
    assert plotted["e"] == e
    page.screenshot(path=str(SHOTS / "serve-fmu-plant.png"), full_page=True)
