"""`ppctl.certify` and the Dask driver: the certificate as a dict and the runs as a DataFrame,
the same as the command line's; a refusal is a result; shards on a `LocalCluster` of worker
processes merge to exactly the single process's files."""

import json
import pathlib

import pandas as pd
import pytest

import ppctl
from conftest import REPO, cli

PLANT = (REPO / "crates" / "ppctl" / "tests" / "data" / "chain2.toml").read_text()


def files(folder: pathlib.Path, hi: float, certify: str) -> pathlib.Path:
    """A chain plant, a study drawing x1(0) from U(-0.3, hi), and a certify file; the last."""
    (folder / "plant.toml").write_text(PLANT)
    (folder / "study.toml").write_text(
        'scenario = "plant.toml"\n[study]\nseed = 1\nruns = 10\n[study.vary]\n'
        f'"plant.initial_state.0" = {{ uniform = [-0.3, {hi}] }}\n'
    )
    path = folder / "certify.toml"
    path.write_text(f'study = "study.toml"\n[certify]\n{certify}\n')
    return path


def test_a_certificate_is_the_command_lines(tmp_path):
    path = files(tmp_path, 0.3, "epsilon = 0.2\nbeta = 1e-2\nseed = 2")
    done = cli("certify", str(path), "--out", str(tmp_path / "cli"), "--no-plots")
    assert done.returncode == 0, done.stderr
    certificate, runs = ppctl.certify(path, threads=2, out=tmp_path / "py")
    with open(tmp_path / "cli" / "certificate.json") as f:
        assert certificate == json.load(f)
    assert certificate["holds"] is True
    assert certificate["samples"] == 21 == len(runs)
    assert certificate["statement"].startswith("With confidence 1 − β = 99 %")
    assert set(runs["outcome"]) == {"kept"}
    want = ppctl._read_csv(tmp_path / "cli" / "runs.csv")
    pd.testing.assert_frame_equal(runs, want, check_exact=True)


def test_a_refusal_is_a_result_not_an_exception(tmp_path):
    # x1(0) above 0.5 cannot start: a share 0.25 / 1.05 of the samples violates.
    path = files(tmp_path, 0.75, "epsilon = 0.1\nbeta = 1e-3\nseed = 2")
    certificate, runs = ppctl.certify(path)
    assert certificate["holds"] is False
    assert "did not keep the funnel" in certificate["refused"]
    assert len(certificate["violations"]) == (runs["outcome"] != "kept").sum() > 0
    low, high = certificate["violation_interval"]
    assert low < 0.25 / 1.05 < high


def test_bad_input_raises_scenario_error(tmp_path):
    path = files(tmp_path, 0.3, "epsilon = 0.2\nbeta = 1e-2\nseed = 1")
    with pytest.raises(ppctl.ScenarioError) as info:
        ppctl.certify(path)
    assert info.value.key == "certify.seed"
    with pytest.raises(ppctl.ScenarioError) as info:
        ppctl.certify(path, set={"certify.seed": 2, "certify.epsilon": 2.0})
    assert info.value.key == "certify.epsilon"


@pytest.fixture(scope="module")
def client():
    distributed = pytest.importorskip("dask.distributed")
    cluster = distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    )
    with distributed.Client(cluster) as c:
        yield c
    cluster.close()


def test_dask_shards_merge_to_the_single_process_certificate(tmp_path, client):
    path = files(tmp_path, 0.3, "epsilon = 0.2\nbeta = 1e-2\nseed = 2")
    one, one_runs = ppctl.certify(path, out=tmp_path / "one")
    many, many_runs = ppctl.certify(path, client=client, shards=3, out=tmp_path / "many")
    assert many == one
    pd.testing.assert_frame_equal(many_runs, one_runs, check_exact=True)
    for name in ["certificate.json", "certificate.md", "runs.csv", "runs.parquet"]:
        assert (tmp_path / "many" / name).read_bytes() == (tmp_path / "one" / name).read_bytes()


def test_dask_shards_merge_to_the_single_process_study(tmp_path, client):
    path = str(REPO / "studies" / "paper-robustness.toml")
    short = {"simulation.duration": 2.0, "study.runs": 6}
    one, one_summary = ppctl.study(path, set=short, out=tmp_path / "one")
    many, many_summary = ppctl.study(path, set=short, client=client, out=tmp_path / "many")
    pd.testing.assert_frame_equal(many, one, check_exact=True)
    assert len(one) == 48
    for name in ["runs.csv", "runs.parquet"]:
        assert (tmp_path / "many" / name).read_bytes() == (tmp_path / "one" / name).read_bytes()
    one_summary.pop("wall_seconds", None)
    many_summary.pop("wall_seconds", None)
    assert many_summary == one_summary
