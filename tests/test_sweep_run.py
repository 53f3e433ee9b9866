"""Sweep machinery: store, backends, resume, errors, CLI, with a closed-form runner.

``closed_form`` stands in for ``cases.life:run_design``: its outputs follow
from the inputs by a formula this module evaluates independently, and it fails
on purpose for chosen designs. Worker processes import it as
``test_sweep_run:closed_form`` (the tests put this folder on PYTHONPATH).
"""

from __future__ import annotations

import math
import os
import signal
import socket
import subprocess
import sys
import time
from contextlib import closing
from pathlib import Path

import pandas as pd
import pytest

from cases.cli import main
from cases.sweep import Backend, load_sweep, read_results, run_sweep, throughput_kg_per_s

HERE = Path(__file__).resolve().parent
CASES = HERE.parent / "cases"
RUNNER = "test_sweep_run:closed_form"


class FakeUserError(ValueError):
    user_error = True


def expected_life_hours(speed_rpm: float, pitch_m: float, thickness_m: float, hardfaced: bool) -> float:
    return 1e7 * thickness_m * (3.0 if hardfaced else 1.0) / (speed_rpm * pitch_m)


def _wait_for_a_design_queued_behind(timeout_s: float = 20.0) -> None:
    """On a Dask worker, wait until another design is assigned to it too (queued behind this one), so that
    the crash takes that design down with it every time, as a crash on a busy worker does; elsewhere (a
    rerun alone in a fresh process) return at once."""
    try:
        from distributed import get_worker
        worker = get_worker()
    except (ImportError, ValueError):  # not a Dask worker's task
        return
    end = time.monotonic() + timeout_s
    while time.monotonic() < end:
        states = [ts.state for ts in list(worker.state.tasks.values())]
        if sum(st in ("ready", "constrained", "executing") for st in states) >= 2:
            return
        time.sleep(0.01)


def closed_form(case) -> dict:
    """Deterministic stand-in runner; pitch 0.3 m is a 'mesh failure', speed 400 rpm a user error."""
    delay = float(os.environ.get("FLIGHTLIFE_TEST_DELAY_S", "0"))
    if delay:
        time.sleep(delay)
    n, h, t = case["operation.speed_rpm"], case["flight.pitch_m"], case["flight.thickness_m"]
    if h == 0.35 and os.environ.get("FLIGHTLIFE_TEST_CRASH") == "1":
        _wait_for_a_design_queued_behind()
        os._exit(3)  # a hard crash of the worker process (as a segfault in Gmsh would be)
    if h == 0.3:
        raise RuntimeError(f"Gmsh: could not mesh the helicoid at pitch {h}\n(second line)")
    if n == 400.0:
        raise FakeUserError(f"operation.speed_rpm = {n}: allowed below 400 in this fake")
    life = expected_life_hours(n, h, t, case["hardfacing.enabled"])
    return {"life_hours": life, "governing_criterion": "thickness" if t < 0.008 else "stress",
            "trip_hours.thickness": life, "trip_hours.stress": 2 * life if t < 0.008 else life,
            "margin.stress": t / 0.01, "seconds.fake": delay,
            "blas_threads": os.environ.get("OMP_NUM_THREADS")}


@pytest.fixture(autouse=True)
def _importable_runner(monkeypatch):
    path = os.environ.get("PYTHONPATH", "")
    monkeypatch.setenv("PYTHONPATH", str(HERE) + (os.pathsep + path if path else ""))
    monkeypatch.delenv("FLIGHTLIFE_TEST_DELAY_S", raising=False)


def sweep_file(tmp_path: Path, grid: str | None = None) -> Path:
    (tmp_path / "base.toml").write_text((CASES / "lx200.toml").read_text())
    p = tmp_path / "sweep.toml"
    p.write_text('base = "base.toml"\n[grid]\n' + (grid or (
        '"flight.pitch_m" = [0.15, 0.3]\n"operation.speed_rpm" = [200, 400]\n'
        '"flight.thickness_m" = [0.006, 0.01]\n"hardfacing.enabled" = [false, true]\n')))
    return p


