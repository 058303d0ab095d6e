"""compare, study and reproduce: the tables and files of the command line."""

import json

import numpy as np
import pytest

import ppctl
from conftest import REPO, cli, read_csv

pd = pytest.importorskip("pandas")


def test_compare_returns_the_cli_comparison_table(tmp_path):
    path = str(REPO / "scenarios" / "paper-proposed.toml")
    controllers = ["proposed", "qiu", "pid"]
    done = cli("compare", path, "--controllers", ",".join(controllers), "--out",
               str(tmp_path / "cli"), "--no-plots")
    assert done.returncode == 0, done.stderr
    df = ppctl.compare(path, controllers=controllers, out=tmp_path / "py")
    assert sorted(df["controller"]) == sorted(controllers)
    assert list(df["rank"]) == sorted(df["rank"]), "best first"
    want = ppctl._read_csv(tmp_path / "cli" / "comparison.csv")
    assert list(df.columns) == list(want.columns)
    pd.testing.assert_frame_equal(df, want, check_exact=True)
    by = df.set_index("controller")
    assert by.loc["proposed", "outcome"] == "kept"
    assert by.loc["pid", "outcome"] == "left"
    assert by.loc["proposed", "rank"] < by.loc["pid", "rank"], "a law that kept ranks first"
    # the folder of a controller holds its run, the numbers of ppctl.run
    header, columns = read_csv(tmp_path / "py" / "proposed" / "trajectory.csv")
    run = ppctl.run(path)
    assert np.array_equal(run.e, columns["e"])


def test_compare_a_dict_with_a_per_controller_override(paper):
    import tomllib

    tree = tomllib.load(open(paper, "rb"))
    df = ppctl.compare(tree, controllers=["proposed", "pid"],
                       set={"simulation.duration": 3.0, "pid:controller.kp": 8.0})
    assert sorted(df["controller"]) == ["pid", "proposed"]
    assert df["outcome"].isin(["kept", "left"]).all(), "both ran to the end"


def test_compare_bad_controller_is_a_scenario_error(paper):
    with pytest.raises(ppctl.ScenarioError) as info:
        ppctl.compare(paper, controllers=["proposed", "nosuch"])
    assert "nosuch" in str(info.value)


def test_study_returns_the_cli_runs_table_and_summary(tmp_path):
    path = str(REPO / "studies" / "paper-ts-gain.toml")
    done = cli("study", path, "--out", str(tmp_path / "cli"), "--no-plots", "--threads", "2")
    assert done.returncode == 0, done.stderr
    runs, summary = ppctl.study(path, threads=2, out=tmp_path / "py")
    want = ppctl._read_csv(tmp_path / "cli" / "runs.csv")
    assert list(runs.columns) == list(want.columns)
    pd.testing.assert_frame_equal(runs, want, check_exact=True)
    assert len(runs) == 35 == summary["runs"]
    with open(tmp_path / "cli" / "summary.json") as f:
        cli_summary = json.load(f)
    cli_summary.pop("wall_seconds", None)
    summary.pop("wall_seconds", None)
    assert summary == cli_summary


def test_study_on_one_thread_equals_two(tmp_path):
    path = str(REPO / "studies" / "paper-ts-gain.toml")
    one, _ = ppctl.study(path, threads=1, set={"simulation.duration": 5.0})
    two, _ = ppctl.study(path, threads=2, set=["simulation.duration=5.0"])
    assert len(one) == 35
    pd.testing.assert_frame_equal(one, two, check_exact=True)


def test_study_bad_input(tmp_path):
    path = str(REPO / "studies" / "paper-ts-gain.toml")
    with pytest.raises(ppctl.ScenarioError):
        ppctl.study(path, set={"study.runs": -3})
    with pytest.raises(ppctl.ScenarioError) as info:
        ppctl.study(path, threads=0)
    assert info.value.key == "threads"
    with pytest.raises(ppctl.ScenarioError):
        ppctl.study(tmp_path / "missing.toml")


