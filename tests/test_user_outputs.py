"""Outputs and set-up as a user meets them (issue 15, parts D and E)."""

import csv
import fcntl
import json
import os
import re
import subprocess
import sys
import time
from importlib.metadata import version
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
LX200 = str(ROOT / "cases" / "lx200.toml")


def test_version_option():
    proc = subprocess.run([sys.executable, "-m", "cases.cli", "--version"], capture_output=True, text=True, cwd=ROOT)
    assert proc.returncode == 0 and proc.stdout.strip() == f"flightlife {version('flightlife')}"


@pytest.fixture(scope="module")
def life_run(tmp_path_factory):
    """The default case's life with outputs, run as a user runs it (a subprocess, no display)."""
    out = tmp_path_factory.mktemp("life") / "lx200"
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    proc = subprocess.run([sys.executable, "-m", "cases.cli", "life", LX200, "--out", str(out), "-q"],
                          capture_output=True, text=True, cwd=ROOT, env=env, timeout=600)
    assert proc.returncode == 0, proc.stderr
    return out, proc


@pytest.mark.slow
def test_no_vtk_x_server_warning_headless(life_run):
    _, proc = life_run
    assert "bad X server" not in proc.stderr and proc.stderr.strip() == ""  # today: a VTK warning


@pytest.mark.slow
def test_summary_history_vtu_and_pvd_agree(life_run):
    out, proc = life_run
    summary = json.loads((out / "summary.json").read_text())
    rows = list(csv.DictReader(open(out / "history.csv")))
    assert summary["steps"] == len(rows)
    # issue 24 item 4: the outputs run the solves the life needs, no more (the README's "5 solves")
    quiet = subprocess.run([sys.executable, "-m", "cases.cli", "life", LX200, "--no-output", "--json"],
                           capture_output=True, text=True, cwd=ROOT, timeout=600)
    alone = json.loads(quiet.stdout)
    assert summary["structural_solves"] == alone["structural_solves"] and summary["life_hours"] == alone["life_hours"]
    assert summary["scene_solves"] == alone["scene_solves"]  # before issue 24 item 4: 24 operating solves with outputs
    # a .vtu for every solved row of history.csv, named by its row, none for the others
    solved = [i for i, r in enumerate(rows) if r["solved_operating"] == "1"]
    vtus = sorted((out / "steps").glob("step_*.vtu"))
    assert [v.name for v in vtus] == [f"step_{i:04d}.vtu" for i in solved]
    assert 2 <= len(solved) <= summary["scene_solves"]["operating"] < len(rows)
    pvd = (out / "flight.pvd").read_text()
    times = [float(t) for t in re.findall(r'timestep="([^"]+)"', pvd)]
    files = re.findall(r'file="([^"]+)"', pvd)
    assert files == [f"steps/{v.name}" for v in vtus] and all(b > a for a, b in zip(times, times[1:]))
    assert times == [float(rows[i]["hours"]) for i in solved]
    # a row without a solve has no structural value; its wear state and geometric margins are there
    for r in rows:
        own = r["solved_operating"] == "1"
        assert all((r[c] != "") == own for c in ("weld_stress_pa", "tip_deflection_m", "margin_weld_stress"))
        assert r["min_thickness_normal_m"] and r["margin_thickness"] and r["margin_edge_recession"]
    # the solver that ran and the package version
    assert summary["solver"] in ("pardiso", "cholmod", "scipy")
    assert summary["version"] == version("flightlife") == summary["versions"]["flightlife"]
    # the governing trip is a solved row of the history (flight_3d.png shows that state)
    # (solved in the governing criterion's scene: the jam's by default since issue 24)
    gov_scene = summary["criteria"][summary["governing_criterion"]]["scene"]
    at_life = [r for r in rows if abs(float(r["hours"]) - summary["life_hours"]) < 1e-9]
    assert at_life and at_life[0][f"solved_{gov_scene}"] == "1"


