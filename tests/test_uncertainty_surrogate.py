"""The distribution's lives from anchors (issue 24 item 3), against full lives of the same samples.

- the geometric trips from the wear alone (``cases.uncertainty.wear_trips``) against the full life
  loop's (``predict_life``), for samples that move every key (one sharing another's wear intensity,
  scaled by the density): within the life tolerance;
- the default case (thickness-governed): the quantiles of the fitted distribution against the full
  lives of the same samples, to 0.5 % (the issue's target; measured ~1e-6: the geometric trips are exact);
- a case whose structural criterion governs, steeply (a tip deflection limit of 3 um): the fit's
  quantile error against full lives, and the error the output reports against it;
- the rows' trip times scale with the rate keys for every criterion the row has (the jam scene's too).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from cases.input.loader import load_case
from cases.life import predict_life
from cases.uncertainty.analysis import life_distribution
from cases.uncertainty.run import run_samples
from cases.uncertainty.scaling import scale_row
from cases.uncertainty.surrogate import quadratic_terms
from cases.uncertainty.wear_trips import wear_trips

ROOT = Path(__file__).resolve().parents[1]
LX200 = ROOT / "cases" / "lx200.toml"
QUANTILES = (0.05, 0.5, 0.95)
THICKNESS = "uncertainty_runners:thickness_life"
#: The operating scene alone, as these measurements were made: the jam scene (on by default since issue 24)
#: governs the default case, and its lives end at the life (every trip located only with this override)
OPERATING = ["jam.enabled=false"]


def _quantile_errors(got: np.ndarray, full: np.ndarray) -> list[float]:
    return [abs(float(np.quantile(got, p, method="inverted_cdf")) / float(np.quantile(full, p, method="inverted_cdf"))
                - 1.0) for p in QUANTILES]


def test_geometric_trips_from_the_wear_alone_are_the_life_loops():
    case = load_case(LX200, [*OPERATING, "life.locate_all_trips=true"]).deterministic()  # every geometric trip
    keys = ("operation.fill", "operation.speed_rpm", "flight.thickness_m", "bulk.density_kg_per_m3",
            "wear.coefficient")
    values = np.array([[0.72, 271.0, 0.0078, 1420.0, 4.0e-4], [0.88, 289.0, 0.0083, 1610.0, 5.5e-4],
                       [0.81, 280.0, 0.0080, 1500.0, 4.909e-4], [0.72, 271.0, 0.0082, 1580.0, 4.9e-4]])
    got = wear_trips(case, keys, values)
    # the last row shares the first's fill and speed: its intensity is the first's x 1580 / 1420, measured
    assert got.models == 3 and got.sharing_rel_error <= 1e-12
    tol = case["life.tolerance_hours"]
    for i, v in enumerate(values):
        pred = predict_life(case.with_overrides(dict(zip(keys, map(float, v)))))
        for c, t in got.trips.items():
            assert abs(t[i] - pred.criteria[c].trip_hours) <= tol, (i, c)


def test_quadratic_terms_reproduce_a_quadratic_exactly():
    rng = np.random.default_rng(0)
    z = rng.normal(size=(40, 3))
    y = 1.0 + z[:, 0] - 2 * z[:, 1] * z[:, 2] + 0.5 * z[:, 2] ** 2
    coef, *_ = np.linalg.lstsq(quadratic_terms(z), y, rcond=None)
    assert np.allclose(quadratic_terms(z) @ coef, y, atol=1e-12)


def _full_lives(case, dist, tmp_path) -> np.ndarray:
    out = run_samples(case, dist.design.keys, dist.design.a, tmp_path / "every")
    assert out["run"] == dist.design.n  # every sample its own life
    return np.array([r["life_hours"] for r in out["rows"]], dtype=float)


@pytest.mark.slow
def test_default_case_quantiles_agree_with_full_lives(tmp_path):
    case = load_case(LX200, OPERATING)
    dist = life_distribution(case, 48, seed=2, out_dir=tmp_path / "fit", lives="fitted")
    sur = dist.summary()["surrogate"]
    assert dist.cost["lives_run"] == sur["anchors"] + 1 < dist.design.n
    full = _full_lives(case, dist, tmp_path)
    assert max(_quantile_errors(dist.lives(), full)) <= 5e-3
    # thickness governs: the lives are the wear's own, exact to the life tolerance
    assert np.max(np.abs(dist.lives() - full)) <= case["life.tolerance_hours"]
    assert sur["life_error_estimate_rel"] <= 1e-4


@pytest.mark.slow
def test_structural_criterion_governing_error_is_measured_and_reported(tmp_path):
    """Tip deflection governs (its limit 3 um, 1.5x the new flight's), its trip a steep function of the load:
    the fit's quantile error here is several per cent, and the output's measured estimate says so (within a
    factor 3 of the error against full lives). The fit alone (lives='fit-only'; with the band's full lives the
    quantiles are exact: tests/test_uncertainty_bands.py)."""
    case = load_case(LX200, [*OPERATING, "failure.max_tip_deflection_m=3e-6"])
    dist = life_distribution(case, 48, seed=1, out_dir=tmp_path / "fit", lives="fit-only")
    assert dist.statistics["governing_share"].get("tip_deflection", 0.0) >= 0.5
    full = _full_lives(case, dist, tmp_path)
    measured = max(_quantile_errors(dist.lives(), full))
    reported = dist.summary()["surrogate"]["life_error_estimate_rel"]
    assert measured > 5e-3  # the fit misses the 0.5 % here ...
    assert reported > 5e-3 and measured / 3.0 <= reported <= 3.0 * measured  # ... and the output says so


def test_scale_row_scales_every_criterion_of_the_row():
    ref = {"trip_hours.thickness": 800.0, "trip_hours.jam_patch_stress": 600.0, "trip_hours.weld_stress": None,
           "margin.weld_stress": 0.98}
    row = scale_row(ref, 0.5, 1e5)
    assert row["governing_criterion"] == "jam_patch_stress" and row["life_hours"] == 300.0
    assert row["trip_hours.thickness"] == 400.0 and row["margin.weld_stress"] == 0.98



@pytest.mark.slow
def test_fitted_reruns_are_identical_for_the_same_seed(tmp_path):
    """Issue 24 item 5 on the fitted path: the anchors, the fit, its errors and the indices' intervals are the
    same for one seed (the thickness runner: the wear alone, fast)."""
    case = load_case(LX200)
    bodies = []
    for run in range(2):
        dist = life_distribution(case, 64, seed=4, out_dir=tmp_path / f"r{run}", lives="fitted", runner=THICKNESS)
        body = dist.summary()
        body["cost"].pop("seconds")
        bodies.append(body)
    assert bodies[0]["surrogate"]["anchors"] and bodies[0]["cost"]["lives_run"] < 64
    assert bodies[0] == bodies[1]


@pytest.mark.slow
def test_cli_lives_option_chooses_the_fit_or_every_life(capsys):
    import json

    from cases.cli import main

    bodies = {}
    for lives in ("fitted", "every"):
        argv = ["life", str(LX200), "--samples", "8", "--lives", lives, "--no-output", "--executor", "serial", "--json",
                "--set", *OPERATING]
        assert main(argv) == 0
        bodies[lives] = json.loads(capsys.readouterr().out)
    fit, every = bodies["fitted"], bodies["every"]
    assert fit["surrogate"]["anchors"] == 32 and fit["cost"]["lives_run"] == 33
    assert every["surrogate"] is None and every["cost"]["lives_run"] == 9  # 8 samples and the nominal
    for q in ("P5", "P50", "P95"):  # thickness governs: the fit's lives are the wear's own, exact
        a, b = fit["statistics"]["quantiles"][q]["hours"], every["statistics"]["quantiles"][q]["hours"]
        assert abs(a - b) <= 0.05
