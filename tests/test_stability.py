"""Stability where methods fail (issue 7): each test first shows the failure happening, then
the guard that catches it or the method that avoids it. docs/stability.md is the table
(it also points at the tests of other modules that cover an entry already)."""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import pytest

import fem
from cases import load_case
from cases.input.errors import CaseError
from cases.life import predict_life
from cases.scenes.models import ModelChoice, load_cases, make_model
from cases.scenes.selection import plate_admissible, select
from fem.elements import STUDY_TETP1
from mesh import FlightGeometry, MeshError, ThicknessProfile, build_flight, mesh_quality, morph

sys.path.insert(0, str(Path(__file__).parent))
from test_fem_support import sector  # noqa: E402

CASES = Path(__file__).resolve().parents[1] / "cases"
LX200 = CASES / "lx200.toml"
FLAT = ["flight.pitch_m=0.0", "loads.uniform_pressure_pa=5000.0", "loads.centrifugal=false", "loads.gravity=false"]
RI, RA, T0, Q = 0.02, 0.10, 0.008, 5e3


def _flat(kind: str, nr: int, nl: int, t: float = T0):
    g = FlightGeometry(inner_radius_m=RI, outer_radius_m=RA, pitch_m=0.0)
    return build_flight(g, ThicknessProfile.constant(t), extent_deg=2.0, kind=kind, radial_elements=nr,
                        circumferential_elements=1, thickness_layers=nl, radial_grading=1.2 ** (10 / nr))


# ---------------------------------------------------------------- P1 locking
def test_p1_locking_shows_and_p1_is_refused():
    """Flat clamped-free annulus (a/b = 5) against the shear-corrected closed form."""
    exact = fem.annular_plate(RI, RA, T0, Q, fem.Material()).tip_deflection_m
    loads = fem.Loads(uniform_pressure_pa=Q)
    p1 = fem.solve(_flat("tet", 40, 8), fem.Material(), loads, element=STUDY_TETP1).tip_deflection_m
    p2 = fem.solve(_flat("tet", 10, 2), fem.Material(), loads, element="TetP2").tip_deflection_m
    # the failure: linear tets lock, 4200-odd DOFs still far too stiff; P2 on a 4x coarser mesh is not
    assert p1 < 0.93 * exact
    assert abs(p2 / exact - 1) < 0.015
    # the guard: TetP1 is refused by fem, and by the case schema, with the locking reason
    with pytest.raises(fem.FemError, match="refused, linear tetrahedra lock"):
        fem.solve(_flat("tet", 5, 1), fem.Material(), loads, element="TetP1")
    with pytest.raises(CaseError, match="fem.element"):
        load_case(LX200, ["fem.element=TetP1"])


# ---------------------------------------------------------------- the singular corner
def test_corner_peak_diverges_and_the_life_uses_the_converging_weld_stress():
    case = load_case(LX200, FLAT)
    k, _ = fem.kirchhoff_coefficients(RA / RI, 0.3)
    root = k * Q * RA**2 / T0**2  # Kirchhoff root stress
    lcs = load_cases(case)
    peaks, welds = [], []
    r = np.array([RI, RA])
    for nr, nl in ((5, 1), (10, 2), (20, 4)):
        ch = ModelChoice("sector", "HexS2", radial_elements=nr, thickness_layers=nl, radial_grading=1.2 ** (10 / nr),
                         circumferential_elements=1)
        s = make_model(case, lcs, ch).evaluate(r, np.full(2, T0), keep_fields=True)
        peaks.append(s.fields[1].weld_corner_peak_pa)
        welds.append(s.weld_stress_pa)  # what the life loop's weld margin uses
    # the failure: the raw corner peak grows with every refinement (singular)
    assert peaks[2] > 1.08 * peaks[1] > 1.08 ** 2 * peaks[0]
    # the method: the linearised weld stress converges, to the closed form
    assert abs(welds[2] - welds[1]) < 0.5 * abs(welds[1] - welds[0])
    assert abs(welds[2] / root - 1) < 0.01


