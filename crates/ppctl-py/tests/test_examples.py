"""The scripts of examples/python run and write what they say."""

import subprocess
import sys

import pytest

from conftest import REPO

pytest.importorskip("matplotlib")
pytest.importorskip("pandas")


def test_fig4b_writes_its_png(tmp_path):
    out = tmp_path / "fig4b.png"
    done = subprocess.run(
        [sys.executable, str(REPO / "examples" / "python" / "fig4b.py"), "--out", str(out)],
        cwd=tmp_path, capture_output=True, text=True,
    )
    assert done.returncode == 0, done.stderr
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "kept: wrote" in done.stdout


def test_the_study_example_prints_its_tables(tmp_path):
    done = subprocess.run(
        [sys.executable, str(REPO / "examples" / "python" / "study.py")],
        cwd=tmp_path, capture_output=True, text=True,
    )
    assert done.returncode == 0, done.stderr
    assert "35 runs" in done.stdout
    assert "smallest funnel margin by k" in done.stdout
    for name in ["proposed", "qiu", "pid", "smc"]:
        assert name in done.stdout