def test_reproduce_writes_what_the_cli_writes(tmp_path):
    text = ppctl.reproduce(tmp_path)
    for f in ["qiu/trajectory.csv", "qiu/metrics.json", "proposed/trajectory.csv",
              "proposed/metrics.json", "proposed-ts3/trajectory.csv", "summary.md",
              "fig1.png", "fig4.png", "fig9.png", "fig9.svg"]:
        assert (tmp_path / f).stat().st_size > 0, f
    assert text == (tmp_path / "summary.md").read_text()
    header, columns = read_csv(tmp_path / "proposed" / "trajectory.csv")
    run = ppctl.run(str(REPO / "scenarios" / "paper-proposed.toml"))
    assert run.columns == header
    assert all(np.array_equal(run[c], columns[c]) for c in header)


def test_study_without_out_writes_nothing_and_equals_the_cli_files(tmp_path, monkeypatch):
    path = str(REPO / "studies" / "paper-ts-gain.toml")
    done = cli("study", path, "--out", str(tmp_path / "cli"), "--no-plots", "--threads", "2")
    assert done.returncode == 0, done.stderr
    # Nothing is written: not into the working folder, not into a temporary one.
    work = tmp_path / "work"
    work.mkdir()
    monkeypatch.chdir(work)
    monkeypatch.setenv("TMPDIR", str(work))
    runs, summary = ppctl.study(path, threads=2)
    assert list(work.iterdir()) == []
    want = ppctl._read_csv(tmp_path / "cli" / "runs.csv")
    pd.testing.assert_frame_equal(runs, want, check_exact=True)
    with open(tmp_path / "cli" / "summary.json") as f:
        cli_summary = json.load(f)
    cli_summary.pop("wall_seconds", None)
    summary.pop("wall_seconds", None)
    assert summary == cli_summary


def test_compare_without_out_writes_nothing_and_equals_the_cli_table(tmp_path, monkeypatch):
    paper = str(REPO / "scenarios" / "paper-proposed.toml")
    done = cli("compare", paper, "--controllers", "proposed,pid", "--out", str(tmp_path / "cli"),
               "--no-plots", "--set", "simulation.duration=3")
    assert done.returncode == 0, done.stderr
    work = tmp_path / "work"
    work.mkdir()
    monkeypatch.chdir(work)
    monkeypatch.setenv("TMPDIR", str(work))
    table = ppctl.compare(paper, controllers=["proposed", "pid"], set={"simulation.duration": 3})
    assert list(work.iterdir()) == []
    want = ppctl._read_csv(tmp_path / "cli" / "comparison.csv")
    pd.testing.assert_frame_equal(table, want, check_exact=True)


def _falsify_file(tmp_path):
    """A falsification of the paper's case over its sampling rate, 30–60 Hz (which holds a
    violation: docs/tuning.md)."""
    path = tmp_path / "falsify.toml"
    scenario = (REPO / "scenarios" / "paper-proposed.toml").as_posix()
    path.write_text(
        f'scenario = "{scenario}"\n[falsify]\nseed = 1\nbudget = 8\n'
        '[falsify.vary]\n"sampled.rate" = { min = 30.0, max = 60.0 }\n'
    )
    return path


def test_tune_returns_the_cli_evaluations_and_summary(tmp_path, monkeypatch):
    path = REPO / "tuning" / "third-order-gains.toml"
    args = ("--budget", "6", "--set", "simulation.duration=2", "--no-plots", "--threads", "2")
    done = cli("tune", str(path), "--out", str(tmp_path / "cli"), *args)
    assert done.returncode == 0, done.stderr
    want = ppctl._read_csv(tmp_path / "cli" / "evaluations.csv")
    with open(tmp_path / "cli" / "summary.json") as f:
        want_summary = json.load(f)
    # From the library, writing nothing.
    work = tmp_path / "work"
    work.mkdir()
    monkeypatch.chdir(work)
    monkeypatch.setenv("TMPDIR", str(work))
    evaluations, summary = ppctl.tune(path, budget=6, threads=2,
                                      set={"simulation.duration": 2.0})
    assert list(work.iterdir()) == []
    pd.testing.assert_frame_equal(evaluations, want, check_exact=True)
    assert summary == want_summary
    assert len(evaluations) == 6 == summary["evaluations"]
    # And into a folder, as the command writes it.
    evaluations, summary = ppctl.tune(path, budget=6, threads=1, out=tmp_path / "py",
                                      set=["simulation.duration=2"])
    pd.testing.assert_frame_equal(evaluations, want, check_exact=True)
    assert (tmp_path / "py" / "best.toml").is_file()


