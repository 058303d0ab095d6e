"""ppctl.run: the same numbers as `ppctl run`, overrides, the shapes and types of a Run."""

import tomllib

import numpy as np
import pytest

import ppctl
from conftest import REPO, cli, read_csv, read_json

CASES = [
    ("paper-proposed.toml", []),
    ("third-order-sampled.toml", []),
    ("paper-proposed.toml", ["controller.ts=3", "simulation.integrator=dopri5"]),
]


@pytest.mark.parametrize("name,sets", CASES, ids=["paper", "sampled", "ts3-dopri5"])
def test_run_equals_the_cli_trajectory_to_the_last_digit(tmp_path, name, sets):
    path = str(REPO / "scenarios" / name)
    args = ["run", path, "--out", str(tmp_path), "--no-plots"]
    for s in sets:
        args += ["--set", s]
    done = cli(*args)
    assert done.returncode == 0, done.stderr
    header, columns = read_csv(tmp_path / "trajectory.csv")
    run = ppctl.run(path, set=sets)
    assert run.columns == header
    for name_ in header:
        assert np.array_equal(run[name_], columns[name_]), name_
    report = read_json(tmp_path / "metrics.json")
    assert run.outcome == report["outcome"] == "kept"
    assert run.metrics == {k: report[k] for k in ppctl.METRICS + ("partial",)}
    assert run.provenance == report["provenance"]
    assert run.steps == report["steps"]
    assert run.ts == report["ts"]
    assert list(run.final_band) == report["final_band"]
    assert run.scenario == report["parameters"]


def test_a_run_that_leaves_the_funnel_equals_the_cli_and_is_an_outcome(tmp_path, paper):
    sets = ["controller.k=[0.1, 0.1]", "actuator.slope=0.2"]
    args = ["run", paper, "--out", str(tmp_path), "--no-plots"]
    for s in sets:
        args += ["--set", s]
    done = cli(*args)
    assert done.returncode == 1, done.stderr
    header, columns = read_csv(tmp_path / "trajectory.csv")
    report = read_json(tmp_path / "metrics.json")
    run = ppctl.run(paper, set=sets)
    assert run.outcome == report["outcome"] == "stopped"
    assert run.funnel_left_at == report["funnel_left_at"]
    assert run.reason == report["reason"]
    assert "funnel violated" in run.reason
    assert run.funnel_left_at is not None and run.funnel_left_at < 30.0
    assert not run.complete
    for name in header:
        assert np.array_equal(run[name], columns[name]), name


def test_set_as_dict_list_and_string_agree(paper):
    a = ppctl.run(paper, set={"controller.ts": 3, "controller.k.1": 4.0})
    b = ppctl.run(paper, set=["controller.ts=3", "controller.k.1=4.0"])
    assert a.scenario["controller"]["ts"] == 3.0
    assert a.scenario["controller"]["k"] == [5.0, 4.0]
    assert a.ts == 3.0
    assert a.columns == b.columns
    for c in a.columns:
        assert np.array_equal(a[c], b[c])
    c = ppctl.run(paper, set="controller.ts=3")
    assert c.ts == 3.0


def test_an_override_changes_the_run(paper):
    base = ppctl.run(paper)
    ts3 = ppctl.run(paper, set={"controller.ts": 3})
    assert base.ts == 15.0 and ts3.ts == 3.0
    # The funnel reaches its final band by t_s: at t = 5 only the t_s = 3 one has.
    k = int(np.searchsorted(base.t, 5.0))
    assert ts3.upper[k] == pytest.approx(0.05)
    assert base.upper[k] > 0.5


def test_none_in_set_restores_the_default(paper):
    run = ppctl.run(paper, set={"controller.w0": None})
    default = ppctl.check(paper, set={"controller.w0": None})
    assert run.scenario == default
    assert "w0" in run.scenario["controller"]


def test_integrator_is_the_shorthand_of_its_key(paper):
    a = ppctl.run(paper, integrator="dopri5")
    b = ppctl.run(paper, set={"simulation.integrator": "dopri5"})
    assert a.scenario["simulation"]["integrator"] == "dopri5"
    assert np.array_equal(a.e, b.e)
    # applied after `set`
    c = ppctl.run(paper, set={"simulation.integrator": "euler"}, integrator="dopri5")
    assert c.scenario["simulation"]["integrator"] == "dopri5"


