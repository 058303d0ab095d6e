"""`ppctl run` with each test plant FMU as `[plant] kind = "fmu"` equals the same run with its
expression twin (duffing.toml, flexible_joint.toml):

- co-simulation (pythonfmu's Duffing and FlexibleJoint, FMI 2.0, and pythonfmu3's Duffing3,
  FMI 3.0; RK4 at h = 1e-4 inside each 1 ms doStep) against the twin in the sampled loop at
  1 kHz with RK4 at dt = 1e-4, to 1e-6;
- model exchange (DuffingME2 and DuffingME3, FMI 2.0 and 3.0, from C) against the twin with the
  same integrator, RK4 and Dormand-Prince, to 1e-9.

The disturbance is set to 0: a co-simulation FMU holds d over each step where an expression
is evaluated at every stage. The pythonfmu binaries need libpython loaded into ppctl first
(PPCTL_FMU_PRELOAD) and the interpreter's home (PYTHONHOME): docs/fmu.md.
"""

import csv
import os
import pathlib
import subprocess
import sys
import sysconfig

import pytest

HERE = pathlib.Path(__file__).resolve().parent
REPO = HERE.parents[3]
BIN = os.environ.get("PPCTL_BIN", str(REPO / "target" / "release" / "ppctl"))


def python_environment():
    """What a Rust host needs to run a pythonfmu binary: libpython and its home."""
    lib = pathlib.Path(sysconfig.get_config_var("LIBDIR")) / sysconfig.get_config_var("LDLIBRARY")
    env = dict(os.environ)
    env["PPCTL_FMU_PRELOAD"] = str(lib)
    env["PYTHONHOME"] = sys.base_prefix
    return env


def run(args, out, env=None):
    proc = subprocess.run([BIN, "run", *args, "--out", str(out)], capture_output=True, text=True, env=env)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    with open(out / "trajectory.csv") as f:
        rows = list(csv.DictReader(f))
    return rows


def max_diff(a, b, column):
    assert len(a) == len(b)
    return max(abs(float(p[column]) - float(q[column])) for p, q in zip(a, b))


# The twin's [parameters] that are the FMU's own (the FMU's starts are the twin's values).
PLANT_PARAMETERS = ("delta", "alpha", "beta", "a ", "k_i", "k_j")


def fmu_scenario(tmp_path, twin, fmu, states, extra=""):
    """The twin's file with its plant replaced by the FMU, and the parameters of its f dropped:
    the FMU has them, at the same values."""
    lines = (HERE / twin).read_text().splitlines(keepends=True)
    text = "".join(line for line in lines if not line.startswith(PLANT_PARAMETERS))
    start = text.index("\n[plant]\n") + 1
    end = text.index("\n[reference]\n") + 1
    plant = (
        f'[plant]\nkind = "fmu"\npath = "{fmu}"\ninput = "u"\ndisturbance_input = "d"\n'
        f"states = {states}\n{extra}\n"
    )
    path = tmp_path / "fmu.toml"
    path.write_text(text[:start] + plant + text[end:])
    return path


CO_SIMULATION = [
    ("Duffing", "duffing.toml", '["x1", "x2"]', "initial_state = [1.0, 0.0]", "parameters.gamma=0"),
    ("Duffing3", "duffing.toml", '["x1", "x2"]', "initial_state = [1.0, 0.0]", "parameters.gamma=0"),
    ("FlexibleJoint", "flexible_joint.toml", '["x1", "x2", "x3", "x4"]', "initial_state = [0.4, 0.0, 0.0, 0.0]", "parameters.amp=0"),
]


@pytest.mark.parametrize("name, twin, states, initial, quiet", CO_SIMULATION)
def test_a_co_simulation_fmu_equals_its_twin_in_the_sampled_loop(plant_fmus, tmp_path, name, twin, states, initial, quiet):
    if name not in plant_fmus:
        package = "pythonfmu3" if name == "Duffing3" else "pythonfmu"
        pytest.skip(f"{name} needs {package} (pip install {package})")
    sets = ["--set", "sampled.rate=1000", "--set", "simulation.duration=5", "--set", quiet]
    scenario = fmu_scenario(tmp_path, twin, plant_fmus[name], states, initial)
    a = run([str(scenario), *sets], tmp_path / "fmu", env=python_environment())
    b = run([str(HERE / twin), *sets], tmp_path / "twin")
    assert "f" not in a[0] and "fbar" not in a[0]
    for column in ["x1", "x2", "mu", "u", "e"]:
        assert max_diff(a, b, column) < 1e-6, column


@pytest.mark.parametrize("name", ["DuffingME2", "DuffingME3"])
@pytest.mark.parametrize("integrator", [[], ["--set", "simulation.integrator=dopri5", "--set", "simulation.rtol=1e-9", "--set", "simulation.atol=1e-11"]])
def test_a_model_exchange_fmu_equals_its_twin_with_the_same_integrator(plant_fmus, tmp_path, integrator, name):
    # The twin's f as the C computes it (x1*x1*x1): a last bit of difference would move
    # Dormand-Prince onto other steps.
    sets = ["--set", "simulation.duration=5", "--set", "parameters.gamma=0", *integrator]
    scenario = fmu_scenario(tmp_path, "duffing.toml", plant_fmus[name], '["x1", "x2"]', "initial_state = [1.0, 0.0]")
    a = run([str(scenario), *sets], tmp_path / "fmu")
    b = run([str(HERE / "duffing.toml"), *sets, "--set", "plant.f=-delta*x2 - alpha*x1 - beta*x1*x1*x1"], tmp_path / "twin")
    for column in ["x1", "x2", "mu", "u", "e"]:
        assert max_diff(a, b, column) < 1e-9, column
