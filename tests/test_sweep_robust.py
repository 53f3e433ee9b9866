"""Sweeps as a user meets them (issue 15, part B): exit codes, size limits, a damaged
store, the WAL, signals and orphan workers.

``runner`` stands in for ``cases.life:run_design``: life = 1e6 / speed_rpm hours, and
it fails on purpose at pitch 0.2 m. Worker processes import it as
``test_sweep_robust:runner`` (this folder is put on PYTHONPATH).
"""

from __future__ import annotations

import os
import re
import shutil
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import pytest

from cases.cli import main
from cases.input.errors import CaseError
from cases.sweep import Backend, load_sweep, read_results, run_sweep

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
RUNNER = "test_sweep_robust:runner"


def runner(case) -> dict:
    delay = float(os.environ.get("FLIGHTLIFE_TEST_DELAY_S", "0"))
    if delay:
        time.sleep(delay)
    if case["flight.pitch_m"] == 0.2:
        raise RuntimeError("Gmsh: could not mesh this helicoid")
    return {"life_hours": 1e6 / case["operation.speed_rpm"], "governing_criterion": "thickness"}


@pytest.fixture(autouse=True)
def _importable_runner(monkeypatch):
    path = os.environ.get("PYTHONPATH", "")
    monkeypatch.setenv("PYTHONPATH", str(HERE) + (os.pathsep + path if path else ""))
    monkeypatch.delenv("FLIGHTLIFE_TEST_DELAY_S", raising=False)


def sweep_file(tmp: Path, speeds=(200, 250), pitches=(0.15, 0.2), extra: str = "") -> Path:
    (tmp / "base.toml").write_text((ROOT / "cases" / "lx200.toml").read_text())
    p = tmp / "sweep.toml"
    p.write_text(f'base = "base.toml"\n{extra}[grid]\n"operation.speed_rpm" = {list(speeds)}\n'
                 f'"flight.pitch_m" = {list(pitches)}\n')
    return p


def cli(*argv):
    return main(["sweep", *map(str, argv), "--executor", "serial", "--runner", RUNNER, "--no-plots"])


# ---------------------------------------------------------------- exit codes
def test_failed_designs_exit_3_and_are_counted_even_quiet(tmp_path, capsys):
    sf = sweep_file(tmp_path)
    assert cli(sf, "--out", tmp_path / "o", "-q") == 3  # today: 0, and nothing printed
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "2 of 4 designs failed" in err
    # every design failing: still 3, still counted; a resume that runs nothing reports the store
    (tmp_path / "all").mkdir()
    sf_all = sweep_file(tmp_path / "all", pitches=(0.2,))
    assert cli(sf_all, "--out", tmp_path / "o_all", "-q") == 3
    assert "2 of 2 designs failed" in capsys.readouterr().err
    assert cli(sf_all, "--out", tmp_path / "o_all", "-q", "--resume") == 3
    assert "2 of 2 designs failed" in capsys.readouterr().err


def test_clean_sweep_exits_0_and_quiet_prints_nothing(tmp_path, capsys):
    assert cli(sweep_file(tmp_path, pitches=(0.15,)), "--out", tmp_path / "o", "-q") == 0
    assert capsys.readouterr().err == ""


def test_help_documents_the_exit_codes():
    proc = subprocess.run([sys.executable, "-m", "cases.cli", "sweep", "--help"], capture_output=True,
                          text=True, cwd=ROOT)
    text = " ".join(proc.stdout.split())
    assert proc.returncode == 0
    assert "2 bad input" in text and "3 some designs failed" in text and "--max-designs" in text


# ---------------------------------------------------------------- size before work
def test_huge_latin_hypercube_is_refused_before_any_design_is_built(tmp_path, capsys, monkeypatch):
    import cases.sweep.lhs

    monkeypatch.setattr(cases.sweep.lhs, "latin_hypercube",
                        lambda *a: (_ for _ in ()).throw(AssertionError("samples drawn")))
    (tmp_path / "base.toml").write_text((ROOT / "cases" / "lx200.toml").read_text())
    sf = tmp_path / "lhs.toml"
    sf.write_text('base = "base.toml"\n[lhs]\nsamples = 100000000\nseed = 1\n'
                  '[lhs.ranges]\n"flight.thickness_m" = [0.006, 0.01]\n')
    assert cli(sf, "--out", tmp_path / "o") == 2  # today: 18 GB, then killed by the kernel
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "100,000,000 designs" in err and "--max-designs = 10,000" in err
    # 45 kB per design in the driver: 4,500 GB
    assert "4,500.0 GB" in err
    assert not (tmp_path / "o").exists()