def test_a_dict_and_toml_text_run_as_the_file(paper):
    text = open(paper).read()
    tree = tomllib.loads(text)
    by_path = ppctl.run(paper, set={"simulation.duration": 5.0})
    by_text = ppctl.run(text, set={"simulation.duration": 5.0})
    by_dict = ppctl.run(tree, set={"simulation.duration": 5.0})
    for r in (by_text, by_dict):
        assert r.columns == by_path.columns
        for c in r.columns:
            assert np.array_equal(r[c], by_path[c]), c
        assert r.scenario == by_path.scenario
    assert by_text.origin == "<string>" and by_dict.origin == "<dict>"


def test_dtypes_and_shapes(paper):
    run = ppctl.run(paper, set={"simulation.duration": 2.0})
    n = len(run)
    assert n == 201
    for c in run.columns:
        a = run[c]
        assert a.dtype == np.float64 and a.shape == (n,), c
        assert not a.flags.writeable
    assert run.x.shape == (n, 2) and run.x.dtype == np.float64
    assert np.array_equal(run.x[:, 0], run["x1"]) and np.array_equal(run.x[:, 1], run["x2"])
    for attr in ["t", "yd", "e", "lower", "upper", "mu", "u", "fbar", "fhat"]:
        assert np.array_equal(getattr(run, attr), run[attr]), attr
    assert np.array_equal(run.e, run["x1"] - run["yd"])
    assert list(run.metrics) == list(ppctl.METRICS) + ["partial"]
    numbers = {k: v for k, v in run.metrics.items() if k != "partial"}
    assert all(v is None or isinstance(v, float) for v in numbers.values())
    assert run.metrics["partial"] is False
    assert run.n == 2 and "sigma" in run and "nope" not in run
    with pytest.raises(KeyError, match="no column 'nope'"):
        run["nope"]


def test_a_law_without_an_observer_has_no_fhat(paper):
    tree = tomllib.load(open(paper, "rb"))
    tree["controller"] = {"kind": "pid", "ts": 15.0, "funnel": tree["controller"]["funnel"]}
    run = ppctl.run(tree, set={"simulation.duration": 3.0})
    assert run.fhat is None and "fhat" not in run.columns
    assert run.metrics["disturbance_rms_error"] is None
    assert run.outcome == "left", "PID runs on outside the funnel"


def test_a_third_order_run_has_three_states():
    run = ppctl.run(str(REPO / "scenarios" / "third-order-chain.toml"))
    assert run.x.shape == (len(run), 3)
    assert run.columns[:4] == ["t", "x1", "x2", "x3"]


def test_to_pandas_and_to_polars(paper):
    pd = pytest.importorskip("pandas")
    run = ppctl.run(paper, set={"simulation.duration": 1.0})
    df = run.to_pandas()
    assert isinstance(df, pd.DataFrame)
    assert list(df.columns) == run.columns and len(df) == len(run)
    assert np.array_equal(df["e"].to_numpy(), run.e)
    pl = pytest.importorskip("polars")
    frame = run.to_polars()
    assert frame.columns == run.columns
    assert np.array_equal(frame["u"].to_numpy(), run.u)


def test_plot_draws_e_in_its_funnel_and_u(tmp_path, paper):
    pytest.importorskip("matplotlib")
    run = ppctl.run(paper, set={"simulation.duration": 2.0})
    fig = run.plot(tmp_path / "run.png")
    assert (tmp_path / "run.png").stat().st_size > 1000
    assert len(fig.axes) == 2


def test_check_and_to_toml(paper):
    tree = ppctl.check(paper, set={"controller.ts": 3})
    assert tree["controller"]["ts"] == 3.0
    assert tree["simulation"]["integrator"] == "rk4"
    text = ppctl.to_toml(paper)
    assert tomllib.loads(text) == ppctl.check(paper)


def test_a_scenario_warning_is_a_python_warning():
    # tau = 50 at 200 Hz: tau·Ts = 0.25 > 0.2, as `ppctl check` warns.
    path = str(REPO / "scenarios" / "third-order-sampled.toml")
    with pytest.warns(UserWarning, match="forward-Euler discretisation is marginal"):
        ppctl.check(path, set=["sampled.rate=200"])
