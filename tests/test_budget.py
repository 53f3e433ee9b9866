"""A model's DOFs, memory and time are estimated from its mesh keys before it is built, and a model
above the case's budget says so before it starts (issue 26, item 4; ``cases.scenes.budget``).

Before: ``jam.radial_elements = 200``, inside its range, ran silently for over 5 minutes at about 2 GB.
"""

import csv
from pathlib import Path

import pytest

import fem.analysis
import mesh
from cases.scenes import budget
from cases.input import loader
from cases.cli import main
from cases.input.errors import CaseError
from cases.scenes.jam_model import JamChoice, JamModel, jam_estimate
from cases.scenes.models import ModelChoice, load_cases, make_model, model_estimate
from cases.scenes.jam import jam_ladder
from cases.scenes.selection import LADDER, TURN_LEVELS, Rung

ROOT = Path(__file__).resolve().parents[1]
LX200 = ROOT / "cases" / "lx200.toml"
CALIBRATION = ROOT / "tests" / "data" / "budget_calibration.csv"


def _case(*sets):
    return loader.load_case(LX200, list(sets))


@pytest.mark.parametrize("sets", [
    ("fem.model=sector",), ("fem.model=sector", "fem.element=Hex2"),
    ("fem.model=sector", "fem.sector_deg=20", "mesh.radial_elements=6", "mesh.thickness_layers=3"),
    ("fem.model=turn", "mesh.radial_elements=3", "mesh.thickness_layers=1"),
    ("fem.model=turn", "fem.element=TetP2", "mesh.kind=tet", "mesh.radial_elements=2", "mesh.thickness_layers=1",
     "mesh.circumferential_elements=40"),
    ("fem.model=turns", "fem.turns=2", "mesh.radial_elements=2", "mesh.thickness_layers=1"),
])
def test_operating_dofs_are_the_ones_fem_numbers(sets):
    c = _case(*sets)
    choice = ModelChoice.from_case(c)
    model = make_model(c, load_cases(c), choice)
    topo = fem.analysis.topology(model.flight_mesh, choice.element, model.ends)
    assert model_estimate(c, choice).dofs == topo.dofs


@pytest.mark.parametrize("choice", [JamChoice(), JamChoice(4, 1, 2), JamChoice(3, 3, 5)])
def test_jam_dofs_are_the_ones_fem_numbers(choice):
    c = _case("jam.enabled=true")
    model = JamModel(c, choice=choice)
    assert jam_estimate(c, choice).dofs == fem.analysis.topology(model.flight_mesh, "HexS2", "open").dofs


def test_the_default_jam_model_is_the_10752_dof_turn_the_docs_quote():
    assert jam_estimate(_case("jam.enabled=true")).dofs == 10_752


def _rows():
    with CALIBRATION.open() as fh:
        return list(csv.DictReader(line for line in fh if not line.startswith("#")))


def test_memory_fit_reproduces_the_measured_peaks_within_its_stated_band():
    rows = _rows()
    assert len(rows) == 12
    for row in rows:
        solver = "scipy" if row["scene"].endswith("superlu") else "pardiso"
        est = budget.Estimate("x", (), int(row["dofs"]), solver)
        assert est.memory_bytes / 1e6 == pytest.approx(float(row["peak_mb"]), rel=0.07), row


def test_time_fit_reproduces_the_measured_solves_within_its_stated_band():
    rows = [r for r in _rows() if r["seconds"]]
    assert len(rows) == 9
    for row in rows:
        ratio = float(row["seconds"]) / budget.Estimate("x", (), int(row["dofs"])).seconds
        assert 0.6 < ratio < 1.7, row


def test_the_probe_jam_mesh_is_estimated_at_the_2_gb_it_took():
    est = jam_estimate(_case("jam.enabled=true", "jam.radial_elements=200"))
    assert est.dofs == 268_800
    pardiso = budget.Estimate("x", (), est.dofs, "pardiso")
    assert pardiso.memory_bytes == pytest.approx(2.128e9, rel=0.05)  # measured peak (tests/data)


