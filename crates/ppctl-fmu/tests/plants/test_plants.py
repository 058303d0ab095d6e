"""The test plant FMUs are what they say: FMPy validates each, and each equals an independent
RK4 in numpy of the same equations.

- co-simulation (pythonfmu, and pythonfmu3 for FMI 3.0): driven by FMPy one communication step
  of 1 ms at a time, u and d held, against numpy's RK4 at h = 1e-4 with the same hold, to 1e-12;
  through ``fmpy.simulate_fmu`` with an input signal, to 1e-12 too.
- model exchange (C): the FMU's derivatives integrated here by RK4 against numpy's, to 1e-12;
  through ``fmpy.simulate_fmu`` (CVode) with a constant input signal, to 1e-7.
- a pythonfmu binary runs in a host with no Python in it (host/cs_host.c) once libpython is
  loaded first with RTLD_GLOBAL and PYTHONHOME names that libpython's prefix.

Run: ``python -m pytest crates/ppctl-fmu/tests/plants`` (pythonfmu, fmpy, numpy and cc needed).
"""

import ctypes
import os
import pathlib
import shutil
import subprocess
import sys
import sysconfig
import zipfile

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi2 import FMU2Model, FMU2Slave
from fmpy.fmi3 import FMU3Model, FMU3Slave
from fmpy.validation import validate_fmu

HERE = pathlib.Path(__file__).resolve().parent
ALL = ["Duffing", "FlexibleJoint", "Duffing3", "DuffingME2", "DuffingME3"]
DUFFING = {"delta": 0.3, "alpha": -1.0, "beta": 1.0}
JOINT = {"a": 10.0, "k_i": 100.0, "k_j": 100.0}


def duffing(x, u, d, p):
    return np.array([x[1], -p["delta"] * x[1] - p["alpha"] * x[0] - p["beta"] * x[0] ** 3 + u + d])


def flexible_joint(x, u, d, p):
    s = np.sin(x[0])
    f = p["a"] * s * x[1] ** 2 - p["a"] * np.cos(x[0]) * x[2] - (p["k_j"] + p["k_i"]) * x[2] - p["k_j"] * p["a"] * s
    return np.array([x[1], x[2], x[3], f + u + d])


def rk4_held(rhs, x, u, d, p, step, h):
    """x after `step`, u and d held, by RK4 at the largest h' <= h that divides `step`."""
    n = max(1, round(step / h))
    h = step / n
    for _ in range(n):
        k1 = rhs(x, u, d, p)
        k2 = rhs(x + h / 2 * k1, u, d, p)
        k3 = rhs(x + h / 2 * k2, u, d, p)
        k4 = rhs(x + h * k3, u, d, p)
        x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return x


def inputs(t):
    return 0.5 * np.sin(t), 0.3 * np.cos(1.2 * t)


def reference(rhs, x0, p, step, n, h=1e-4):
    xs = [np.array(x0, dtype=float)]
    for k in range(n):
        u, d = inputs(k * step)
        xs.append(rk4_held(rhs, xs[-1], u, d, p, step, h))
    return np.array(xs)


def vrs(path):
    return {v.name: v.valueReference for v in read_model_description(str(path)).modelVariables}


@pytest.mark.parametrize("plant_fmu", ALL, indirect=True)
def test_fmpy_validates(plant_fmu):
    assert validate_fmu(str(plant_fmu)) == []


@pytest.mark.parametrize("plant_fmu", ALL, indirect=True)
def test_value_references_are_the_documented_ones(plant_fmu):
    # README.md's tables; ppctl's tests name variables, but a change here is a change there.
    expected = {
        "Duffing": {"u": 0, "d": 1, "x1": 2, "x2": 3, "delta": 4, "alpha": 5, "beta": 6, "h": 7},
        "FlexibleJoint": {"u": 0, "d": 1, "x1": 2, "x2": 3, "x3": 4, "x4": 5, "a": 6, "k_i": 7, "k_j": 8, "h": 9},
        "DuffingME2": {"u": 0, "d": 1, "x1": 2, "x2": 3, "delta": 4, "alpha": 5, "beta": 6,
                       "der(x1)": 7, "der(x2)": 8, "time": 9},
    }
    expected["DuffingME3"] = expected["DuffingME2"]
    expected["Duffing3"] = dict(expected["Duffing"], time=8)
    assert vrs(plant_fmu) == expected[plant_fmu.stem]


