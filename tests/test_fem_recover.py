"""Work a solve need not do: the stress fields a caller does not read (``fem.solve(recover="weld")``)
and, for repeated solves of one pattern, PARDISO's analysis. Both must leave the very numbers of
the full path."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spla

import fem
from fem import solvers
from cases.input import adapters
from cases import load_case
from cases.scenes.jam_model import JamChoice, JamModel

from test_jam import LX200


def test_recover_weld_gives_the_full_recovery_s_weld_tip_and_displacement():
    """The jam scene's open turn (coarse): recover="weld" returns the same displacement, weld
    stress, tip deflection and resultants as the full recovery, bit for bit, and no stress field."""
    case = load_case(LX200)
    model = JamModel(case, choice=JamChoice(4, 1, 2))
    r = adapters.radial_grid(case)
    patch = model.prepare(r, np.full(r.size, 0.006))
    loads = fem.Loads(patch=patch)
    full = fem.solve(model.flight_mesh, model.material, loads, ends="open", element="HexS2")
    weld = fem.solve(model.flight_mesh, model.material, loads, ends="open", element="HexS2", recover="weld")
    assert np.array_equal(full.dof_displacement_m, weld.dof_displacement_m)
    for name in ("weld_stress_pa", "weld_membrane_pa", "weld_bending_pa", "tip_deflection_m", "away_offset_m"):
        assert getattr(weld, name) == getattr(full, name), name
    assert np.array_equal(full.reaction_n, weld.reaction_n)
    assert weld.von_mises_qp_pa is None and np.isnan(weld.max_von_mises_pa)
    with pytest.raises(fem.FemError, match="recover"):
        fem.solve(model.flight_mesh, model.material, loads, ends="open", recover="stresses")


def _spd_blocks(m: int, seed: int) -> sp.bsr_matrix:
    """A sparse SPD matrix on 3x3 blocks of one pattern (a block tridiagonal band plus a random
    symmetric band three blocks off), values varied by ``seed``: diagonally dominant."""
    rng = np.random.default_rng(seed)
    n = 3 * m
    off = sp.diags([rng.uniform(0.1, 1.0, n - 9)], [9], shape=(n, n))
    lap = sp.diags([-np.ones(n - 3), -np.ones(n - 3)], [-3, 3], shape=(n, n))
    a = lap + off + off.T + sp.diags(rng.uniform(0.0, 0.5, n - 1), 1, shape=(n, n))
    a = a + a.T
    a = a + sp.diags(np.abs(a).sum(axis=1).A1 + 1.0 + seed)
    k = sp.bsr_matrix(a, blocksize=(3, 3))
    k.sort_indices()
    return k


def test_a_kept_pardiso_analysis_solves_new_values_of_the_pattern_as_a_fresh_solve(monkeypatch):
    """Work a repeated solve need not redo: PARDISO's analysis of a block pattern is kept
    (``fem.solvers.KEEP_ANALYSIS_DOFS``). Three matrices of one pattern through it each equal scipy's
    SuperLU to round-off and the solve that keeps nothing; another pattern replaces the kept one."""
    pytest.importorskip("pypardiso")
    m = 1000
    f = np.linspace(1.0, 2.0, 3 * m)
    keys = set()
    for seed in range(3):
        k = _spd_blocks(m, seed)
        assert solvers._blocked(k)
        u = solvers.solve_spd(k, f, "pardiso")[0]
        keys.add(solvers.KEPT.key)
        ref = spla.spsolve(sp.csc_matrix(k), f)
        assert np.abs(u - ref).max() <= 1e-12 * np.abs(ref).max()
        with monkeypatch.context() as mp:
            mp.setattr(solvers, "KEEP_ANALYSIS_DOFS", 0)
            fresh = solvers.solve_spd(k, f, "pardiso")[0]
        assert np.abs(u - fresh).max() <= 1e-13 * np.abs(ref).max()
    assert len(keys) == 1 and None not in keys
    k2 = _spd_blocks(m + 1, 0)
    u2 = solvers.solve_spd(k2, np.ones(3 * m + 3), "pardiso")[0]
    assert np.abs(k2 @ u2 - 1.0).max() <= 1e-10
    assert solvers.KEPT.key not in keys


def test_dof_points_of_their_owners_are_the_dof_locations():
    """fem.analysis.dof_points (the reactions' and the applied moment's DOF locations) at each DOF's
    owner (Topology.dof_owner) equals CellValues.doflocs, and the shaft elements' gradients by
    component give skfem-layout element forces to round-off."""
    from fem import assembly
    from fem.analysis import component_element_forces, dof_points, shaft_gradients, topology
    from reference_assembly import element_forces
    from fem.cells import cell_values
    from fem.elements import element_spec
    from test_fem_support import sector

    sm = sector(pitch=0.15, t=0.008, extent_deg=20.0, nr=3, nc=4, nl=2)
    spec = element_spec("HexS2")
    topo = topology(sm, "HexS2", "open")
    b = cell_values(sm.mesh, spec.make(), topo.element_dofs, topo.n_scalar, intorder=spec.intorder)
    owner = topo.dof_owner
    assert np.array_equal(b.element_dofs[owner[1], owner[0]], np.arange(topo.n_scalar))
    np.testing.assert_allclose(dof_points(b, owner[0], owner[1]), b.doflocs, rtol=0, atol=1e-15)
    u = np.random.default_rng(3).standard_normal((topo.n_scalar, 3)) * 1e-4
    se = topo.shaft_elements
    ul = u[b.element_dofs[:, se].T]
    q = component_element_forces(shaft_gradients(b, se), b.dx[se], ul, 80e9, 80e9)
    ref = element_forces(assembly.scalar_gradients(b, se), b.dx[se], ul, 80e9, 80e9)
    np.testing.assert_allclose(q, ref, rtol=0, atol=1e-12 * np.abs(ref).max())