#: columns that legitimately differ between runs (who ran it, when, how long)
VOLATILE = {"wall_s", "worker", "finished_utc", "seconds.fake"}


def stable(df):
    cols = sorted(c for c in df.columns if c not in VOLATILE)
    return df[cols].sort_values("design_id").reset_index(drop=True)


def check_against_closed_form(df, sweep):
    assert sorted(df["design_id"]) == sorted(d.design_id for d in sweep.designs)
    for _, r in df.iterrows():
        if r["flight.pitch_m"] == 0.3:
            assert (r["status"], r["error_type"], r["user_error"]) == ("error", "RuntimeError", 0)
            assert r["error"] == "Gmsh: could not mesh the helicoid at pitch 0.3 (second line)"
            assert math.isnan(r["life_hours"])
        elif r["operation.speed_rpm"] == 400.0:
            assert (r["status"], r["error_type"], r["user_error"]) == ("error", "FakeUserError", 1)
            assert r["error"] == "operation.speed_rpm = 400.0: allowed below 400 in this fake"
        else:
            assert r["status"] == "ok" and pd.isna(r["error"])
            assert r["life_hours"] == pytest.approx(expected_life_hours(
                r["operation.speed_rpm"], r["flight.pitch_m"], r["flight.thickness_m"],
                bool(r["hardfacing.enabled"])), rel=1e-15)


def test_serial_store_has_one_row_per_design_with_outputs_and_errors(tmp_path):
    sw = load_sweep(sweep_file(tmp_path))
    res = run_sweep(sw, tmp_path / "out", backend=Backend("serial"), runner=RUNNER, progress=False)
    assert (res.n_designs, res.n_run, res.n_ok, res.n_error, res.n_skipped) == (16, 16, 4, 12, 0)
    df = read_results(tmp_path / "out")
    assert len(df) == 16 and list(df["seq"]) == list(range(16))
    check_against_closed_form(df, sw)
    ok = df[df.status == "ok"]
    assert set(ok["governing_criterion"]) == {"thickness", "stress"}
    # the stored throughput is the estimate of each design's case (checked itself in test_sweep_spec)
    by_id = {d.design_id: throughput_kg_per_s(d.case) for d in sw.designs}
    assert all(r.throughput_kg_per_s == by_id[r.design_id] for r in df.itertuples())


