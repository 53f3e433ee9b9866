"""The automatic model choice (cases.scenes.selection): it meets the accuracy target against a
converged reference on the default, hardfaced and duty-schedule cases; its two-level
estimate is conservative; scenes with end turns get a richer model; a pinned model still
reports its estimated error."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from cases import load_case
from cases.cli import main
from cases.scenes.models import ModelChoice, load_cases, make_model
from cases.scenes.selection import RICHARDSON_FACTOR, Rung, estimate, scene_states, select
from cases.report.study import richardson

CASES = Path(__file__).resolve().parents[1] / "cases"
TARGET = 0.01


def _reference(case, states, lcs):
    """Richardson on the HexS2 sector 10x2, 20x4, 40x8 (grading refined with the mesh)."""
    vals = []
    for nr, nl in ((10, 2), (20, 4), (40, 8)):
        m = make_model(case, lcs, Rung("sector", "HexS2", nr, nl).choice(case))
        vals.append([[getattr(m.evaluate(r, t), q) for _, r, t in states]
                     for q in ("weld_stress_pa", "tip_deflection_m")])
    vals = np.array(vals)  # (level, quantity, state)
    out = np.empty(vals.shape[1:])
    for q in range(vals.shape[1]):
        for s in range(vals.shape[2]):
            out[q, s], p, used = richardson(vals[:, q, s])
            assert used and 1.0 < p < 3.0  # sane observed order: the extrapolation is justified
    return out


@pytest.mark.slow
@pytest.mark.parametrize("name", ["lx200.toml", "lx200_hardfaced.toml", "lx200_duty.toml"])
def test_automatic_choice_meets_the_target_against_the_reference(name):
    case = load_case(CASES / name)
    est = select(case, TARGET)
    states = scene_states(case)
    assert [s[0] for s in states] == ["new", "worn"]
    lcs = load_cases(case)
    ref = _reference(case, states, lcs)
    m = make_model(case, lcs, est.choice)
    got = np.array([[getattr(m.evaluate(r, t), q) for _, r, t in states] for q in ("weld_stress_pa", "tip_deflection_m")])
    actual = np.abs(got / ref - 1).max()
    print(f"\n{name}: {est.choice.label}, actual error {actual:.4%}, estimated {est.relative_error:.4%}")
    assert est.meets_target and actual <= TARGET
    # the estimate is on the safe side, and not wildly so
    assert actual <= est.relative_error <= 3.0 * actual
    # cheapest: the next coarser rung of the ladder does not meet the target
    coarser = Rung("sector", est.choice.element, est.choice.radial_elements // 2, est.choice.thickness_layers // 2)
    assert estimate(case, coarser.choice(case), TARGET).relative_error > TARGET


def test_two_level_estimate_is_richardson_on_a_model_problem():
    """f_h = f + C h^p with p = 1.5: the estimate of f_h's error is exact."""
    f, c, h = 2.0, 0.3, 0.1
    fh, fh2 = f + c * h**1.5, f + c * (h / 2) ** 1.5
    assert abs(fh - fh2) / fh2 * RICHARDSON_FACTOR * fh2 == pytest.approx(abs(fh - f), rel=1e-12)


def test_end_turns_get_the_open_turns_model():
    case = load_case(CASES / "lx200.toml", ["fem.model=turns", "fem.turns=3"])
    est = select(case, 0.05)
    assert est.choice.name == "turns" and est.choice.turns == 3
    assert "end turns" in est.reason
    plain = select(load_case(CASES / "lx200.toml"), 0.05)
    assert plain.choice.name == "sector"


def test_a_pinned_model_reports_its_estimate():
    case = load_case(CASES / "lx200.toml")
    coarse = estimate(case, ModelChoice("sector", "HexS2", radial_elements=5, thickness_layers=1,
                                        radial_grading=1.2**2, circumferential_elements=1))
    fine = estimate(case, ModelChoice.from_case(case))
    # halving h cuts the estimated error by about 2^p, p between 1.5 and 2.5
    assert 2.0**1.5 * 0.8 < coarse.relative_error / fine.relative_error < 2.0**2.5 * 1.2
    assert estimate(case, ModelChoice("plate")).relative_error > 0.3  # the plate on the helicoid (0.45)