# ---------------------------------------------------------------- the wear step
def test_a_large_wear_step_would_overshoot_the_layer_and_zero_thickness():
    from cases.input import adapters
    from wear.evolution import BASE, HARDFACING, initial_state, wear_model

    case = load_case(CASES / "lx200_hardfaced.toml")
    r = np.linspace(RI, RA, 41)
    wc = adapters.wear_case(case)
    wm, st = wear_model(wc, r), initial_state(wc, r)
    hf, base = wm.rate_in_layer(HARDFACING), wm.rate_in_layer(BASE)
    assert np.all(base[hf > 0] > 2.5 * hf[hf > 0])  # the base metal wears ~3x faster (hardness ratio)
    d_i = st.interface_depth_m
    fast = int(np.argmax(hf))
    t1 = d_i[fast] / hf[fast]                 # hardfacing gone at the fastest radius
    T = 2.5 * t1
    # closed form of the depth (piecewise linear: hardfacing rate, then base rate)
    with np.errstate(divide="ignore", invalid="ignore"):
        t_if = np.where(hf > 0, d_i / hf, np.inf)
    exact = np.where(T <= t_if, hf * T, d_i + base * (T - np.minimum(t_if, T)))
    naive = st.depth_m + wm.depth_rate(st) * T  # one explicit step with the start rates
    # the failure: the naive step stays on the hardfacing rate past the interface ...
    assert naive[fast] < 0.7 * exact[fast]
    # ... and an explicit step at the base rate overshoots zero thickness
    st_base = wm.advance(st, 1.01 * t1)
    naive_t = st_base.thickness_left_m - wm.thinning_rate(st_base) * (3 * t1)
    assert naive_t.min() < 0.0
    # the method: advance() stops on every event, exact whatever the step
    one = wm.advance(st, T)
    np.testing.assert_allclose(one.depth_m, exact, rtol=1e-10, atol=1e-15)
    far = wm.advance(st_base, 3 * t1)
    assert far.thickness_left_m.min() >= 0.0


# ---------------------------------------------------------------- thickness to zero
def test_thickness_to_zero_degenerates_elements_and_the_floor_cuts_the_edge():
    g = FlightGeometry(inner_radius_m=RI, outer_radius_m=RA, pitch_m=0.15)
    fm = build_flight(g, ThicknessProfile.constant(T0), extent_deg=2.0, radial_elements=10,
                      circumferential_elements=1, thickness_layers=2)
    r = np.linspace(RI, RA, 41)
    worn = ThicknessProfile(radius_m=r, thickness_m=np.clip(T0 * (0.09 - r) / 0.04, 0.0, T0))  # gone > 90 mm
    # the failure: without a floor the edge elements collapse (zero thickness) and are refused
    with pytest.raises(MeshError):
        morph(fm, worn)
    # the guard: the floor cuts off the worn-through edge; every element stays valid
    fm_f = build_flight(g, ThicknessProfile.constant(T0), extent_deg=2.0, radial_elements=10,
                        circumferential_elements=1, thickness_layers=2, thickness_floor_m=0.05 * T0)
    cut = morph(fm_f, worn)
    assert cut.effective_outer_radius_m == pytest.approx(0.09 - 0.04 * 0.05, abs=1e-3)  # where t = floor
    assert mesh_quality(cut.mesh).min_jacobian > 0.0


def test_life_runs_on_past_wear_through_with_finite_stresses():
    # the operating scene run on past its life (every trip located) to where the edge wears through
    pred = predict_life(load_case(LX200, ["jam.enabled=false", "life.locate_all_trips=true"]))
    gone = [s for s in pred.history if s.min_thickness_m == 0.0]
    assert gone, "the default case wears through at the edge before the run ends"
    assert min(s.effective_outer_radius_m for s in gone) < 0.09  # the edge has receded
    for s in gone:
        assert math.isfinite(s.weld_stress_pa) and s.weld_stress_pa > 0 and math.isfinite(s.tip_deflection_m)


