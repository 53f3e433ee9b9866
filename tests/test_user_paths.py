"""Files and paths as a user meets them (issue 15, part A).

Every unreadable input file and every output that cannot be written is one line naming
the file and exit code 2, found before any work starts, with nothing left behind.
"""

import os
import subprocess
import sys
from pathlib import Path

import pytest

from cases.cli import main
from cases.report.outputs import staged_output

ROOT = Path(__file__).resolve().parents[1]
LX200 = str(ROOT / "cases" / "lx200.toml")
SWEEP = str(ROOT / "cases" / "sweep_design_check.toml")
TABLE7 = str(ROOT / "cases" / "edem_table7.csv")
INSPECTION = str(ROOT / "cases" / "lx200_inspection.csv")

#: not UTF-8 (Latin-1 e-acute) and binary (NUL bytes)
LATIN1 = "[operation]\nnote = 'caf\u00e9'\n".encode("latin-1")
BINARY = bytes(range(256)) * 4


def _one_line(capsys, argv, *needles):
    rc = main(argv)
    cap = capsys.readouterr()
    err = cap.err.strip()
    assert rc == 2, (rc, cap.err)
    assert err.count("\n") == 0 and err.startswith("flightlife: error: "), err
    assert "Traceback" not in cap.err
    for n in needles:
        assert n in err, (n, err)
    return err


def _argv_reading(kind, bad, tmp):
    """argv of a command that reads ``bad`` as the file ``kind``."""
    out = str(tmp / "out")
    return {
        "wear": ["wear", bad], "calibrate": ["calibrate", bad, TABLE7],
        "mesh": ["mesh", bad, "--out", str(tmp / "m.vtu")], "stress": ["stress", bad],
        "life": ["life", bad, "--out", out], "study": ["study", bad, "--out", out],
        "sweep": ["sweep", bad, "--out", out],
        "calibration data": ["calibrate", LX200, bad],
        "inspection": ["life", LX200, "--inspection", bad, "--no-output"],
    }[kind]


KINDS = ["wear", "calibrate", "mesh", "stress", "life", "study", "sweep", "calibration data", "inspection"]


@pytest.mark.parametrize("content,needle", [(LATIN1, "not UTF-8"), (BINARY, "binary")], ids=["latin1", "binary"])
@pytest.mark.parametrize("kind", KINDS)
def test_non_utf8_or_binary_input_is_one_line_naming_the_file(tmp_path, capsys, kind, content, needle):
    bad = tmp_path / "bad.file"
    bad.write_bytes(content)
    _one_line(capsys, _argv_reading(kind, str(bad), tmp_path), str(bad), needle)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.file"]  # nothing written


def test_binary_base_case_of_a_variant(tmp_path, capsys):
    (tmp_path / "base.toml").write_bytes(BINARY)
    (tmp_path / "v.toml").write_text('base = "base.toml"\n')
    _one_line(capsys, ["wear", str(tmp_path / "v.toml")], "base.toml", "binary")


@pytest.fixture
def no_work(monkeypatch):
    """Any life prediction, study, solve, mesh or sweep run fails the test: the path check must come first."""
    import cases.life
    import cases.report.study
    import cases.sweep
    import fem
    import mesh

    def boom(*a, **k):
        raise AssertionError("work started before the output path was checked")

    for mod, name in ((cases.life, "predict_life"), (cases.report.study, "run_study"), (cases.sweep, "run_sweep"),
                      (fem, "solve"), (mesh, "build_flight")):
        monkeypatch.setattr(mod, name, boom)


def _unwritable(tmp):
    d = tmp / "a_file"
    d.write_text("x")
    return {
        "proc": "/proc/flightlife-nope/x",           # the kernel refuses files here, even to root
        "missing parent": str(tmp / "no" / "such" / "dir" / "x"),
        "parent is a file": str(d / "x"),
    }


@pytest.mark.parametrize("where", ["proc", "parent is a file"])
@pytest.mark.parametrize("cmd", ["life", "study", "sweep"])
def test_output_folder_that_cannot_be_made_is_refused_before_work(tmp_path, capsys, no_work, cmd, where):
    out = _unwritable(tmp_path)[where]
    src = SWEEP if cmd == "sweep" else LX200
    _one_line(capsys, [cmd, src, "--out", out], "--out", out)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a_file"]