def test_life_and_stress_report_the_choice_and_its_error(capsys):
    lx = str(CASES / "lx200.toml")
    # the choices below were measured on the flight read axially (issue 10 made the sheet normal)
    ax = ["--set", "flight.thickness_basis=axial"]
    assert main(["life", lx, "--no-output", "--json", "--set", f"accuracy.target={TARGET}"] + ax) == 0
    body = json.loads(capsys.readouterr().out)
    me = body["model_error"]
    assert body["model"] == me["model"] == "sector TetP2 10x2"
    assert me["meets_target"] and me["estimated_relative_error"] <= TARGET and me["target"] == TARGET
    assert main(["stress", lx, "--json", "--model", "sector"] + ax) == 0
    body = json.loads(capsys.readouterr().out)
    assert body["model_error"]["target"] is None and 0.0 < body["model_error"]["estimated_relative_error"] < 0.02
    assert main(["stress", lx, "--json", "--set", "accuracy.target=0.003"] + ax) == 0
    body = json.loads(capsys.readouterr().out)
    assert body["element"] == "TetP2" and body["model_error"]["model"] == "sector TetP2 20x4"
    assert main(["life", lx, "--no-output", "--set", "accuracy.target=0.0"] + ax) == 2
    assert "accuracy.target" in capsys.readouterr().err


@pytest.mark.slow
def test_life_error_estimate_of_a_structurally_governed_life():
    """Tip-deflection-governed variant: the first-order life error from the model estimate
    (model error / (life |dm/dt|)) against the life of a mesh 4x finer."""
    from cases.life import predict_life
    from cases.scenes.selection import life_error

    # the tip limit was tuned on the flight read axially (issue 10 made the sheet normal) and on the
    # paper's kinematics (issue 14 changed the default)
    case = load_case(CASES / "lx200.toml", ["failure.max_tip_deflection_m=4.4e-6", "flight.thickness_basis=axial",
                                            "model.kinematics=paper", "jam.enabled=false"])
    est = select(case, TARGET)
    coarse = predict_life(case, choice=est.choice)
    fine = predict_life(case, choice=Rung("sector", "TetP2", 40, 8).choice(case))
    assert coarse.governing_criterion == fine.governing_criterion == "tip_deflection"
    predicted = life_error(coarse, est)
    actual = abs(coarse.life_hours / fine.life_hours - 1)
    print(f"\nlife {coarse.life_hours:.1f} h vs {fine.life_hours:.1f} h: actual {actual:.3%}, estimated {predicted:.3%}")
    assert 0.05 < actual < predicted < 2.0 * actual  # amplified ~18x over the 1 % model error, and caught
    # a geometric criterion: the life does not depend on the structural model
    plain = load_case(CASES / "lx200.toml", ["jam.enabled=false"])
    assert life_error(predict_life(plain, choice=est.choice), est) == 0.0


def test_a_jam_governed_life_has_no_operating_model_error_and_says_why():
    """A life governed by a jam criterion depends on the jam scene's model: the operating
    model's estimate is neither 0 (as for a geometric criterion) nor applied: not estimated."""
    from types import SimpleNamespace

    from cases.entry.life import estimate_skipped as _estimate_skipped
    from cases.scenes.selection import life_error

    for gov in ("jam_patch_stress", "jam_weld_stress"):
        pred = SimpleNamespace(governing_criterion=gov, life_hours=1276.9, model="sector HexS2 10x2")
        assert life_error(pred, None) is None
        assert "criterion of the jam scene" in _estimate_skipped(pred)
    geo = SimpleNamespace(governing_criterion="thickness", life_hours=1457.0, model="sector HexS2 10x2")
    assert life_error(geo, None) == 0.0 and "a geometric criterion" in _estimate_skipped(geo)
