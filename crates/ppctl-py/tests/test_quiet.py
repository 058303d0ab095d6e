"""The commands print nothing: they run the command line's library, which returns its results
instead of printing them, and tells its warnings and progress only to a front end that asks
(the command line does, Python does not). `capfd` captures the process's file descriptors 1
and 2, so it sees what Rust writes to them too."""

import ppctl
from conftest import REPO

PLANT = (REPO / "crates" / "ppctl" / "tests" / "data" / "chain2.toml").read_text()


def assert_silent(capfd):
    out, err = capfd.readouterr()
    assert out == "", out
    assert err == "", err


def test_compare_with_warnings_and_tuning_prints_nothing(tmp_path, capfd):
    # At 50 Hz the paper's command filter warns (the command line prints `warning: …`), and
    # `tune` runs a search an entry (the command line shows a bar and `… tuned in …`).
    df = ppctl.compare(
        REPO / "scenarios" / "paper-proposed.toml",
        controllers=["proposed", "qiu"],
        set={"sampled.rate": 50, "simulation.duration": 2.0},
        tune=2,
        out=tmp_path / "compare",
    )
    assert len(df) == 2
    assert_silent(capfd)


def test_study_certify_tune_and_reproduce_print_nothing(tmp_path, capfd):
    (tmp_path / "plant.toml").write_text(PLANT)
    study = tmp_path / "study.toml"
    study.write_text(
        'scenario = "plant.toml"\n[study]\nseed = 1\nruns = 10\n[study.vary]\n'
        '"plant.initial_state.0" = { uniform = [-0.3, 0.3] }\n'
    )
    certify = tmp_path / "certify.toml"
    certify.write_text('study = "study.toml"\n[certify]\nepsilon = 0.2\nbeta = 0.1\nseed = 2\n')

    runs, _ = ppctl.study(study, threads=2, out=tmp_path / "study")
    assert len(runs) == 10
    certificate, _ = ppctl.certify(certify, threads=2, out=tmp_path / "certify")
    assert certificate["holds"] is True
    _, summary = ppctl.tune(tmp_path / "plant.toml", budget=2, threads=2, out=tmp_path / "tune")
    assert summary["evaluations"] == 2
    assert "# ppctl reproduce" in ppctl.reproduce(tmp_path / "reproduce")
    assert_silent(capfd)