# ---------------------------------------------------------------- extreme aspect ratio
def test_ill_conditioned_solve_is_caught_by_the_residual_check():
    from fem import solvers

    loads_for = lambda t: fem.Loads(uniform_pressure_pa=Q * (t / T0) ** 3)  # noqa: E731 - same Kirchhoff w
    # a well-posed plate passes and matches the closed form (shear correction vanishes as t -> 0)
    good = fem.solve(sector(t=1e-3, pitch=0.0, extent_deg=1.0, nr=4, nl=1), fem.Material(), loads_for(1e-3),
                     solver="scipy")
    w_k = fem.annular_plate(RI, RA, 1e-3, Q * (1e-3 / T0) ** 3).tip_deflection_kirchhoff_m
    assert abs(good.tip_deflection_m / w_k - 1) < 0.25
    # the failure: elements of aspect ratio 2e4 (20 mm x 1 um); unchecked, the direct solve is wrong by
    # orders of magnitude with no error raised
    sm = sector(t=1e-6, pitch=0.0, extent_deg=1.0, nr=4, nl=1)
    k_, f_ = _reduced_system(sm, loads_for(1e-6))
    u = solvers._direct(k_, f_, "scipy")
    assert solvers.residual(k_, u, f_) > 0.1
    # the guard: fem.solve checks the residual and refuses the answer, with either solver
    for name in ("scipy", "auto"):
        with pytest.raises(fem.FemError, match="residual"):
            fem.solve(sm, fem.Material(), loads_for(1e-6), solver=name)


def _reduced_system(sm, loads):
    """The clamped, periodic system fem.solve hands to the solver (rebuilt from its public parts)."""
    from skfem import Basis

    import reference_assembly
    from fem.analysis import load_vector, topology

    spec = fem.element_spec("HexS2")
    basis = Basis(sm.mesh, spec.make(), intorder=spec.intorder)
    topo = topology(sm, "HexS2", "helical", basis=basis)
    mat = fem.Material()
    k = reference_assembly.stiffness(basis, topo.edofs, topo.pattern, mat.lame_lambda_pa, mat.shear_modulus_pa)
    f = load_vector(sm, basis, spec, mat, loads)[0]
    return (topo.t.T @ k @ topo.t).tocsr(), topo.t.T @ f


# ---------------------------------------------------------------- the plate outside its validity
def test_plate_outside_validity_is_never_chosen():
    helicoid = load_case(LX200)
    s = predict_life(helicoid).history[-1]
    lcs = load_cases(helicoid)
    r = np.linspace(RI, RA, 41)
    plate = make_model(helicoid, lcs, ModelChoice("plate")).evaluate(r, np.full(41, T0))
    fe = make_model(helicoid, lcs, ModelChoice("sector", "TetP2", circumferential_elements=1)).evaluate(
        r, np.full(41, T0))
    # the failure: on the helicoid (pitch 150 mm) the plate is off by more than 30 % (37 % low for
    # the 8 mm sheet; 68 % low when the 8 mm were read axially, a 5.1 mm sheet at the shaft)
    assert plate.tip_deflection_m < 0.7 * fe.tip_deflection_m and math.isfinite(s.tip_deflection_m)
    assert plate_admissible(helicoid)
    assert select(helicoid, 0.5).choice.name != "plate"
    # thin flat annulus: within validity, the plate is the cheapest model meeting 5 %
    flat = load_case(LX200, FLAT)
    assert not plate_admissible(flat) and select(flat, 0.05).choice.name == "plate"
    # thick flat annulus (t / (r_a - r_i) = 0.375): the estimate alone would admit it (about 2 %),
    # the validity guard does not
    thick = load_case(LX200, FLAT + ["flight.thickness_m=0.03"])
    assert plate_admissible(thick)
    assert select(thick, 0.05).choice.name == "sector"


# ---------------------------------------------------------------- below the critical speed
def test_below_critical_speed_the_life_loop_stops_cleanly():
    from cases.input import adapters
    from wear.evolution import initial_state, wear_model

    case = load_case(LX200, ["operation.speed_rpm=100.0", "model.kinematics=paper"])  # critical: 125.6 rpm at r_a
    r = np.linspace(RI, RA, 41)
    wm, st = wear_model(adapters.wear_case(case), r), initial_state(adapters.wear_case(case), r)
    # the failure a naive stepper meets: no wear anywhere, so the thickness step bound is infinite
    assert wm.axial_rate(st).max() == 0.0 and math.isinf(wm.time_to_next_event(st))
    # the guard: the loop stops with its reason, no criterion trips, nothing is nan
    pred = predict_life(case)
    assert pred.life_hours is None and pred.stop_reason.startswith("wear has stopped everywhere")
    assert all(math.isfinite(v) for v in pred.history[-1].margins.values())