def test_large_grid_refused_and_the_cap_is_an_option(tmp_path, capsys):
    sf = sweep_file(tmp_path, speeds=tuple(range(100, 1100)), pitches=tuple(0.1 + 0.0001 * i for i in range(1000)))
    assert cli(sf, "--out", tmp_path / "o") == 2
    assert "1,000,000 designs" in capsys.readouterr().err
    sf = sweep_file(tmp_path, speeds=(200, 250, 300), pitches=(0.15, 0.16))
    assert cli(sf, "--dry-run", "--max-designs", "5") == 2
    assert "6 designs" in capsys.readouterr().err
    assert cli(sf, "--dry-run", "--max-designs", "6") == 0
    assert cli(sf, "--dry-run", "--max-designs", "0") == 2


def test_count_and_estimate_printed_before_the_run(tmp_path, capsys):
    sf = sweep_file(tmp_path, pitches=(0.15, 0.16))
    assert main(["sweep", str(sf), "--out", str(tmp_path / "o"), "--executor", "serial", "--no-plots"]
                + ["--runner", RUNNER]) == 0
    first = capsys.readouterr().err.splitlines()[0]
    # a custom runner: the count and the driver's memory (4 x 45 kB), no time
    assert first == "flightlife sweep: 4 of 4 designs to run; 180 kB in the driver; time depends on the runner"


def test_estimate_of_the_default_runner():
    from cases.sweep.estimate import describe

    # 96 designs x (3 ms planning + 0.1 s / 2 workers) = 5.1 s
    assert describe(96, 2) == "about 5 s on 2 workers, 4.3 MB in the driver"


# ---------------------------------------------------------------- --set
def test_sweep_takes_set_like_every_command(tmp_path, capsys):
    sf = sweep_file(tmp_path, pitches=(0.15,))
    plain = load_sweep(sf)
    thick = load_sweep(sf, ["flight.thickness_m=0.01"])
    assert all(d.case["flight.thickness_m"] == 0.01 for d in thick.designs)
    assert {d.design_id for d in thick.designs}.isdisjoint(d.design_id for d in plain.designs)
    assert cli(sf, "--out", tmp_path / "o", "-q", "--set", "flight.thickness_m=0.01") == 0
    df = read_results(tmp_path / "o")
    assert all('"thickness_m":0.01' in j for j in df["case_json"])
    assert cli(sf, "--dry-run", "--set", "operation.speed_rpm=100") == 2
    assert "operation.speed_rpm is set by sweep.toml itself" in capsys.readouterr().err
    assert cli(sf, "--dry-run", "--set", "flight.thickness_m=8") == 2  # validated as everywhere
    assert "flight.thickness_m = 8" in capsys.readouterr().err


# ---------------------------------------------------------------- a damaged store
def _finished(path) -> int:
    conn = sqlite3.connect(str(path))
    try:
        return conn.execute("SELECT count(*) FROM designs WHERE status != 'pending'").fetchone()[0]
    finally:
        conn.close()


