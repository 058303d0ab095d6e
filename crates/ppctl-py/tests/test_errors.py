"""Bad input raises ScenarioError naming the key, the value and what is allowed; a funnel left
is an outcome or FunnelViolated; no input crashes the interpreter."""

import numpy as np
import pytest

import ppctl
from conftest import REPO


def test_an_unknown_key_names_the_key_the_value_and_what_is_allowed(paper):
    with pytest.raises(ppctl.ScenarioError) as info:
        ppctl.run(paper, set={"simulation.dtt": 3})
    e = info.value
    assert e.key == "simulation.dtt"
    assert e.value == "3"
    assert "did you mean `dt`" in e.message and "allowed:" in e.message
    assert e.file == paper
    assert [tuple(p) for p in e.problems] == [(e.key, e.value, e.message)]
    assert str(e) == f"{paper}: simulation.dtt = 3: {e.message}"
    assert isinstance(e, ValueError) and isinstance(e, Exception)


def test_several_problems_are_all_listed_the_first_in_the_fields(paper):
    with pytest.raises(ppctl.ScenarioError) as info:
        ppctl.run(paper, set={"controller.ts": -1.0, "simulation.dt": -1.0})
    e = info.value
    keys = [p.key for p in e.problems]
    assert len(e.problems) >= 2, e.problems
    assert "controller.ts" in keys and "simulation.dt" in keys
    assert (e.key, e.value, e.message) == tuple(e.problems[0])
    assert len(str(e).splitlines()) == len(e.problems)


def test_an_override_problem_names_the_override(paper):
    with pytest.raises(ppctl.ScenarioError) as info:
        ppctl.run(paper, set=["controller.ts"])
    assert info.value.key == "--set" and "key=value" in info.value.message


def test_a_value_toml_cannot_hold(paper):
    with pytest.raises(ppctl.ScenarioError) as info:
        ppctl.run(paper, set={"controller.ts": object()})
    assert info.value.key == "controller.ts"
    assert "cannot be written in TOML" in info.value.message
    with pytest.raises(ppctl.ScenarioError) as info:
        ppctl.run({"plant": {"kind": "one-link", "initial_state": [5.0, {1, 2}]}})
    assert info.value.key == "plant.initial_state.1"


def test_a_set_of_the_wrong_type(paper):
    with pytest.raises(ppctl.ScenarioError) as info:
        ppctl.run(paper, set=42)
    assert info.value.key == "set" and "allowed" in info.value.message


def test_a_wrong_type_of_value(paper):
    with pytest.raises(ppctl.ScenarioError) as info:
        ppctl.run(paper, set={"actuator.slope": "steep"})
    assert info.value.key == "actuator.slope"
    assert info.value.value == '"steep"'


def test_a_missing_file():
    with pytest.raises(ppctl.ScenarioError) as info:
        ppctl.run("no/such/scenario.toml")
    e = info.value
    assert e.file == "no/such/scenario.toml" and e.key is None
    assert "cannot read" in str(e)


def test_toml_syntax_gives_line_and_column():
    with pytest.raises(ppctl.ScenarioError) as info:
        ppctl.run("[plant]\nkind = \n")
    e = info.value
    assert e.line == 2 and e.column is not None and e.key is None
    assert e.file == "<string>"


def test_e0_outside_the_funnel_is_bad_input(paper):
    with pytest.raises(ppctl.ScenarioError) as info:
        ppctl.run(paper, set={"plant.initial_state": [10.0, 0.0]})
    assert info.value.key == "plant.initial_state"
    assert "not strictly inside the funnel" in info.value.message


LEAVES = {"controller.k": [0.1, 0.1], "actuator.slope": 0.2}


def test_a_violation_is_an_outcome_by_default(paper):
    run = ppctl.run(paper, set=LEAVES)
    assert run.outcome == "stopped" and run.funnel_left_at is not None
    assert run.stage == 1 and run.ended_at == run.funnel_left_at
    assert run.metrics["partial"] and run.metrics["min_funnel_distance"] <= 0.0


def test_raise_on_violation_raises_with_the_fields(paper):
    with pytest.raises(ppctl.FunnelViolated) as info:
        ppctl.run(paper, set=LEAVES, raise_on_violation=True)
    v = info.value
    assert v.t is not None and v.t < 30.0
    assert not (v.lower < v.error < v.upper)
    assert v.run is not None and v.run.funnel_left_at == v.t
    assert v.run.t[-1] <= v.t
    assert "funnel violated" in str(v)


