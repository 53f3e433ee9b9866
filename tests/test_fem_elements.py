"""Element choice, refusals, solver choice and the memory guard."""

from __future__ import annotations

import numpy as np
import pytest

import fem
from fem import solvers
from test_fem_support import sector

MAT = fem.Material()
LOADS = fem.Loads(uniform_pressure_pa=5e3)


def test_linear_tets_are_refused_with_the_locking_message():
    sm = sector(tet=True)
    with pytest.raises(fem.FemError, match=r"fem.element = 'TetP1': refused, linear tetrahedra lock.*14 %"):
        fem.solve(sm, MAT, LOADS, element="TetP1")


def test_unknown_element_and_wrong_mesh_kind():
    with pytest.raises(fem.FemError, match="fem.element = 'Q9'"):
        fem.solve(sector(), MAT, LOADS, element="Q9")
    with pytest.raises(fem.FemError, match="needs a tet mesh"):
        fem.solve(sector(), MAT, LOADS, element="TetP2")


def test_pardiso_and_scipy_agree():
    if "pardiso" not in solvers.available():
        pytest.skip("pypardiso not installed")
    sm = sector(nr=6, nc=2, nl=2)
    a = fem.solve(sm, MAT, LOADS, solver="pardiso")
    b = fem.solve(sm, MAT, LOADS, solver="scipy")
    assert (a.solver, b.solver) == ("pardiso", "scipy")
    assert np.abs(a.displacement_m - b.displacement_m).max() <= 1e-9 * np.abs(b.displacement_m).max()


def test_automatic_choice_prefers_the_fast_solver():
    assert solvers.choose("auto") == solvers.available()[0]
    assert solvers.available()[-1] == "scipy"


def test_model_too_large_for_memory_is_refused():
    # 16 kB per DOF measured (issue 13 changed it from the assumed 35 kB): 0.8 x 1 GB / 16 kB
    with pytest.raises(fem.FemError, match=r"model dofs = 1000000: allowed at most 50000 "):
        solvers.check_size(1_000_000, memory_bytes=1e9)
    solvers.check_size(50_000, memory_bytes=1e9)
    # above the measured size the figure grows like n^(1/3): the limit uses 80 % of the memory exactly
    mem = 64e9
    n = solvers.max_dofs(mem)
    assert n > solvers.MEASURED_DOFS
    assert n * solvers.bytes_per_dof(n) == pytest.approx(0.8 * mem, rel=1e-4)
    assert solvers.bytes_per_dof(8 * solvers.MEASURED_DOFS) == pytest.approx(2 * solvers.BYTES_PER_DOF)


def test_material_ranges():
    with pytest.raises(fem.FemError, match="material.poisson_ratio = 0.5"):
        fem.Material(poisson_ratio=0.5)


def test_equilibrium_reaction_balances_applied_load_open_ends():
    """Open ends: the clamp reaction balances all applied loads (conservation of momentum)."""
    sm = sector(extent_deg=30.0, nr=6, nc=4, nl=2)
    loads = fem.Loads(uniform_pressure_pa=5e3, angular_speed_rad_per_s=29.3, gravity_m_per_s2=9.81)
    r = fem.solve(sm, MAT, loads, ends="open")
    assert np.abs(r.reaction_n + r.applied_load_n).max() <= 1e-8 * np.abs(r.applied_load_n).max()
    # and the weld stations together carry the whole radial moment: one station per about t
    assert r.weld.station_stress_pa.size == round(np.radians(30.0) * 0.02 / 0.008)


def test_auto_solver_takes_superlu_for_small_systems():
    """fem.solvers.SMALL_DOFS: the measured crossover (bench/bench_solvers.py)."""
    assert solvers.choose("auto", n_dofs=330) == "scipy"
    assert solvers.choose("auto", n_dofs=50_000) == solvers.available()[0]


def test_pardiso_node_blocks_equal_its_scalar_input_and_superlu():
    """PARDISO on K_r's 3 x 3 blocks (BSR input, what fem.solve hands it) against the same matrix
    as a scalar CSR upper triangle (pypardiso's input) and against SuperLU."""
    if "pardiso" not in solvers.available():
        pytest.skip("pypardiso not installed")
    from fem.analysis import load_vector, topology
    from fem.cells import cell_values
    from fem import blocks

    sm = sector(nr=6, nc=3, nl=2, extent_deg=6.0)
    spec = fem.element_spec("HexS2")
    topo = topology(sm, "HexS2", "helical")
    b = cell_values(sm.mesh, spec.make(), topo.element_dofs, topo.n_scalar, intorder=spec.intorder)
    kr = topo.reduction.reduce(blocks.stiffness(b, topo.pattern, MAT.lame_lambda_pa, MAT.shear_modulus_pa))
    fr = topo.t.T @ load_vector(sm, b, spec, MAT, LOADS)[0]
    assert kr.format == "bsr" and kr.blocksize == (3, 3)
    u_blocks = solvers._direct(kr, fr, "pardiso")
    u_csr = solvers._direct(kr.tocsr(), fr, "pardiso")
    u_lu = solvers._direct(kr, fr, "scipy")
    scale = np.abs(u_lu).max()
    assert np.abs(u_blocks - u_lu).max() <= 1e-9 * scale and np.abs(u_csr - u_lu).max() <= 1e-9 * scale
    assert solvers.residual(kr, u_blocks, fr) <= 1e-9
    # a matrix that is not positive definite is refused by the same path, not answered
    bad = kr.copy()
    bad.data[:] *= -1.0
    with pytest.raises(fem.FemError, match="PARDISO"):
        solvers._direct(bad, fr, "pardiso")