@pytest.mark.slow
def test_vtu_fields_agree_with_history_or_the_difference_is_named(life_run):
    import meshio

    out, _ = life_run
    rows = list(csv.DictReader(open(out / "history.csv")))
    solved = [i for i, r in enumerate(rows) if r["solved_operating"] == "1"]
    pvd = (out / "flight.pvd").read_text()
    assert "max_von_mises_pa" in pvd and "effective_outer_radius_m" in pvd  # named in the series' note
    assert "a row without a solve has no file" in pvd
    for i in (solved[0], solved[len(solved) // 2], solved[-1]):
        m = meshio.read(out / "steps" / f"step_{i:04d}.vtu")
        vm = float(m.point_data["von_mises_pa"].max())
        hist = float(rows[i]["max_von_mises_pa"])
        assert 0.95 * hist <= vm <= hist * (1 + 1e-9)  # the nodal average: below, and close
        r = float(np.hypot(m.points[:, 0], m.points[:, 1]).max())
        assert r <= float(rows[i]["effective_outer_radius_m"]) + 1e-12


@pytest.mark.slow
def test_pictures(life_run):
    out, _ = life_run
    for name in ("margins.png", "flight_3d.png", "thickness.png"):
        assert (out / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def _capture_figures(monkeypatch):
    import matplotlib.figure

    figs = []
    monkeypatch.setattr(matplotlib.figure.Figure, "savefig", lambda self, *a, **k: figs.append(self))
    return figs


def _prediction(overrides=()):
    from cases.life import predict_life
    from cases.input.loader import load_case

    return predict_life(load_case(LX200, list(overrides)))


@pytest.mark.slow
def test_margins_plot_shows_every_margin_um_labelled_trips_and_a_title(monkeypatch, tmp_path):
    from cases.report.life import plot_margins

    pred = _prediction(["jam.enabled=false", "life.locate_all_trips=true"])  # run on past the life, to -1
    figs = _capture_figures(monkeypatch)
    plot_margins(pred, tmp_path / "m.png")
    ax1, ax2, ax1b = figs[0].axes
    lowest = min(min(s.margins.values()) for s in pred.history)
    assert lowest <= -1.0 + 1e-9 and ax2.get_ylim()[0] < lowest  # today clipped at -0.5
    assert "um" in ax1b.get_ylabel()
    assert ax1.get_title()
    labels = {t.get_text() for t in ax2.texts}
    for c in pred.criteria.values():
        if c.trip_hours is not None:
            assert f"{c.name} trips, {c.trip_hours:,.0f} h" in labels
    # the allowable (156.7 MPa) would flatten 1-2 MPa curves: it is named, not drawn
    top = max(max(s.weld_stress_pa, s.max_von_mises_pa) for s in pred.history) / 1e6
    assert ax1.get_ylim()[1] < 3 * top
    assert any("allowable" in t.get_text() for t in ax1.get_legend().get_texts())


def test_colour_bar_range_is_round():
    from cases.report.flight_view import round_range as _round_range

    for lo, hi in ((0.0123, 1.4067), (0.3, 7.9), (120.0, 134.0)):
        a, b, n = _round_range(lo, hi)
        step = (b - a) / (n - 1)
        assert a <= lo and b >= hi and 3 <= n <= 6
        mant = step / 10 ** np.floor(np.log10(step))
        assert any(abs(mant - k) < 1e-9 for k in (1, 2, 2.5, 5)), step
        assert abs(a / step - round(a / step)) < 1e-9


def test_life_map_one_format_and_readable_labels(monkeypatch, tmp_path):
    import pandas as pd

    from cases.report.sweep_plots import life_map

    df = pd.DataFrame({"a": [1, 1, 2, 2], "b": [10, 20, 10, 20], "life_hours": [87.4, 1234.5, 98765.4, 5000.0]})
    figs = _capture_figures(monkeypatch)
    life_map(df, "a", "b", tmp_path / "m.png")
    ax = figs[0].axes[0]
    texts = ax.texts
    assert sorted(t.get_text() for t in texts) == sorted(["87", "1,234", "98,765", "5,000"])  # today: 87.4, 1.23e+03
    img = ax.images[0]
    for t in texts:
        v = float(t.get_text().replace(",", ""))
        r, g, b, _ = img.cmap(img.norm(v))
        light = 0.299 * r + 0.587 * g + 0.114 * b > 0.5
        assert t.get_color() == ("k" if light else "w")


# ---------------------------------------------------------------- set-up
def _wait(lock: Path, timeout_s: str):
    env = dict(os.environ, APT_LOCK_FILES=str(lock), APT_LOCK_TIMEOUT_S=timeout_s)
    return subprocess.Popen(["bash", str(ROOT / "scripts" / "wait-apt-lock.sh")], env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def test_install_script_waits_for_the_package_manager_lock(tmp_path):
    lock = tmp_path / "lock-frontend"
    lock.write_text("")
    assert _wait(lock, "5").wait(timeout=30) == 0  # free: at once
    fd = os.open(lock, os.O_RDWR)
    fcntl.lockf(fd, fcntl.LOCK_EX)  # as apt holds it
    try:
        proc = _wait(lock, "1")
        _, err = proc.communicate(timeout=60)
        assert proc.returncode == 1  # today: no wait at all, apt fails at once
        lines = err.strip().splitlines()
        assert lines[0].startswith("install-system-deps: waiting for the package manager's lock")
        assert lines[-1].startswith("install-system-deps: gave up after 1 s") and str(lock) in lines[-1]
        proc = _wait(lock, "60")
        time.sleep(1.5)
    finally:
        os.close(fd)  # the other apt finishes
    assert proc.wait(timeout=30) == 0
    script = (ROOT / "scripts" / "install-system-deps.sh").read_text()
    assert "wait-apt-lock.sh" in script and "DPkg::Lock::Timeout" in script