@pytest.mark.parametrize("cmd", ["life", "study", "sweep"])
def test_existing_file_given_for_a_folder(tmp_path, capsys, no_work, cmd):
    f = tmp_path / "results"
    f.write_text("keep me")
    _one_line(capsys, [cmd, SWEEP if cmd == "sweep" else LX200, "--out", str(f)], "--out", "is an existing file")
    assert f.read_text() == "keep me"


def test_life_output_under_proc_is_refused_at_once(capsys, no_work):
    # today: the whole life is computed, then FileNotFoundError
    _one_line(capsys, ["life", LX200, "--out", "/proc/x"], "--out = '/proc/x'", "cannot write")


@pytest.mark.parametrize("where", ["proc", "missing parent", "parent is a file"])
@pytest.mark.parametrize("opt", ["--out", "--inp"])
def test_stress_files_checked_before_either_is_written(tmp_path, capsys, no_work, opt, where):
    bad = _unwritable(tmp_path)[where] + (".vtu" if opt == "--out" else ".inp")
    ok = tmp_path / ("ok.inp" if opt == "--out" else "ok.vtu")
    other = "--inp" if opt == "--out" else "--out"
    _one_line(capsys, ["stress", LX200, opt, bad, other, str(ok)], opt, bad)
    assert not ok.exists()  # today: ok.vtu is written, then the deck fails


@pytest.mark.parametrize("where", ["proc", "missing parent", "parent is a file"])
def test_mesh_file_that_cannot_be_written(tmp_path, capsys, no_work, where):
    bad = _unwritable(tmp_path)[where] + ".vtu"
    _one_line(capsys, ["mesh", LX200, "--out", bad], "--out", bad)


@pytest.mark.parametrize("argv", [["mesh", LX200, "--out"], ["stress", LX200, "--out"], ["stress", LX200, "--inp"]],
                         ids=["mesh", "stress --out", "stress --inp"])
def test_folder_given_for_a_file(tmp_path, capsys, no_work, argv):
    d = tmp_path / "x.vtu"
    d.mkdir()
    _one_line(capsys, argv + [str(d)], "is a folder")


@pytest.mark.parametrize("argv", [["life", LX200], ["study", LX200], ["sweep", SWEEP], ["stress", LX200]],
                         ids=["life", "study", "sweep", "stress"])
def test_empty_out_is_refused_not_defaulted(tmp_path, monkeypatch, capsys, no_work, argv):
    monkeypatch.chdir(tmp_path)
    _one_line(capsys, argv + ["--out", ""], "--out = ''", "non-empty")
    assert list(tmp_path.iterdir()) == []  # today life writes out/lx200 instead


def test_stale_staging_of_a_dead_process_is_removed_and_reported(tmp_path, capsys):
    proc = subprocess.Popen([sys.executable, "-c", "pass"])
    proc.wait()  # reaped: its pid names no process now
    dead = tmp_path / f".res.partial-{proc.pid}"
    (dead / "steps").mkdir(parents=True)
    (dead / "steps" / "step_0000.vtu").write_text("half")
    live = tmp_path / ".res.partial-1"  # pid 1 always runs: a live run's folder is kept
    live.mkdir()
    other = tmp_path / f".other.partial-{proc.pid}"  # another target's staging is not ours to touch
    other.mkdir()
    with staged_output(tmp_path / "res") as d:
        (d / "summary.json").write_text("{}")
    err = capsys.readouterr().err
    assert not dead.exists() and live.is_dir() and other.is_dir()
    assert (tmp_path / "res" / "summary.json").is_file()
    assert err.count("\n") == 1 and str(dead) in err and f"process {proc.pid}" in err


def test_probe_leaves_nothing_behind(tmp_path):
    from cases.input.paths import check_output_dir, check_output_file

    check_output_dir(tmp_path / "new" / "deeper", "--out")
    check_output_file(tmp_path / "m.vtu", "--out")
    check_output_dir(tmp_path, "--out")
    assert list(tmp_path.iterdir()) == []
    assert os.access(tmp_path, os.W_OK)