def test_falsify_returns_a_violation_as_a_result_not_an_exception(tmp_path):
    path = _falsify_file(tmp_path)
    evaluations, summary = ppctl.falsify(path)
    assert summary["outcome"] == "stopped"
    assert summary["objective"] <= 0.0
    assert 30.0 <= summary["values"]["sampled.rate"] <= 60.0
    assert (evaluations["outcome"] == "stopped").any()
    evaluations, summary = ppctl.falsify(path, out=tmp_path / "out")
    assert summary["outcome"] == "stopped"
    assert (tmp_path / "out" / "worst.toml").is_file()


def test_tune_and_falsify_bad_input(tmp_path):
    path = _falsify_file(tmp_path)
    with pytest.raises(ppctl.ScenarioError) as info:
        ppctl.falsify(path, budget=0)
    assert info.value.key == "budget"
    path.write_text(path.read_text().replace("sampled.rate", "sampled.rat"))
    with pytest.raises(ppctl.ScenarioError) as info:
        ppctl.falsify(path)
    assert "sampled.rat" in str(info.value)
    with pytest.raises(ppctl.ScenarioError):
        ppctl.tune(tmp_path / "missing.toml")
    # A negative count is refused by name, not an OverflowError.
    with pytest.raises(ppctl.ScenarioError) as info:
        ppctl.tune(path, budget=-3)
    assert info.value.key == "budget" and "-3" in str(info.value)


def test_a_scenario_is_tuned_as_it_stands(tmp_path):
    path = REPO / "benchmarks" / "flexible-joint.toml"
    evaluations, summary = ppctl.tune(path, budget=60, threads=2, out=tmp_path / "fj", seed=1)
    # The command line's search, seed for seed; another seed, another search.
    again, _ = ppctl.tune(path, budget=12, threads=1, seed=2)
    cli_out = tmp_path / "cli"
    done = cli("tune", str(path), "--budget", "12", "--seed", "2", "--threads", "1",
               "--no-plots", "--out", str(cli_out))
    assert done.returncode == 0, done.stderr
    pd.testing.assert_frame_equal(again, ppctl._read_csv(cli_out / "evaluations.csv"),
                                  check_exact=True)
    other, _ = ppctl.tune(path, budget=12, threads=1, seed=3)
    assert not other.equals(again)
    assert summary["feasible_found"], summary
    assert "controller.observer.c1" in summary["values"]
    assert summary["metrics"]["peak_abs_u"] < 2000
    assert (tmp_path / "fj" / "best.toml").is_file()


def test_another_kind_runs_with_its_table_replaced():
    paper = REPO / "scenarios" / "paper-proposed.toml"
    run = ppctl.run(paper, set={"controller": {"kind": "pid", "ts": 15.0}})
    assert run.outcome in ("left", "kept")
    with pytest.raises(ppctl.ScenarioError) as info:
        ppctl.run(paper, set={"controller.kind": "pid"})
    assert "is not used" in str(info.value)


def test_compare_with_tune_equals_the_cli(tmp_path):
    path = str(REPO / "scenarios" / "third-order-chain.toml")
    # 16 evaluations: the first is each law's own values, which a smaller budget need not beat.
    args = ("--controllers", "proposed,smc", "--set", "simulation.duration=2", "--tune", "16")
    done = cli("compare", path, *args, "--out", str(tmp_path / "cli"), "--no-plots")
    assert done.returncode == 0, done.stderr
    want = ppctl._read_csv(tmp_path / "cli" / "comparison.csv")
    got = ppctl.compare(path, controllers=["proposed", "smc"],
                        set={"simulation.duration": 2.0}, tune=16)
    pd.testing.assert_frame_equal(got, want, check_exact=True)
    untuned = ppctl.compare(path, controllers=["proposed", "smc"],
                            set={"simulation.duration": 2.0})
    assert not untuned.equals(got), "the tuned laws differ from the defaults"
    with pytest.raises(ppctl.ScenarioError) as info:
        ppctl.compare(path, tune=0)
    assert info.value.key == "budget"


def test_plots_draws_the_command_lines_figures(tmp_path, paper):
    # The package builds the command line's library without its server: the figures are there.
    ppctl.compare(paper, controllers=["proposed", "pid"], set={"simulation.duration": 2.0},
                  out=tmp_path, plots=True)
    for name in ["comparison-error.png", "comparison-metrics.svg", "proposed/overview.png"]:
        assert (tmp_path / name).stat().st_size > 0, name
