"""A plant FMU from Python: `ppctl.run` on a scenario with
`[plant] kind = "fmu"` give the command line's numbers; a pythonfmu co-simulation FMU runs in
the Python process without the preload the command line needs (libpython is there already).

The FMUs are the test plants of crates/ppctl-fmu/tests/plants (its build scripts; FMPy's FMI
headers for the C one, pythonfmu for the other).
"""

import importlib.util
import pathlib

import numpy as np
import pytest

import ppctl
from conftest import REPO, cli, read_csv

PLANTS = REPO / "crates" / "ppctl-fmu" / "tests" / "plants"


def _load(name):
    spec = importlib.util.spec_from_file_location(f"ppctl_plants_{name}", PLANTS / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def scenario(tmp_path, fmu, sampled=False):
    """duffing.toml's loop with the FMU as its plant (the FMU has delta, alpha, beta)."""
    lines = (PLANTS / "duffing.toml").read_text().splitlines(keepends=True)
    text = "".join(line for line in lines if not line.startswith(("delta", "alpha", "beta")))
    start, end = text.index("\n[plant]\n") + 1, text.index("\n[reference]\n") + 1
    plant = (
        f'[plant]\nkind = "fmu"\npath = "{fmu}"\ninput = "u"\ndisturbance_input = "d"\n'
        'states = ["x1", "x2"]\ninitial_state = [1.0, 0.0]\n\n'
    )
    text = text[:start] + plant + text[end:] + ("\n[sampled]\nrate = 1000.0\n" if sampled else "")
    path = tmp_path / "fmu.toml"
    path.write_text(text.replace("duration = 20.0", "duration = 3.0"))
    return path


@pytest.fixture(scope="module")
def model_exchange(tmp_path_factory):
    pytest.importorskip("fmpy")
    return _load("build_me").build(tmp_path_factory.mktemp("me"), "2")


def test_run_of_an_fmu_plant_equals_the_command_line(tmp_path, model_exchange):
    path = scenario(tmp_path, model_exchange)
    done = cli("run", str(path), "--out", str(tmp_path / "out"), "--no-plots")
    assert done.returncode == 0, done.stderr
    header, columns = read_csv(tmp_path / "out" / "trajectory.csv")
    run = ppctl.run(str(path))
    assert run.columns == header
    assert "f" not in header and "fbar" not in header
    for name in header:
        assert np.array_equal(run[name], columns[name]), name
    assert run.outcome == "kept"
    # A parameter of the FMU is a key: set from Python as from the command line.
    moved = ppctl.run(str(path), set=["plant.parameters.delta=1.0"])
    assert not np.array_equal(moved["x1"], run["x1"])


def test_a_pythonfmu_plant_runs_in_the_python_process(tmp_path):
    pytest.importorskip("pythonfmu")
    fmu = _load("build").build(tmp_path / "fmus", ["Duffing"])["Duffing"]
    run = ppctl.run(str(scenario(tmp_path, fmu, sampled=True)))
    assert run.outcome == "kept", run.outcome
    assert len(run["x1"]) > 2


def test_a_relative_fmu_path_starts_at_the_scenario_file(tmp_path, model_exchange):
    (tmp_path / "models").mkdir()
    (tmp_path / "models" / "plant.fmu").write_bytes(pathlib.Path(model_exchange).read_bytes())
    path = scenario(tmp_path, "models/plant.fmu")
    assert ppctl.run(str(path)).outcome == "kept"