CS = {
    "Duffing": (duffing, dict(DUFFING, delta=0.5), {"x1": 0.2, "x2": -0.1}),
    "FlexibleJoint": (flexible_joint, dict(JOINT, a=12.0), {"x1": 0.4, "x2": 0.1, "x3": 0.0, "x4": 0.0}),
    "Duffing3": (duffing, dict(DUFFING, delta=0.5), {"x1": 0.2, "x2": -0.1}),
}


@pytest.mark.parametrize("plant_fmu", list(CS), indirect=True)
def test_co_simulation_equals_rk4_with_the_same_hold(plant_fmu):
    rhs, p, x0 = CS[plant_fmu.stem]
    step, n = 1e-3, 2000
    vr = vrs(plant_fmu)
    states = [vr[name] for name in x0]
    md = read_model_description(str(plant_fmu))
    unzipped = extract(str(plant_fmu))
    v2 = md.fmiVersion == "2.0"
    try:
        fmu = (FMU2Slave if v2 else FMU3Slave)(guid=md.guid, unzipDirectory=unzipped,
                                               modelIdentifier=md.coSimulation.modelIdentifier, instanceName="plant")
        fmu.instantiate()
        set_real = fmu.setReal if v2 else fmu.setFloat64
        get_real = fmu.getReal if v2 else fmu.getFloat64
        set_real([vr[k] for k in p], list(p.values()))
        set_real(states, list(x0.values()))
        if v2:
            fmu.setupExperiment(startTime=0.0)
            fmu.enterInitializationMode()
        else:
            fmu.enterInitializationMode(startTime=0.0)
        fmu.exitInitializationMode()
        got = [get_real(states)]
        for k in range(n):
            set_real([vr["u"], vr["d"]], list(inputs(k * step)))
            fmu.doStep(currentCommunicationPoint=k * step, communicationStepSize=step)
            got.append(get_real(states))
        fmu.terminate()
        fmu.freeInstance()
    finally:
        shutil.rmtree(unzipped, ignore_errors=True)
    want = reference(rhs, list(x0.values()), p, step, n)
    np.testing.assert_allclose(np.array(got), want, rtol=0, atol=1e-12)


@pytest.mark.parametrize("plant_fmu", list(CS), indirect=True)
def test_co_simulation_in_simulate_fmu(plant_fmu):
    rhs, p, x0 = CS[plant_fmu.stem]
    step, n = 1e-3, 1000
    t = np.arange(n + 1) * step
    u, d = inputs(t)
    signal = np.array(list(zip(t, u, d)), dtype=[("time", float), ("u", float), ("d", float)])
    result = simulate_fmu(str(plant_fmu), stop_time=n * step, step_size=step, output_interval=step, input=signal,
                          start_values={**p, **x0}, output=list(x0))
    got = np.column_stack([result[name] for name in x0])
    np.testing.assert_allclose(got, reference(rhs, list(x0.values()), p, step, n), rtol=0, atol=1e-12)


