"""The exported FMU in a client the project did not write: FMPy (PyPI) validates it and closes
the loop around it with the plant integrated here, in Python, at 1 kHz. The result must equal
``ppctl run --set sampled.rate=1000`` to 1e-9.

The plant is ``scenarios/third-order-chain.toml`` written out by hand: x1' = x2, x2' = x3,
x3' = f + u + d with its f, d and dead-zone, integrated by RK4 at dt = 1e-4 with u held over
each 1 ms period, as ppctl's sampled-data mode does.

Run: ``python -m pytest crates/ppctl-fmu/tests`` after ``cargo build --release -p ppctl -p
ppctl-fmu`` (``PPCTL_BIN`` names another ppctl).
"""

import csv
import math
import os
import pathlib
import subprocess
import threading

import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
from fmpy.fmi3 import FMU3Slave
from fmpy.validation import validate_fmu

REPO = pathlib.Path(__file__).resolve().parents[3]
BIN = os.environ.get("PPCTL_BIN", str(REPO / "target" / "release" / "ppctl"))
SCENARIO = REPO / "scenarios" / "third-order-chain.toml"
RATE = 1000.0
DURATION = 3.0


def ppctl(*args):
    done = subprocess.run([BIN, *args], capture_output=True, text=True)
    return done


@pytest.fixture(scope="module")
def fmu(tmp_path_factory):
    path = tmp_path_factory.mktemp("fmu") / "controller.fmu"
    done = ppctl("export", "fmu", str(SCENARIO), "--out", str(path))
    assert done.returncode == 0, done.stderr
    return path


@pytest.fixture(scope="module")
def fmu3(tmp_path_factory):
    path = tmp_path_factory.mktemp("fmu3") / "controller3.fmu"
    done = ppctl("export", "fmu", str(SCENARIO), "--fmi", "3", "--out", str(path))
    assert done.returncode == 0, done.stderr
    return path


def deadzone(mu, m=2.0, right=0.5, left=0.3):
    if mu >= right:
        return m * mu - m * right
    if mu <= -left:
        return m * mu + m * left
    return 0.0


def rhs(t, x, u):
    f = -math.sin(x[0]) - 2 * x[1] - 1.5 * x[2] + 0.3 * x[0] * x[1]
    d = 0.5 * math.sin(2 * t) + 0.2 * math.cos(x[1])
    return [x[1], x[2], f + u + d]


def rk4(t, x, u, h):
    k1 = rhs(t, x, u)
    k2 = rhs(t + h / 2, [a + h / 2 * b for a, b in zip(x, k1)], u)
    k3 = rhs(t + h / 2, [a + h / 2 * b for a, b in zip(x, k2)], u)
    k4 = rhs(t + h, [a + h * b for a, b in zip(x, k3)], u)
    return [a + h / 6 * (p + 2 * q + 2 * r + s) for a, p, q, r, s in zip(x, k1, k2, k3, k4)]


class Loop:
    """One FMU instance with the plant around it, one period at a time."""

    def __init__(self, path, name, parameters=None):
        md = read_model_description(str(path))
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(str(path)),
                             modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
        self.fmu.instantiate()
        self.fmu.setupExperiment(startTime=0.0)
        for key, value in (parameters or {}).items():
            self.fmu.setReal([self.vr[key]], [value])
        self.fmu.enterInitializationMode()
        self.x = [0.4, 0.0, 0.0]
        self.inputs = [self.vr["x1"], self.vr["x2"], self.vr["x3"]]
        self.fmu.setReal(self.inputs, self.x)
        self.fmu.exitInitializationMode()
        self.k = 0
        self.rows = []

    def period(self):
        ts = 1.0 / RATE
        t = self.k * ts
        self.fmu.setReal(self.inputs, self.x)
        mu, e = self.fmu.getReal([self.vr["mu"], self.vr["e"]])
        if self.k % 10 == 0:
            self.rows.append((t, self.x[0], mu, e))
        self.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=ts)
        u = deadzone(mu)
        h = ts / 10
        for j in range(10):
            self.x = rk4(t + j * h, self.x, u, h)
        self.k += 1

    def run(self):
        for _ in range(int(round(DURATION * RATE)) + 1):
            self.period()
        self.fmu.terminate()
        self.fmu.freeInstance()
        return self.rows