@pytest.mark.parametrize("damage", ["garbage", "empty", "truncated"])
def test_damaged_store_is_one_line_and_resume_recovers(tmp_path, capsys, damage):
    sf = sweep_file(tmp_path, speeds=tuple(range(200, 240)), pitches=(0.15, 0.2))
    out = tmp_path / "o"
    assert cli(sf, "--out", out, "-q") == 3
    capsys.readouterr()
    db = out / "results.sqlite"
    data = db.read_bytes()
    db.write_bytes({"garbage": b"not a database" * 100, "empty": b"",
                    "truncated": data[: len(data) // 2]}[damage])
    assert cli(sf, "--out", out, "-q") == 2  # today: a traceback
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "damaged" in err and "--resume" in err
    with pytest.raises(CaseError, match="cannot be read"):
        read_results(out)
    # --resume: the folder is not stuck; the damaged file is kept aside, every design ends once
    assert cli(sf, "--out", out, "-q", "--resume") == 3
    err = capsys.readouterr().err
    assert "was damaged" in err and "finished rows recovered" in err
    assert len(list(out.glob("results.damaged-*.sqlite"))) == 1
    df = read_results(out)
    assert len(df) == 80 and set(df["status"]) == {"ok", "error"} and df["design_id"].is_unique


def test_one_bad_page_loses_only_its_rows(tmp_path, capsys):
    sf = sweep_file(tmp_path, speeds=tuple(range(200, 300)), pitches=(0.15,))
    out = tmp_path / "o"
    assert cli(sf, "--out", out, "-q") == 0
    before = read_results(out).set_index("design_id")["finished_utc"]
    db = out / "results.sqlite"
    data = bytearray(db.read_bytes())
    page = 4096
    mid = (len(data) // page // 2) * page
    data[mid:mid + page] = b"\xff" * page  # one page in the middle overwritten
    db.write_bytes(bytes(data))
    sw = load_sweep(sf)
    res = run_sweep(sw, out, backend=Backend("serial"), runner=RUNNER, resume=True, progress=False)
    err = capsys.readouterr().err
    recovered = int(re.search(r"; (\d+) finished rows recovered", err).group(1))
    assert 50 <= recovered < 100 and res.n_run == 100 - recovered
    after = read_results(out).set_index("design_id")["finished_utc"]
    kept = (after == before.reindex(after.index)).sum()
    assert kept == recovered and len(after) == 100  # recovered rows were not run again


# ---------------------------------------------------------------- WAL, signals, orphans
def _start(tmp_path, executor, workers="1", delay="0.4", n=12):
    sf = sweep_file(tmp_path, speeds=tuple(range(200, 200 + n)), pitches=(0.15,))
    out = tmp_path / "o"
    env = dict(os.environ, FLIGHTLIFE_TEST_DELAY_S=delay)
    proc = subprocess.Popen([sys.executable, "-m", "cases.cli", "sweep", str(sf), "--out", str(out), "-q",
                             "--executor", executor, "--workers", workers, "--runner", RUNNER, "--no-plots"],
                            cwd=ROOT, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    db = out / "results.sqlite"
    t_end = time.monotonic() + 120
    while time.monotonic() < t_end:
        try:
            if db.exists() and _finished(db) >= 2:
                return proc, out
        except sqlite3.Error:
            pass
        time.sleep(0.1)
    proc.kill()
    raise AssertionError("the sweep did not finish two designs in 120 s")


def _alone(db: Path, tmp: Path) -> int:
    """Finished rows in a copy of results.sqlite alone (no -wal, no -shm)."""
    copy = tmp / "copy" / "results.sqlite"
    copy.parent.mkdir()
    shutil.copyfile(db, copy)
    try:
        return _finished(copy)
    except sqlite3.OperationalError:  # no designs table: everything was still in the WAL
        return 0


@pytest.mark.slow
@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_interrupted_sweep_leaves_every_result_in_results_sqlite(tmp_path, sig):
    # 40 designs (16 s of delays): with 12 a loaded machine once let the sweep finish (exit 0) before
    # the poll saw two rows and signalled; the signal costs nothing more, the run stops at it
    proc, out = _start(tmp_path, "serial", n=40)
    proc.send_signal(sig)
    err = proc.communicate(timeout=60)[1]
    assert proc.returncode == 130, err  # today SIGTERM kills the driver on the spot
    db = out / "results.sqlite"
    done = _finished(db)
    assert 2 <= done < 40
    assert _alone(db, tmp_path) == done
    assert not Path(f"{db}-wal").exists() or Path(f"{db}-wal").stat().st_size == 0


def test_finished_sweep_checkpoints(tmp_path):
    sf = sweep_file(tmp_path)
    assert cli(sf, "--out", tmp_path / "o", "-q") == 3
    assert _alone(tmp_path / "o" / "results.sqlite", tmp_path) == 4


def _children(pid: int) -> set[int]:
    kids = set()
    for task in Path(f"/proc/{pid}/task").iterdir():
        kids |= {int(x) for x in (task / "children").read_text().split()}
    return kids


def _running(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except (FileNotFoundError, ProcessLookupError):
        return False
    return state != "Z"


@pytest.mark.slow
@pytest.mark.skipif(not Path("/proc/self/task").is_dir(), reason="needs Linux /proc")
def test_killing_the_driver_leaves_no_process_pool_workers(tmp_path):
    proc, _ = _start(tmp_path, "processes", workers="2", delay="0.3", n=40)
    kids = _children(proc.pid)
    assert len(kids) >= 2  # the workers (and multiprocessing's resource tracker)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    t_end = time.monotonic() + 15
    while time.monotonic() < t_end and any(_running(k) for k in kids):
        time.sleep(0.2)
    left = [k for k in kids if _running(k)]
    for k in left:  # do not leave them behind even when the test fails
        os.kill(k, signal.SIGKILL)
    assert not left, "orphaned workers (today they wait on their queue for ever)"