class ModelExchange:
    """One instance of a model-exchange FMU, FMI 2.0 or 3.0, through FMPy's low-level classes."""

    def __init__(self, path):
        md = read_model_description(str(path))
        self.vr = vrs(path)
        self.unzipped = extract(str(path))
        self.v2 = md.fmiVersion == "2.0"
        kind = FMU2Model if self.v2 else FMU3Model
        self.fmu = kind(guid=md.guid, unzipDirectory=self.unzipped,
                        modelIdentifier=md.modelExchange.modelIdentifier, instanceName="plant")
        self.fmu.instantiate()
        if self.v2:
            self.fmu.setupExperiment(startTime=0.0)
        self.nx = len(md.derivatives)
        self.dx = (ctypes.c_double * self.nx)()

    def set(self, values):
        vr, value = [self.vr[k] for k in values], list(values.values())
        (self.fmu.setReal if self.v2 else self.fmu.setFloat64)(vr, value)

    def get(self, names):
        return (self.fmu.getReal if self.v2 else self.fmu.getFloat64)([self.vr[k] for k in names])

    def initialise(self):
        self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()
        (self.fmu.newDiscreteStates if self.v2 else self.fmu.updateDiscreteStates)()
        self.fmu.enterContinuousTimeMode()

    def set_states(self, x):
        self.fmu.setContinuousStates((ctypes.c_double * self.nx)(*x), self.nx)

    def derivatives(self, t, x):
        self.fmu.setTime(t)
        self.set_states(x)
        (self.fmu.getDerivatives if self.v2 else self.fmu.getContinuousStateDerivatives)(self.dx, self.nx)
        return np.array(self.dx[:])

    def close(self):
        self.fmu.terminate()
        self.fmu.freeInstance()
        shutil.rmtree(self.unzipped, ignore_errors=True)


@pytest.mark.parametrize("plant_fmu", ["DuffingME2", "DuffingME3"], indirect=True)
def test_model_exchange_derivatives_integrated_by_rk4_equal_numpy(plant_fmu):
    p = dict(DUFFING, delta=0.5, beta=1.5)
    x0 = [0.2, -0.1]
    step, n, h = 1e-3, 2000, 1e-4
    model = ModelExchange(plant_fmu)
    try:
        model.set(p)
        model.set({"x1": x0[0], "x2": x0[1]})
        model.initialise()
        x = np.array(model.get(["x1", "x2"]))
        got = [x]
        for k in range(n):
            u, d = inputs(k * step)
            model.set({"u": u, "d": d})
            t = k * step
            for _ in range(round(step / h)):
                k1 = model.derivatives(t, x)
                k2 = model.derivatives(t + h / 2, x + h / 2 * k1)
                k3 = model.derivatives(t + h / 2, x + h / 2 * k2)
                k4 = model.derivatives(t + h, x + h * k3)
                x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
                t += h
            got.append(x)
        # The outputs x1, x2 are the states the host set last.
        model.set_states(x)
        assert model.get(["x1", "x2"]) == list(x)
    finally:
        model.close()
    np.testing.assert_allclose(np.array(got), reference(duffing, x0, p, step, n, h), rtol=0, atol=1e-12)


@pytest.mark.parametrize("plant_fmu", ["DuffingME2", "DuffingME3"], indirect=True)
def test_model_exchange_in_simulate_fmu_cvode(plant_fmu):
    # Constant inputs given as a signal: FMPy's CVode steps past each output point and
    # interpolates back, so an input that changes there is not held exactly over an interval.
    p = dict(DUFFING, alpha=1.0)
    x0 = {"x1": 0.5, "x2": 0.0}
    u, d = 0.4, -0.1
    interval, n = 1e-2, 300
    signal = np.array([(0.0, u, d), (n * interval, u, d)], dtype=[("time", float), ("u", float), ("d", float)])
    result = simulate_fmu(str(plant_fmu), stop_time=n * interval, output_interval=interval, input=signal,
                          relative_tolerance=1e-10, start_values={**p, **x0}, output=list(x0))
    got = np.column_stack([result[name] for name in x0])
    want = [np.array(list(x0.values()))]
    for _ in range(n):
        want.append(rk4_held(duffing, want[-1], u, d, p, interval, 1e-4))
    np.testing.assert_allclose(got, np.array(want), rtol=0, atol=1e-7)