def reference(tmp_path, *sets):
    out = tmp_path / "run"
    args = ["run", str(SCENARIO), "--set", f"sampled.rate={RATE}",
            "--set", f"simulation.duration={DURATION}", "--out", str(out), "--no-plots"]
    for s in sets:
        args += ["--set", s]
    done = ppctl(*args)
    assert done.returncode == 0, done.stderr
    with open(out / "trajectory.csv", newline="") as f:
        return [(float(r["t"]), float(r["x1"]), float(r["mu"]), float(r["e"]))
                for r in csv.DictReader(f)]


def assert_same(rows, want):
    assert len(rows) >= len(want)
    worst = 0.0
    for got, ref in zip(rows, want):
        assert abs(got[0] - ref[0]) < 1e-12
        worst = max(worst, *(abs(a - b) for a, b in zip(got[1:], ref[1:])))
    assert worst <= 1e-9, f"largest difference {worst:.3e}"
    return worst


def test_fmpy_validates_the_fmu(fmu):
    assert validate_fmu(str(fmu)) == []
    md = read_model_description(str(fmu))
    names = [v.name for v in md.modelVariables]
    assert names[:3] == ["x1", "x2", "x3"]
    for n in ["mu", "e", "lower", "upper", "yd", "fhat", "controller.ts", "controller.k[1]"]:
        assert n in names, n


def test_a_loop_closed_around_the_fmu_equals_ppctl_run_at_that_rate(fmu, tmp_path):
    worst = assert_same(Loop(fmu, "alone").run(), reference(tmp_path))
    print(f"largest difference against ppctl run: {worst:.3e}")


def test_a_parameter_changes_the_run_as_the_same_set_does(fmu, tmp_path):
    rows = Loop(fmu, "k3", {"controller.k[1]": 3.0}).run()
    assert_same(rows, reference(tmp_path, "controller.k.0=3.0"))


def test_a_bad_parameter_is_an_error_with_the_key_in_the_log(fmu, capsys):
    md = read_model_description(str(fmu))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    slave = FMU2Slave(guid=md.guid, unzipDirectory=extract(str(fmu)),
                      modelIdentifier=md.coSimulation.modelIdentifier, instanceName="bad")
    slave.instantiate(loggingOn=True)
    slave.setupExperiment(startTime=0.0)
    slave.setReal([vr["controller.ts"]], [-1.0])
    slave.enterInitializationMode()
    with pytest.raises(Exception) as info:
        slave.exitInitializationMode()
    logged = capsys.readouterr().out + str(info.value)
    assert "controller.ts" in logged, logged
    slave.freeInstance()


def test_two_instances_in_parallel_give_the_results_of_each_alone(fmu):
    alone = [Loop(fmu, "a").run(), Loop(fmu, "b", {"controller.k[1]": 3.0}).run()]
    loops = [Loop(fmu, "p"), Loop(fmu, "q", {"controller.k[1]": 3.0})]
    threads = [threading.Thread(target=loop.run) for loop in loops]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert [loop.rows for loop in loops] == alone


class Loop3(Loop):
    """The same loop through the FMI 3.0 interface."""

    def __init__(self, path, name):
        md = read_model_description(str(path))
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.fmu = FMU3Slave(guid=md.guid, unzipDirectory=extract(str(path)),
                             modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
        self.fmu.instantiate()
        self.fmu.enterInitializationMode(startTime=0.0)
        self.x = [0.4, 0.0, 0.0]
        self.inputs = [self.vr["x1"], self.vr["x2"], self.vr["x3"]]
        self.fmu.setFloat64(self.inputs, self.x)
        self.fmu.exitInitializationMode()
        self.fmu.setReal = self.fmu.setFloat64
        self.fmu.getReal = self.fmu.getFloat64
        self.k = 0
        self.rows = []


def test_the_fmi_3_fmu_validates_and_gives_the_same_loop(fmu3, tmp_path):
    assert validate_fmu(str(fmu3)) == []
    md = read_model_description(str(fmu3))
    assert md.fmiVersion == "3.0"
    worst = assert_same(Loop3(fmu3, "three").run(), reference(tmp_path))
    print(f"FMI 3.0: largest difference against ppctl run: {worst:.3e}")