def test_existing_store_needs_resume_and_resume_runs_nothing_twice(tmp_path, capsys):
    sf = sweep_file(tmp_path)
    out = tmp_path / "out"
    # 12 of the 16 designs fail on purpose: exit 3 (issue 15; it was 0)
    assert main(["sweep", str(sf), "--out", str(out), "--executor", "serial", "--runner", RUNNER,
                 "--quiet"]) == 3
    assert "12 of 16 designs failed" in capsys.readouterr().err
    before = read_results(out)
    assert main(["sweep", str(sf), "--out", str(out), "--executor", "serial", "--runner", RUNNER,
                 "--quiet"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("flightlife: error: --out = ") and "--resume" in err and "\n" not in err
    res = run_sweep(load_sweep(sf), out, backend=Backend("serial"), runner=RUNNER, resume=True,
                    progress=False)
    assert (res.n_run, res.n_skipped) == (0, 16)
    assert stable(read_results(out)).equals(stable(before))
    # retrying errors runs exactly the 12 failed designs again
    res = run_sweep(load_sweep(sf), out, backend=Backend("serial"), runner=RUNNER, resume=True,
                    retry_errors=True, progress=False)
    assert (res.n_run, res.n_error) == (12, 12)
    # extending the grid runs only the new designs; removing designs is refused
    sf.write_text(sf.read_text().replace("[false, true]", "[false, true]\n\"operation.fill\" = [0.8, 0.4]"))
    res = run_sweep(load_sweep(sf), out, backend=Backend("serial"), runner=RUNNER, resume=True,
                    progress=False)
    assert (res.n_run, res.n_skipped) == (16, 16)
    sf.write_text(sf.read_text().replace("[0.8, 0.4]", "[0.4]"))
    assert main(["sweep", str(sf), "--out", str(out), "--executor", "serial", "--runner", RUNNER,
                 "--resume", "--quiet"]) == 2
    assert "holds 16 designs that are not in sweep.toml" in capsys.readouterr().err


def test_one_sweep_per_store_at_a_time(tmp_path):
    from cases.input.errors import CaseError
    from cases.sweep import store

    sw = load_sweep(sweep_file(tmp_path))
    out = tmp_path / "out"
    run_sweep(sw, out, backend=Backend("serial"), runner=RUNNER, progress=False)
    held = store.lock(out)  # as a running sweep holds it
    try:
        with pytest.raises(CaseError, match=r"another sweep is running on this store"):
            run_sweep(sw, out, backend=Backend("serial"), runner=RUNNER, resume=True, progress=False)
    finally:
        held.close()
    assert run_sweep(sw, out, backend=Backend("serial"), runner=RUNNER, resume=True,
                     progress=False).n_skipped == 16


@pytest.mark.slow
def test_local_cluster_and_processes_match_serial_and_pin_blas(tmp_path, deadline):
    sw = load_sweep(sweep_file(tmp_path))
    run_sweep(sw, tmp_path / "serial", backend=Backend("serial"), runner=RUNNER, progress=False)
    run_sweep(sw, tmp_path / "dask", backend=Backend("dask", workers=2), runner=RUNNER, progress=False)
    run_sweep(sw, tmp_path / "proc", backend=Backend("processes", workers=2), runner=RUNNER, progress=False)
    serial, dask, proc = (read_results(tmp_path / n) for n in ("serial", "dask", "proc"))
    ok = lambda df: df[df.status == "ok"]  # noqa: E731
    # the workers ran with their BLAS pools pinned to one thread, in two processes each
    for df in (dask, proc):
        assert set(ok(df)["blas_threads"]) == {"1"}
        assert df["worker"].nunique() == 2
    s = stable(serial).drop(columns="blas_threads")
    assert stable(dask).drop(columns="blas_threads").equals(s)
    assert stable(proc).drop(columns="blas_threads").equals(s)


@pytest.mark.slow
def test_a_design_that_kills_its_dask_worker_is_recorded_and_the_sweep_goes_on(tmp_path, monkeypatch, deadline):
    import dask

    monkeypatch.setenv("FLIGHTLIFE_TEST_CRASH", "1")
    # in this order: pitch 0.35 crashes, 0.15, 0.2 and 0.25 are good
    sw = load_sweep(sweep_file(tmp_path, '"flight.pitch_m" = [0.35, 0.15, 0.2, 0.25]\n'))
    # the LocalCluster's scheduler runs in this process: give up on a design after 1 retry; one worker, one
    # thread, two designs assigned to it (worker-saturation 1.1: the one running and the next, in sweep order,
    # queued behind it); the crash waits for the design behind it, so both times the crashing design kills
    # its worker, the good design queued behind it (0.15) is killed too and Dask ends both as KilledWorker
    config = {"distributed.scheduler.allowed-failures": 1, "distributed.scheduler.worker-saturation": 1.1}
    with dask.config.set(config):
        res = run_sweep(sw, tmp_path / "out", backend=Backend("dask", workers=1), runner=RUNNER,
                        progress=False)
    df = read_results(tmp_path / "out")
    assert (res.n_run, res.n_ok, res.n_error) == (4, 3, 1), df[["label", "status", "error"]].to_string()
    bad = df[df["flight.pitch_m"] == 0.35]
    assert set(bad["error_type"]) == {"KilledWorker"} and set(bad["user_error"]) == {0}
    assert all(e.startswith("a worker process died running this design (a crash, e.g. in Gmsh), and so did "
                            "its rerun alone in a fresh process (exit code 3): Attempted to run task")
               for e in bad["error"])
    good = df[df["flight.pitch_m"] != 0.35]
    assert set(good["status"]) == {"ok"}
    case = {d.design_id: d.case for d in sw.designs}
    for _, r in good.iterrows():
        c = case[r["design_id"]]
        assert r["life_hours"] == pytest.approx(expected_life_hours(
            c["operation.speed_rpm"], c["flight.pitch_m"], c["flight.thickness_m"], c["hardfacing.enabled"]),
            rel=1e-15)
    # the designs queued behind a crash were rerun alone and say so; the others ran once on Dask
    rerun = "rerun alone in a fresh process, its Dask workers having died while it was assigned to them"
    assert set(bad["rerun"]) == {f"{rerun}: died (exit code 3)"}
    assert list(good.loc[good["flight.pitch_m"] == 0.15, "rerun"]) == [f"{rerun}: ok"]
    assert good.loc[good["flight.pitch_m"] != 0.15, "rerun"].isna().all()
    # retried without the crash, the killed design is ok and loses its rerun's note; the rest is kept
    monkeypatch.delenv("FLIGHTLIFE_TEST_CRASH")
    res = run_sweep(sw, tmp_path / "out", backend=Backend("serial"), runner=RUNNER, resume=True,
                    retry_errors=True, progress=False)
    assert (res.n_run, res.n_ok, res.n_skipped) == (1, 1, 3)
    again = read_results(tmp_path / "out").set_index("design_id")
    assert set(again["status"]) == {"ok"} and again.loc[bad["design_id"], "rerun"].isna().all()
    assert again.loc[good["design_id"], "rerun"].equals(good.set_index("design_id")["rerun"])


def test_a_rerun_alone_reports_its_crash_and_is_ended_when_the_sweep_stops(tmp_path, monkeypatch):
    from cases.sweep.backends import RERUN, Alone

    monkeypatch.setenv("FLIGHTLIFE_TEST_CRASH", "1")
    sw = load_sweep(sweep_file(tmp_path, '"flight.pitch_m" = [0.35, 0.15]\n'))
    crash, good = ({"design_id": d.design_id, "case": d.case.to_dict(), "source": d.case.source,
                    "runner": RUNNER} for d in sw.designs)
    alone = Alone()
    alone.add(crash, "KilledWorker text")
    alone.add(good, "KilledWorker text")  # waits for the first: one rerun at a time
    rows = []
    end = time.monotonic() + 60
    while alone.busy and time.monotonic() < end:
        alone.wait(0.1)
        rows += list(alone.finished())
    assert [r["design_id"] for r in rows] == [crash["design_id"], good["design_id"]]
    assert rows[0]["error"].endswith("and so did its rerun alone in a fresh process (exit code 3): KilledWorker text")
    assert (rows[1]["status"], rows[1]["rerun"]) == ("ok", f"{RERUN}: ok")
    assert rows[1]["life_hours"] == pytest.approx(expected_life_hours(280.0, 0.15, 0.008, False), rel=1e-15)
    # a sweep stopped (Ctrl-C) while a rerun runs ends that process at once; its design yields no row
    monkeypatch.setenv("FLIGHTLIFE_TEST_DELAY_S", "60")
    alone.add(good, "KilledWorker text")
    proc = alone._proc
    t0 = time.monotonic()
    alone.close()
    assert not proc.is_alive() and proc.exitcode == -signal.SIGKILL and time.monotonic() - t0 < 5
    assert not alone.busy and list(alone.finished()) == []


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _stop(proc: subprocess.Popen) -> None:
    if proc.poll() is None:
        proc.send_signal(signal.SIGINT)
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait(timeout=10)


class _Alarm(Exception):
    pass


@pytest.fixture
def deadline():
    """Fail (not hang) a test that talks to other processes: a hard bound of 120 s."""
    def _raise(signum, frame):
        raise _Alarm("test took longer than its 120 s bound")
    old = signal.signal(signal.SIGALRM, _raise)
    signal.alarm(120)
    yield
    signal.alarm(0)
    signal.signal(signal.SIGALRM, old)


@pytest.mark.slow
def test_separately_launched_scheduler_and_worker(tmp_path, deadline):
    from distributed import Client

    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    quiet = {"stdout": subprocess.DEVNULL, "stderr": subprocess.DEVNULL, "env": dict(os.environ)}
    sched = subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_scheduler", "--host", "127.0.0.1",
                              "--port", str(port), "--no-dashboard", "--no-show"], **quiet)
    worker = None
    try:
        worker = subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_worker", address,
                                   "--nworkers", "1", "--nthreads", "2", "--no-dashboard",
                                   "--host", "127.0.0.1"], **quiet)
        with Client(address, timeout=30) as c:
            c.wait_for_workers(1, timeout=60)
        sw = load_sweep(sweep_file(tmp_path))
        run_sweep(sw, tmp_path / "serial", backend=Backend("serial"), runner=RUNNER, progress=False)
        res = run_sweep(sw, tmp_path / "remote", backend=Backend("dask", scheduler=address,
                                                                 connect_timeout_s=20),
                        runner=RUNNER, progress=False)
        assert (res.n_run, res.n_ok) == (16, 4)
        remote = read_results(tmp_path / "remote")
        assert set(remote[remote.status == "ok"]["blas_threads"]) == {"1"}  # the nanny pins them
        assert remote["worker"].nunique() == 1  # one worker process, two threads, one design at a time
        assert stable(remote).drop(columns="blas_threads").equals(
            stable(read_results(tmp_path / "serial")).drop(columns="blas_threads"))
    finally:
        if worker is not None:
            _stop(worker)
        _stop(sched)