@pytest.mark.parametrize("plant_fmu", ["DuffingME2", "DuffingME3"], indirect=True)
def test_model_exchange_refuses_a_wrong_guid_and_logs_why(plant_fmu):
    md = read_model_description(str(plant_fmu))
    unzipped = extract(str(plant_fmu))
    messages = []
    try:
        common = dict(guid="{00000000-0000-0000-0000-000000000000}", unzipDirectory=unzipped,
                      modelIdentifier=md.modelExchange.modelIdentifier, instanceName="plant",
                      fmiCallLogger=None)
        if md.fmiVersion == "2.0":
            from fmpy.fmi2 import fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, fmi2CallbackAllocateMemoryTYPE, \
                fmi2CallbackFreeMemoryTYPE, calloc, free

            def logger(env, name, status, category, message):
                messages.append(message.decode())

            callbacks = fmi2CallbackFunctions()
            callbacks.logger = fmi2CallbackLoggerTYPE(logger)
            callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
            callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
            fmu = FMU2Model(**common)
            with pytest.raises(Exception):
                fmu.instantiate(callbacks=callbacks)
        else:
            def logger(env, status, category, message):
                messages.append(message.decode())

            fmu = FMU3Model(**common)
            with pytest.raises(Exception):
                fmu.instantiate(logMessage=logger)
    finally:
        shutil.rmtree(unzipped, ignore_errors=True)
    assert any("does not match" in m for m in messages), messages


def libpython():
    """The shared libpython of this interpreter, or None where it is linked statically."""
    if not sysconfig.get_config_var("Py_ENABLE_SHARED"):
        return None
    path = pathlib.Path(sysconfig.get_config_var("LIBDIR")) / sysconfig.get_config_var("LDLIBRARY")
    return path if path.exists() else None


@pytest.mark.parametrize("plant_fmu", ["Duffing"], indirect=True)
def test_pythonfmu_binary_runs_in_a_host_without_python(plant_fmu, tmp_path):
    lib = libpython()
    if lib is None:
        pytest.skip(f"{sys.executable} has no shared libpython")
    cc = os.environ.get("CC", "cc")
    if shutil.which(cc) is None:
        pytest.skip("no C compiler")
    import fmpy

    host = tmp_path / "cs_host"
    subprocess.run([cc, "-std=c99", "-D_DEFAULT_SOURCE", "-O2", "-I", str(pathlib.Path(fmpy.__file__).parent / "c-code"),
                    "-o", str(host), str(HERE / "host" / "cs_host.c"), "-ldl", "-lpthread"], check=True)
    unzipped = tmp_path / "Duffing"
    with zipfile.ZipFile(plant_fmu) as archive:
        archive.extractall(unzipped)
    args = [str(host), str(unzipped), "--steps", "2000", "--dt", "1e-3", "--u", "0.5", "--d", "0.1",
            "--set", "delta=0.5", "--set", "x1=0.2", "--threads", "2"]
    # PYTHONHOME: the embedded interpreter's prefix is otherwise guessed from `python3` on PATH,
    # which may be another Python than the libpython loaded.
    env = {"PATH": "/usr/bin:/bin", "PYTHONHOME": sys.base_prefix}
    without = subprocess.run(args, capture_output=True, text=True, env=env)
    assert without.returncode != 0 and "undefined symbol" in without.stderr, without.stderr
    done = subprocess.run([*args, "--libpython", str(lib)], capture_output=True, text=True, env=env)
    assert done.returncode == 0, done.stderr
    lines = [line for line in done.stdout.splitlines() if line.startswith("thread")]
    assert len(lines) == 2
    x = np.array([0.2, 0.0])
    for _ in range(2000):
        x = rk4_held(duffing, x, 0.5, 0.1, dict(DUFFING, delta=0.5), 1e-3, 1e-4)
    for line in lines:
        values = dict(item.split("=") for item in line.split()[2:])
        np.testing.assert_allclose([float(values["x1"]), float(values["x2"])], x, rtol=0, atol=1e-12)