def test_the_estimate_follows_the_solver_the_case_gets():
    from fem.solvers import choose

    c = _case("jam.enabled=true", "fem.solver=scipy")
    est = jam_estimate(c)
    assert est.solver == "scipy" and est.memory_bytes == pytest.approx(214.1e6, rel=0.03)  # measured (tests/data)
    assert jam_estimate(_case("jam.enabled=true")).solver == choose("auto", 10_752)


def test_a_model_above_the_memory_budget_is_refused_before_any_mesh_is_built(monkeypatch):
    def no_build(*a, **k):
        raise AssertionError("built")

    monkeypatch.setattr(mesh, "build_flight", no_build)
    c = _case("jam.enabled=true", "jam.radial_elements=200", "resources.memory_budget_mb=1000")
    with pytest.raises(CaseError, match=r"^jam scene .*jam\.radial_elements = 200, jam\.thickness_layers = 2, "
                                        r"jam\.patch_steps = 3: 268,800 DOFs, about [\d,]+ MB .* above "
                                        r"resources\.memory_budget_mb = 1000; "):
        JamModel(c)
    c = _case("fem.model=turn", "mesh.radial_elements=40", "mesh.thickness_layers=8", "resources.memory_budget_mb=1000")
    with pytest.raises(CaseError, match=r"^operating scene \(turn HexS2 40x8\) of mesh\.radial_elements = 40, "
                                        r"mesh\.thickness_layers = 8, mesh\.circumferential_elements = 120: "
                                        r"504,000 DOFs.*resources\.memory_budget_mb = 1000"):
        make_model(c, load_cases(c), ModelChoice.from_case(c))


@pytest.mark.parametrize("argv", [["stress", str(LX200), "--scene", "jam"],
                                  ["life", str(LX200), "--no-output", "--set", "jam.enabled=true"]])
def test_the_commands_refuse_it_in_one_line_exit_2(capsys, argv):
    rc = main([*argv, "--set", "jam.radial_elements=200", "--set", "resources.memory_budget_mb=1000"])
    cap = capsys.readouterr()
    assert rc == 2 and cap.out == "" and cap.err.count("\n") == 1
    assert "jam.radial_elements = 200" in cap.err and "resources.memory_budget_mb = 1000" in cap.err


def test_a_model_above_the_time_budget_warns_once_before_it_runs(capsys, monkeypatch):
    monkeypatch.setattr(budget, "_WARNED", set())
    c = _case("jam.enabled=true", "resources.solve_budget_s=0.01")
    est = jam_estimate(c)
    assert est.seconds > 0.01  # 0.3 s: the fit at 10,752 DOFs
    JamModel(c)
    JamModel(c)
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("flightlife: warning: jam scene")
    assert "above resources.solve_budget_s = 0.01" in err and f"{est.dofs:,} DOFs" in err


def test_the_default_budget_lets_every_model_the_ladders_build_run(capsys, monkeypatch):
    """The accuracy selection (cases.scenes.selection) builds each sector rung and its h/2, each turn rung
    (its h/2 is estimated on the sector) and each jam rung and its h/2: none may be refused."""
    monkeypatch.setattr(budget, "_WARNED", set())
    c = _case("jam.enabled=true")
    built = [r.choice(c) for rung in LADDER for r in (rung, rung.finer())]
    built += [Rung(m, "HexS2", nr, nl, t).choice(c) for m, t in (("turn", 1), ("turns", 3)) for nr, nl in TURN_LEVELS]
    largest = max(model_estimate(c, ch).memory_bytes for ch in built)
    assert largest < c["resources.memory_budget_mb"] * 1e6  # turns:3 20x4, 411,240 DOFs: 3.2 GB
    for ch in built:
        budget.check(c, model_estimate(c, ch))
    for ch in jam_ladder():
        for j in (ch, ch.finer()):
            budget.check(c, jam_estimate(c, j))
    capsys.readouterr()
    budget.check(c, model_estimate(c, ModelChoice.from_case(c)))  # the default models: not even a warning
    budget.check(c, jam_estimate(c))
    assert capsys.readouterr().err == ""