def test_raise_on_violation_for_a_law_that_runs_on_outside_the_funnel(paper):
    # PID is judged by the funnel but does not need it: the run completes, leaving it.
    import tomllib

    tree = tomllib.load(open(paper, "rb"))
    tree["controller"] = {"kind": "pid", "ts": 15.0, "funnel": tree["controller"]["funnel"]}
    run = ppctl.run(tree, set={"simulation.duration": 3.0})
    assert run.outcome == "left" and run.funnel_left_at is not None
    assert run.complete and not run.kept
    with pytest.raises(ppctl.FunnelViolated) as info:
        ppctl.run(tree, set={"simulation.duration": 3.0}, raise_on_violation=True)
    v = info.value
    k = int(np.searchsorted(run.t, v.t))
    assert v.t == run.funnel_left_at == run.t[k]
    assert (v.error, v.lower, v.upper) == (run.e[k], run.lower[k], run.upper[k])
    assert not (v.lower < v.error < v.upper)


def test_a_run_that_cannot_start_raises_funnel_violated_without_a_run(paper):
    # Sensor noise of 1e300 puts the measured e(0) outside the funnel: no step can be taken,
    # so there is no run to return, whatever raise_on_violation says.
    with pytest.raises(ppctl.FunnelViolated) as info:
        ppctl.run(paper, set={"sampled.rate": 1000.0, "sampled.noise_std": [1e300, 1e300]})
    v = info.value
    assert v.t == 0.0 and v.run is None
    assert not (v.lower < v.error < v.upper)
    assert "could not start" in str(v)


def test_a_passing_run_does_not_raise(paper):
    run = ppctl.run(paper, set={"simulation.duration": 2.0}, raise_on_violation=True)
    assert run.funnel_left_at is None


TEXTS = ["", "=", "\n", "[", "x = 1\n", "plant = 3\n", "[plant]\nkind = \"one-link\"\n"]
NAN, INF = float("nan"), float("inf")
# Each a change of the paper's scenario (run for 1 s unless the change is the duration).
CHANGES = [
    {"plant.initial_state": [NAN, 0.0]},
    {"plant.initial_state": [5.0, INF]},
    {"plant.initial_state": [5.0]},
    {"simulation.dt": 0.0},
    {"simulation.dt": -1.0},
    {"simulation.dt": NAN},
    {"simulation.dt": 1e-300},
    {"simulation.duration": INF},
    {"simulation.duration": -1.0},
    {"simulation.record_interval": 0.0},
    {"controller.ts": 0.0},
    {"controller.ts": NAN},
    {"controller.k": []},
    {"controller.k": [1.0, 2.0, 3.0]},
    {"controller.k": [NAN, 1.0]},
    {"controller.tau": [0.0]},
    {"controller.fuzzy.centres": []},
    {"controller.fuzzy.widths": [0.0]},
    {"controller.observer.p1": 2.0},
    {"actuator.slope": 0.0},
    {"actuator.slope": -1.0},
    {"disturbance.d": "1/0"},
    {"disturbance.d": "x9"},
    {"disturbance.d": "((("},
    {"reference.yd": "sin(t"},
    {"reference.yd": "exp(exp(exp(t)))"},
    {"simulation.integrator": "dopri5", "simulation.rtol": 0.0},
    {"simulation.integrator": "dopri5", "simulation.max_steps": 1},
    {"simulation.integrator": "dopri5", "simulation.h_min": 10.0},
    {"simulation.integrator": "nope"},
    {"sampled.rate": 1e12},
    {"sampled.rate": 1000.0, "sampled.noise_std": [1e300, 1e300]},
    {"controller.kind": "qiu"},
    {"controller.kind": "nope"},
    {"plant.kind": "chain", "plant.order": 1000000, "plant.f": "x1"},
    {"x": 2**70},
]


def no_crash(call):
    try:
        run = call()
    except (ppctl.ScenarioError, ppctl.FunnelViolated, ppctl.SimulationError) as e:
        assert str(e)
    else:
        # Whatever ran, ran to a status, and every recorded value is finite.
        assert run.outcome in ("kept", "left", "stopped", "failed")
        assert all(np.isfinite(run[c]).all() for c in run.columns)


@pytest.mark.parametrize("text", TEXTS, ids=[repr(t) for t in TEXTS])
def test_no_text_crashes_the_interpreter(text):
    no_crash(lambda: ppctl.run(text))


@pytest.mark.parametrize("change", CHANGES, ids=[str(c) for c in CHANGES])
def test_no_change_crashes_the_interpreter(paper, change):
    sets = {"simulation.duration": 1.0, **change}
    no_crash(lambda: ppctl.run(paper, set=sets))


def test_no_dict_crashes_the_interpreter():
    for tree in [{}, {"plant": None}, {1: 2}, {"plant": [1, 2]}, {"plant": {"kind": object()}}]:
        no_crash(lambda: ppctl.run(tree))


def test_a_scenario_of_the_wrong_type():
    with pytest.raises(TypeError, match="expected a path, TOML text or a dict"):
        ppctl.run(3.5)
