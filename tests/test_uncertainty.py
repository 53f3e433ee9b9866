"""Life as a distribution (issue 12): the statistics against closed forms.

- only K uncertain and a thickness-governed life: life = life_nominal K_nominal / K, so each
  sampled quantile lies in the analytic quantile band p +- D (D the measured Kolmogorov
  distance of the QMC sample, <= 1 / N for N = 2^m), widened by the life tolerance;
- the time-scaling reuse against direct runs (its error <= life.tolerance_hours);
- Sobol' indices of the Ishigami function and of a linear model against their closed forms;
- the default case: first-order indices sum to <= 1 within their error, K dominates;
- a deterministic case gives a zero-width distribution equal to the plain life.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from cases.input.errors import CaseError
from cases.life import predict_life
from cases.input.loader import load_case
from cases.uncertainty.analysis import life_distribution, uncertain_keys
from cases.input.distributions import Uncertain
from cases.uncertainty.run import run_samples
from uncertainty_runners import thickness_life
from cases.uncertainty.sampling import make_design, marginal_error
from cases.uncertainty.statistics import sobol

ROOT = Path(__file__).resolve().parents[1]
LX200 = ROOT / "cases" / "lx200.toml"
K_ONLY = '[uncertainty]\n"wear.coefficient" = { dist = "lognormal", median = 3.685e-4, factor_95 = 3.0 }\n'
#: The thickness-governed default of these tests: the operating scene alone (the jam scene, on by default
#: since issue 24, governs lx200 earlier; its time scaling: test_time_scaling_error_stays_below_the_life_tolerance)
NO_JAM = "[jam]\nenabled = false\n"


def variant(tmp_path: Path, body: str, name: str = "v.toml") -> Path:
    p = tmp_path / name
    p.write_text(f'base = "{LX200.as_posix()}"\n{NO_JAM}{body}', encoding="utf-8")
    return p


@pytest.fixture(scope="module")
def nominal():
    return predict_life(load_case(LX200, ["jam.enabled=false"]))


def test_k_only_quantiles_are_the_analytic_transform(tmp_path, nominal):
    case = load_case(variant(tmp_path, K_ONLY))
    n = 256
    dist = life_distribution(case, n, seed=3, out_dir=tmp_path / "run")
    assert dist.cost["lives_run"] == 1  # every sample is the one reference life, scaled
    assert nominal.governing_criterion == "thickness"
    k = uncertain_keys(case)[0]
    d = marginal_error(dist.design.a_unit)
    assert d <= 1.0 / n + 1e-12  # a (0, m, 1)-net in every coordinate
    tol = case["life.tolerance_hours"]
    k0, life0 = case["wear.coefficient"], nominal.life_hours
    for name, p in (("P5", 0.05), ("P50", 0.5), ("P95", 0.95)):
        got = dist.statistics["quantiles"][name]["hours"]
        # life decreases with K: life quantile p is K's quantile 1 - p, within p +- D
        lo = life0 * k0 / float(k.ppf(min(1 - p + d, 1 - 1e-12))) - tol
        hi = life0 * k0 / float(k.ppf(max(1 - p - d, 0.0))) + tol
        assert lo <= got <= hi, (name, lo, got, hi)
        assert (hi - lo) / got < 0.1  # the band is narrow enough to catch a wrong transform
    assert dist.statistics["governing_share"] == {"thickness": 1.0}
    assert abs(dist.nominal["life_hours"] - life0) <= tol


@pytest.mark.parametrize("sets", [["jam.enabled=false", "life.locate_all_trips=true"], []],
                         ids=["operating, every trip", "default, jam governs"])
def test_time_scaling_error_stays_below_the_life_tolerance(tmp_path, sets):
    """Two samples of one geometry (K and H_v differ): one life runs; each sample's trip times
    equal a direct run at a 500x tighter tolerance within life.tolerance_hours: the operating
    scene's every trip, and the default's jam trip (its demands follow the worn state too)."""
    case = load_case(LX200, sets).deterministic()
    keys = ("wear.coefficient", "wear.hardness_pa")
    values = np.array([[2.0e-4, 2.6e9], [6.0e-4, 2.1e9]])
    out = run_samples(case, keys, values, tmp_path / "run")
    assert out["run"] == 1 and out["groups"] == 1
    tol = case["life.tolerance_hours"]
    for row, (k, h) in zip(out["rows"], values):
        direct = predict_life(case.with_overrides({"wear.coefficient": k, "wear.hardness_pa": h,
                                                   "life.tolerance_hours": tol / 500}))
        assert row["governing_criterion"] == direct.governing_criterion
        assert abs(row["life_hours"] - direct.life_hours) <= tol
        located = [c for c, r in direct.criteria.items() if r.trip_hours is not None]
        assert located == (["thickness", "edge_recession"] if sets else ["jam_patch_stress"])
        for c in located:
            assert abs(row[f"trip_hours.{c}"] - direct.criteria[c].trip_hours) <= tol


def test_deterministic_case_gives_a_zero_width_distribution(tmp_path, nominal):
    case = load_case(variant(tmp_path, "[uncertainty]\n"))
    assert uncertain_keys(case) == ()
    dist = life_distribution(case, 8, out_dir=tmp_path / "run", by_hours=[nominal.life_hours])
    lives = dist.lives()
    assert lives.size == 8 and np.ptp(lives) == 0.0
    assert lives[0] == pytest.approx(nominal.life_hours, rel=1e-12)
    assert dist.statistics["spread"] == 0.0
    assert dist.statistics["p_fail_by"][f"{nominal.life_hours:g}"] == 1.0
    lo, hi = dist.statistics["p_fail_by_ci95"][f"{nominal.life_hours:g}"]
    assert hi == 1.0 and lo == pytest.approx(0.025 ** (1 / 8))  # Clopper-Pearson, 8 of 8
    assert dist.sensitivity is None and dist.cost["lives_run"] == 1


def _uniform(name: str, lo: float, hi: float) -> Uncertain:
    return Uncertain(key=name, dist="uniform", params=(("lo", lo), ("hi", hi)), lo=-math.inf, hi=math.inf)


def _indices(f, unc, n=2048, seed=1):
    des = make_design(tuple(unc), n, seed, n)
    d = len(unc)
    return sobol(f(des.a), f(des.b), np.stack([f(des.ab[i]) for i in range(d)]), des.keys, seed)


def test_sobol_indices_of_ishigami_within_their_intervals():
    a, b = 7.0, 0.1

    def ishigami(x):
        return np.sin(x[:, 0]) + a * np.sin(x[:, 1]) ** 2 + b * x[:, 2] ** 4 * np.sin(x[:, 0])

    # closed form (Ishigami & Homma 1990; Saltelli et al. 2008, Sect. 4.9)
    v = a ** 2 / 8 + b * math.pi ** 4 / 5 + b ** 2 * math.pi ** 8 / 18 + 0.5
    v1 = 0.5 * (1 + b * math.pi ** 4 / 5) ** 2
    v2 = a ** 2 / 8
    v13 = b ** 2 * math.pi ** 8 * (1 / 18 - 1 / 50)
    want = {"x1": (v1 / v, (v1 + v13) / v), "x2": (v2 / v, v2 / v), "x3": (0.0, v13 / v)}
    res = _indices(ishigami, [_uniform(k, -math.pi, math.pi) for k in want])
    for k, (s1, st) in want.items():
        got = res["indices"][k]
        assert got["first_ci"][0] <= s1 <= got["first_ci"][1], (k, got)
        assert got["total_ci"][0] <= st <= got["total_ci"][1], (k, got)
        assert got["first_ci"][1] - got["first_ci"][0] < 0.2 and got["total_ci"][1] - got["total_ci"][0] < 0.2


def test_sobol_indices_of_a_linear_model():
    coef = np.array([1.0, 2.0, 3.0])
    res = _indices(lambda x: x @ coef, [_uniform(f"x{i}", 0.0, 1.0) for i in range(3)], n=1024)
    for i, c in enumerate(coef):  # S_i = ST_i = c_i^2 / sum c^2 (no interactions)
        got = res["indices"][f"x{i}"]
        want = c ** 2 / np.sum(coef ** 2)
        assert got["first_ci"][0] <= want <= got["first_ci"][1]
        assert got["total_ci"][0] <= want <= got["total_ci"][1]
        assert abs(got["first"] - want) < 0.05


def test_thickness_runner_is_the_operating_scenes_life(nominal):
    assert thickness_life(load_case(LX200))["life_hours"] == pytest.approx(nominal.life_hours, abs=0.05)


@pytest.mark.slow
def test_default_case_first_order_sum_and_k_dominates(tmp_path):
    """The default case's distributions (cases/lx200.toml), with the thickness runner (the
    default case is thickness-governed, test above)."""
    case = load_case(LX200)
    dist = life_distribution(case, 256, seed=0, out_dir=tmp_path / "run",
                             runner="uncertainty_runners:thickness_life", n_sobol=64)
    idx = dist.sensitivity["indices"]
    half = [0.5 * (v["first_ci"][1] - v["first_ci"][0]) for v in idx.values()]
    assert dist.sensitivity["sum_first"] <= 1.0 + math.sqrt(sum(h * h for h in half))
    k = idx["wear.coefficient"]
    others = [v for key, v in idx.items() if key != "wear.coefficient"]
    assert all(k["total_ci"][0] > v["total_ci"][1] for v in others)
    assert all(k["first"] > v["first_ci"][1] for v in others)
    assert k["first_ci"][0] > 0.5


@pytest.mark.parametrize("body, match", [
    ('"wear.coefficient" = { dist = "weibull", median = 1e-4 }', r'dist = .weibull.: allowed one of'),
    ('"wear.coefficient" = { dist = "lognormal", median = 2.0, factor_95 = 3 }', r'median = 2.0: allowed \(0, 1\]'),
    ('"operation.fill" = { dist = "uniform", lo = 0.5, hi = 1.5 }', r'hi = 1.5: allowed \(0, 1\]'),
    ('"operation.fill" = { dist = "normal", mean = 0.8, sd = 0 }', r"sd = 0.0: allowed > 0"),
    ('"mesh.radial_elements" = { dist = "normal", sd = 1 }', r"allowed only number"),
    ('"wear.nope" = { dist = "normal", sd = 1 }', r"unknown key"),
    ('"wear.coefficient" = { dist = "normal", mean = 1e-4, sd = 1e-5, scale = 2 }', r"unknown parameter"),
])
def test_bad_uncertainty_tables(tmp_path, body, match):
    p = variant(tmp_path, f"[uncertainty]\n{body}\n")
    with pytest.raises(CaseError, match=match):
        load_case(p)


def test_samples_below_two_refused():
    case = load_case(LX200)
    with pytest.raises(CaseError, match=r"--samples = 1: allowed a whole number >= 2"):
        make_design(uncertain_keys(case), 1)


@pytest.mark.parametrize("body, args, match", [
    ('[uncertainty]\n"wear.coefficient" = { dist = "cauchy" }\n', ["--samples", "8"], r"dist = 'cauchy'"),
    ('[uncertainty]\n"operation.fill" = { dist = "uniform", lo = 0.5, hi = 1.2 }\n', ["--samples", "8"],
     r"hi = 1.2: allowed \(0, 1\]"),
    (K_ONLY, ["--samples", "1"], r"--samples = 1: allowed a whole number >= 2"),
    (K_ONLY, ["--samples", "8", "--inspection", "INSP"], r"after 700 h: allowed at most 0.0072"),
])
def test_bad_input_is_one_line_exit_2_nothing_written(tmp_path, capsys, body, args, match):
    from cases.cli import main

    insp = tmp_path / "insp.csv"
    insp.write_text("radius_m,thickness_m,operating_hours\n0.02,0.008,300\n0.1,0.0072,300\n"
                    "0.02,0.008,700\n0.1,0.0076,700\n")
    out = tmp_path / "out"
    argv = ["life", str(variant(tmp_path, body)), *[str(insp) if a == "INSP" else a for a in args], "--out", str(out)]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and err.startswith("flightlife: error:")
    import re
    assert re.search(match, err), err
    assert not out.exists()


@pytest.mark.slow
def test_cli_samples_writes_outputs_and_resumes(tmp_path, capsys, nominal):
    import json

    from cases.cli import main

    case = variant(tmp_path, K_ONLY)
    out = tmp_path / "out"
    argv = ["life", str(case), "--samples", "16", "--by", "1000", "--out", str(out), "--executor", "serial", "--json"]
    assert main(argv) == 0
    first = json.loads(capsys.readouterr().out)
    for name in ("uncertainty.json", "samples.csv", "life_cdf.png", "sensitivity.png", "results.sqlite"):
        assert (out / name).is_file(), name
    assert first["cost"]["lives_run"] == 1
    assert first["nominal_life_hours"] == pytest.approx(nominal.life_hours, abs=0.05)
    assert main(argv) == 2  # an existing store without --resume is refused
    capsys.readouterr()
    assert main(argv + ["--resume"]) == 0
    again = json.loads(capsys.readouterr().out)
    assert again["cost"]["lives_run"] == 0 and again["cost"]["lives_skipped"] == 1
    assert again["statistics"] == first["statistics"]


@pytest.mark.slow
def test_process_pool_runs_and_resumes_the_groups(tmp_path):
    """Three geometries (fill is a geometry key) x two K each: three lives on two worker
    processes; the second call resumes and runs nothing, with the same rows."""
    case = load_case(LX200, ["jam.enabled=false"]).deterministic()
    keys = ("operation.speed_rpm", "wear.coefficient")
    values = np.array([[s, k] for s in (260.0, 280.0, 300.0) for k in (2e-4, 5e-4)])
    from cases.sweep import Backend

    backend = Backend("processes", workers=2)
    runner = "uncertainty_runners:thickness_life"
    first = run_samples(case, keys, values, tmp_path / "run", backend=backend, runner=runner)
    assert first["run"] == 3 and first["groups"] == 3
    again = run_samples(case, keys, values, tmp_path / "run", backend=backend, runner=runner, resume=True)
    assert again["run"] == 0 and again["skipped"] == 3
    assert [r["life_hours"] for r in again["rows"]] == [r["life_hours"] for r in first["rows"]]
    for (s, k), row in zip(values, first["rows"]):  # each equals its own direct run, scaled exactly
        direct = thickness_life(case.with_overrides({"operation.speed_rpm": s, "wear.coefficient": k}))
        assert row["life_hours"] == pytest.approx(direct["life_hours"], rel=1e-9)