def _finished_count(path: Path) -> int:
    """Designs no longer pending in a store that another process is writing (0 if none yet)."""
    import sqlite3

    if not path.exists():
        return 0
    try:
        with closing(sqlite3.connect(str(path), timeout=5)) as conn:
            return conn.execute("SELECT COUNT(*) FROM designs WHERE status != 'pending'").fetchone()[0]
    except sqlite3.OperationalError:  # the table is not created yet
        return 0


@pytest.mark.slow
@pytest.mark.parametrize("executor", ["dask", "processes"])
def test_sigkill_mid_run_then_resume_gives_every_design_once(tmp_path, deadline, executor):
    sf = sweep_file(tmp_path, '"flight.thickness_m" = [0.006, 0.007, 0.008, 0.009]\n'
                              '"operation.speed_rpm" = [100, 150, 200, 250, 300]\n')
    out = tmp_path / "out"
    env = dict(os.environ, FLIGHTLIFE_TEST_DELAY_S="0.25")
    cmd = [sys.executable, "-m", "cases.cli", "sweep", str(sf), "--out", str(out), "--runner", RUNNER,
           "--executor", executor, "--workers", "2", "--quiet", "--no-plots"]
    proc = subprocess.Popen(cmd, env=env, start_new_session=True,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    try:
        deadline = time.monotonic() + 60
        done = 0
        while time.monotonic() < deadline and done < 4 and proc.poll() is None:
            time.sleep(0.05)
            done = _finished_count(out / "results.sqlite")
        state = f"done={done}, exit={proc.poll()}"
        assert proc.poll() is None and 4 <= done < 20, f"could not kill the sweep mid-run ({state})"
    finally:
        os.killpg(proc.pid, signal.SIGKILL)  # the sweep and its worker processes
        proc.wait(timeout=10)
    killed = read_results(out)
    finished = set(killed.loc[killed.status != "pending", "design_id"])
    assert len(killed) == 20 and len(finished) >= 4
    res = run_sweep(load_sweep(sf), out, backend=Backend("processes", workers=2), runner=RUNNER,
                    resume=True, progress=False)
    assert res.n_run == 20 - len(finished) and res.n_skipped == len(finished)
    df = read_results(out)
    assert len(df) == 20 and df["design_id"].is_unique and set(df["status"]) == {"ok"}
    # rows finished before the kill were kept, not run again
    assert set(killed.loc[killed.status != "pending", "finished_utc"]) <= set(df["finished_utc"])
    for _, r in df.iterrows():
        assert r["life_hours"] == pytest.approx(expected_life_hours(
            r["operation.speed_rpm"], 0.15, r["flight.thickness_m"], False), rel=1e-15)


@pytest.mark.parametrize("extra, match", [
    (["--scheduler", "tcp://127.0.0.1:1", "--connect-timeout-s", "0.5"],
     r"^flightlife: error: --scheduler = 'tcp://127.0.0.1:1': no Dask scheduler answered within 0.5 s"),
    (["--scheduler", "127.0.0.1:8786"],
     r"^flightlife: error: --scheduler = '127.0.0.1:8786': allowed tcp://HOST:PORT"),
    (["--scheduler", "tcp://127.0.0.1:70000"], r"PORT in \[1, 65535\]"),
    (["--workers", "0"], r"^flightlife: error: --workers = 0: allowed a whole number >= 1$"),
    (["--map", "flight.pitch_m,bulk.shell_friction"], r"^flightlife: error: --map = "),
    (["--retry-errors"], r"^flightlife: error: --retry-errors: allowed only with --resume$"),
    (["--executor", "processes", "--scheduler", "tcp://127.0.0.1:8786"],
     r"^flightlife: error: --executor = 'processes': allowed only 'dask' with --scheduler$"),
])
def test_bad_cli_inputs_are_one_line_exit_2_and_write_nothing(tmp_path, capsys, extra, match):
    out = tmp_path / "out"
    code = main(["sweep", str(sweep_file(tmp_path)), "--out", str(out), "--runner", RUNNER, *extra])
    err = capsys.readouterr().err.strip()
    assert code == 2 and "\n" not in err
    assert __import__("re").search(match, err), err
    assert not out.exists()


def test_bad_sweep_file_via_cli_is_one_line_exit_2(tmp_path, capsys):
    sf = sweep_file(tmp_path, '"operation.speed_rpm" = []\n')
    assert main(["sweep", str(sf), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert err.startswith('flightlife: error: sweep.toml: grid."operation.speed_rpm" = []: allowed a non-empty list')


def test_cli_writes_plots_and_summary(tmp_path, capsys):
    sf = sweep_file(tmp_path, '"flight.pitch_m" = [0.15, 0.2]\n"operation.speed_rpm" = [200, 250, 300]\n'
                              '"flight.thickness_m" = [0.006, 0.01]\n')
    out = tmp_path / "out"
    assert main(["sweep", str(sf), "--out", str(out), "--executor", "serial", "--runner", RUNNER,
                 "--map", "operation.speed_rpm,flight.thickness_m"]) == 0
    err = capsys.readouterr().err
    assert "12 designs: 12 run (12 ok, 0 errors), 0 already done" in err
    pngs = sorted(p.name for p in out.glob("*.png"))
    assert pngs == ["life_map.png", "life_vs_flight-pitch_m.png", "life_vs_flight-thickness_m.png",
                    "life_vs_operation-speed_rpm.png", "pareto_throughput_life.png"]
    assert all((out / p).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" for p in pngs)


def test_latin_hypercube_sweep_via_cli_quiet_writes_scatter_map_and_nothing_on_stderr(tmp_path, capsys):
    (tmp_path / "base.toml").write_text((CASES / "lx200.toml").read_text())
    sf = tmp_path / "lhs.toml"
    sf.write_text('base = "base.toml"\n[grid]\n"hardfacing.enabled" = [false, true]\n'
                  '[lhs]\nsamples = 9\nseed = 7\n[lhs.ranges]\n"flight.pitch_m" = [0.1, 0.25]\n'
                  '"flight.thickness_m" = [0.006, 0.01]\n')
    out = tmp_path / "out"
    # scattered (pitch, thickness) pairs: the map is a scatter coloured by life
    assert main(["sweep", str(sf), "--out", str(out), "--executor", "serial", "--runner", RUNNER,
                 "--quiet", "--map", "flight.pitch_m,flight.thickness_m"]) == 0
    assert capsys.readouterr().err == ""
    df = read_results(out)
    assert len(df) == 18 and set(df["status"]) == {"ok"}
    assert sorted(p.name for p in out.glob("*.png")) == [
        "life_map.png", "life_vs_flight-pitch_m.png", "life_vs_flight-thickness_m.png",
        "life_vs_hardfacing-enabled.png", "pareto_throughput_life.png"]
