"""The test plant FMUs, built fresh once per session by build.py into a temporary folder.

``plant_fmus`` maps each FMU's name (Duffing, FlexibleJoint, Duffing3, DuffingME2, DuffingME3) to
its path. The pythonfmu (pythonfmu3) ones are skipped, with the reason, where that package is not
installed.
"""

import importlib.util
import pathlib

import pytest

HERE = pathlib.Path(__file__).resolve().parent


def _load(name):
    # By path, so that this folder's build.py is never confused with PyPI's `build` package.
    spec = importlib.util.spec_from_file_location(f"ppctl_plants_{name}", HERE / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


build = _load("build")


@pytest.fixture(scope="session")
def plant_fmus(tmp_path_factory):
    pytest.importorskip("fmpy")
    out = tmp_path_factory.mktemp("plants")
    names = list(build.MODEL_EXCHANGE)
    if importlib.util.find_spec("pythonfmu") is not None:
        names += list(build.PYTHONFMU)
    if importlib.util.find_spec("pythonfmu3") is not None:
        names += list(build.PYTHONFMU3)
    return build.build(out, names)


@pytest.fixture
def plant_fmu(plant_fmus, request):
    """The FMU named by the test's parameter."""
    name = request.param
    if name not in plant_fmus:
        package = "pythonfmu3" if name in build.PYTHONFMU3 else "pythonfmu"
        pytest.skip(f"{name} needs {package} (pip install {package})")
    return plant_fmus[name]
