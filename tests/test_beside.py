"""cases.report.beside: the writers of a forked child and of the caller both run, a child's failure is the
caller's (so a staged output folder is discarded, cases.report.outputs), and without a fork nothing changes."""

from __future__ import annotations

import os

import pytest

from cases.report.beside import SideProcessError, forks, run_beside
from cases.report.outputs import staged_output


def _writer(path, text="x"):
    return lambda: path.write_text(text)


def _fails():
    raise ValueError("a plot that cannot be drawn")


@pytest.mark.skipif(not hasattr(os, "fork"), reason="no fork here")
def test_both_sides_write_and_the_child_is_another_process(tmp_path):
    assert forks()
    pid = tmp_path / "pid"
    run_beside([_writer(tmp_path / "a"), lambda: pid.write_text(str(os.getpid()))], [_writer(tmp_path / "b")])
    assert (tmp_path / "a").read_text() == (tmp_path / "b").read_text() == "x"
    assert int(pid.read_text()) != os.getpid()  # drawn beside, not here


@pytest.mark.skipif(not hasattr(os, "fork"), reason="no fork here")
def test_a_failing_child_fails_the_caller_and_the_folder_is_not_left(tmp_path, capfd):
    out = tmp_path / "out"
    with pytest.raises(SideProcessError), staged_output(out) as d:
        run_beside([_fails], [_writer(d / "b")])
    assert not out.exists() and not any(tmp_path.iterdir())  # complete or absent
    assert "a plot that cannot be drawn" in capfd.readouterr().err  # the child's traceback


def test_without_a_child_process_everything_runs_here(tmp_path, monkeypatch):
    monkeypatch.setenv("FLIGHTLIFE_OUTPUT_PROCESSES", "1")
    assert not forks()
    pid = tmp_path / "pid"
    run_beside([lambda: pid.write_text(str(os.getpid()))], [_writer(tmp_path / "b")])
    assert int(pid.read_text()) == os.getpid() and (tmp_path / "b").is_file()
    with pytest.raises(ValueError, match="cannot be drawn"):
        run_beside([_fails], [])
