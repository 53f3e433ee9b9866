"""End to end with the real runner (cases.life:run_design) on small real sweeps."""

from __future__ import annotations

import math
from pathlib import Path

import pandas as pd
import pytest

from cases.sweep import Backend, load_sweep, read_results, run_sweep

CASES = Path(__file__).resolve().parents[1] / "cases"
VOLATILE = {"wall_s", "worker", "finished_utc"}


def stable(df):
    cols = sorted(c for c in df.columns if c not in VOLATILE and not c.startswith("seconds."))
    return df[cols].sort_values("design_id").reset_index(drop=True)


@pytest.fixture(scope="module")
def table6(tmp_path_factory):
    """The paper's Table 6 sweep, run once on a LocalCluster of 2 workers."""
    out = tmp_path_factory.mktemp("table6")
    sweep = load_sweep(CASES / "sweep_edem_table6.toml")
    res = run_sweep(sweep, out, backend=Backend("dask", workers=2), progress=False)
    return sweep, res, read_results(out)


@pytest.mark.slow
def test_table6_on_dask_rows_are_the_runners_rows(table6):
    from cases.life import run_design

    sweep, res, df = table6
    assert (res.n_designs, res.n_run, res.n_ok) == (10, 10, 10)
    assert set(df["label"]) == {"1", "2", "3/8/9", "4", "5", "6", "7", "10", "11", "12"}
    # a row in the store is exactly what the runner returns for that case in this process
    for d in (sweep.designs[0], sweep.designs[4]):
        direct = run_design(d.case)
        row = df.set_index("design_id").loc[d.design_id]
        for k, v in direct.items():
            if k.startswith("seconds."):
                continue
            if v is None or (isinstance(v, float) and math.isnan(v)):
                assert pd.isna(row[k]), k
            elif isinstance(v, float):
                assert row[k] == pytest.approx(v, rel=1e-12), k
            else:
                assert row[k] == v, k


@pytest.mark.slow
def test_table6_speed_trend_and_the_critical_speed(table6):
    """Sect. 3.4.1: wear grows with speed, so life falls. With the default kinematics (issue 14:
    granular fluctuations, wear.fluctuation) there is no critical speed for the wear, so the
    120 rpm row wears too and lives longest; with the paper's model (model.kinematics = "paper")
    the bulk co-rotates below the critical speed and nothing slides (Eq. 5): no wear, no life."""
    from cases.input import adapters
    from cases.life import run_design
    from wear.kinematics import critical_speed_rpm

    sweep, _, df = table6
    life = dict(zip(df["label"], df["life_hours"]))
    by_speed = [life[c] for c in ("1", "2", "3/8/9", "4")]  # 120, 200, 280, 360 rpm
    assert by_speed[0] > by_speed[1] > by_speed[2] > by_speed[3] > 0
    case = sweep.designs[0].case.with_overrides({"model.kinematics": "paper"})  # 120 rpm
    n_crit = float(critical_speed_rpm(case["flight.outer_radius_m"], adapters.flight_geometry(case),
                                      adapters.bulk(case), adapters.kinematics(case)))
    assert 120.0 < n_crit < 200.0
    row = run_design(case)
    assert row["life_hours"] is None and "no sliding" in row["stop_reason"]


@pytest.mark.slow
def test_serial_matches_dask_and_an_inside_error_is_recorded(tmp_path, table6):
    sweep, _, dask_df = table6
    tmp = tmp_path / "s.toml"
    (tmp_path / "lx200.toml").write_text((CASES / "lx200.toml").read_text())
    # rows 1 and 5 of Table 6, and a flat annulus (pitch 0): the schema allows it, the wear
    # model does not, which only the run finds out
    tmp.write_text('base = "lx200.toml"\n'
                   '[[design]]\n"operation.speed_rpm" = 120.0\n"operation.fill" = 0.8\n"flight.pitch_m" = 0.15\n'
                   '[[design]]\n"operation.speed_rpm" = 280.0\n"operation.fill" = 0.2\n"flight.pitch_m" = 0.15\n'
                   '[[design]]\n"operation.speed_rpm" = 280.0\n"operation.fill" = 0.8\n"flight.pitch_m" = 0.0\n')
    small = load_sweep(tmp)
    res = run_sweep(small, tmp_path / "serial", backend=Backend("serial"), progress=False)
    assert (res.n_ok, res.n_error) == (2, 1)
    serial = read_results(tmp_path / "serial")
    bad = serial[serial["flight.pitch_m"] == 0.0].iloc[0]
    assert (bad["status"], bad["user_error"]) == ("error", 1)
    assert bad["error"].startswith("flight.pitch_m = 0.0: allowed (0, 5]")
    # the same designs on Dask (the Table 6 run) give identical rows
    ok = stable(serial[serial.status == "ok"]).set_index("design_id")
    same = stable(dask_df).set_index("design_id").loc[ok.index, ok.columns]
    # identical to the last few ulps: the serial run solves with the process's multi-threaded
    # PARDISO, the Dask workers with one thread (BLAS_ENV), and threaded sums may round differently
    a, b = same.drop(columns=["seq", "label"]), ok.drop(columns=["seq", "label"])
    num = [c for c in a.columns if pd.api.types.is_float_dtype(a[c]) and pd.api.types.is_float_dtype(b[c])]
    pd.testing.assert_frame_equal(a.drop(columns=num), b.drop(columns=num), check_exact=True, check_dtype=False)
    pd.testing.assert_frame_equal(a[num], b[num], check_exact=False, rtol=1e-13, atol=0.0, check_dtype=False)
