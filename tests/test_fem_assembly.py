"""Batched assembly against skfem's own asm, rigid-body modes and patch tests per element."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp
from skfem import Basis, ElementVector, MeshHex, MeshTet, asm
from skfem.models.elasticity import lame_parameters, linear_elasticity

from fem import assembly
import reference_assembly
from fem.elements import ELEMENTS
from fem.recovery import cauchy_stress, displacement_gradient
from test_fem_support import sector

E, NU = 2.06e11, 0.3
LAM, MU = lame_parameters(E, NU)


def _mesh(kind: str, pitch=0.15):
    return sector(pitch=pitch, extent_deg=20.0, nr=4, nc=3, nl=2, ratio=1.3, tet=(kind == "tet")).mesh


@pytest.mark.parametrize("name", list(ELEMENTS))
def test_batched_stiffness_equals_skfem_asm(name):
    spec = ELEMENTS[name]
    m = _mesh(spec.mesh_kind)
    b = Basis(m, spec.make(), intorder=spec.intorder)
    vb = Basis(m, ElementVector(spec.make()), intorder=spec.intorder)
    d = assembly.vector_dofs(b.element_dofs)
    assert np.array_equal(d, vb.element_dofs.T)
    k_ref = asm(linear_elasticity(LAM, MU), vb)
    k = reference_assembly.stiffness(b, d, reference_assembly.pattern(d, vb.N), LAM, MU)
    assert abs(k - k_ref).max() <= 1e-13 * abs(k_ref).max()


def _rigid_modes(x):
    n = x.shape[1]
    modes = []
    for i in range(3):
        u = np.zeros((n, 3))
        u[:, i] = 1.0
        modes.append(u.ravel())
    for axis in np.eye(3):
        modes.append(np.cross(axis, x.T).ravel())
    return np.array(modes).T


@pytest.mark.parametrize("name", list(ELEMENTS))
def test_rigid_body_modes_carry_no_force(name):
    """K r = 0 for the 6 rigid-body modes (3 translations, 3 rotations), to round-off."""
    spec = ELEMENTS[name]
    m = _mesh(spec.mesh_kind)
    b = Basis(m, spec.make(), intorder=spec.intorder)
    d = assembly.vector_dofs(b.element_dofs)
    k = reference_assembly.stiffness(b, d, reference_assembly.pattern(d, 3 * b.N), LAM, MU)
    r = _rigid_modes(b.doflocs)
    scale = abs(k).max() * np.abs(r).max(axis=0)
    assert np.all(np.abs(k @ r).max(axis=0) <= 1e-11 * scale)
    # and the stiffness has exactly 6 zero-energy modes on a free body (no locking-free mechanism)
    if b.N * 3 < 1200:
        ev = np.linalg.eigvalsh(k.toarray())
        assert np.sum(ev < 1e-9 * ev[-1]) == 6


def _distorted(kind: str, seed=3):
    base = (MeshTet if kind == "tet" else MeshHex).init_tensor(*(np.linspace(0, 1, 4),) * 3)
    rng = np.random.default_rng(seed)
    p = base.p.copy()
    inner = np.all((p > 1e-9) & (p < 1 - 1e-9), axis=0)
    p[:, inner] += rng.uniform(-0.12, 0.12, size=(3, inner.sum()))
    return type(base)(p * np.array([[0.05], [0.03], [0.01]]), base.t)


@pytest.mark.parametrize("name", list(ELEMENTS))
def test_patch_test_linear_field_is_exact(name):
    """Linear displacement imposed on the boundary of a distorted patch: the interior
    reproduces it and the stress is the closed-form constant, to round-off."""
    spec = ELEMENTS[name]
    m = _distorted(spec.mesh_kind)
    b = Basis(m, spec.make(), intorder=spec.intorder)
    d = assembly.vector_dofs(b.element_dofs)
    k = reference_assembly.stiffness(b, d, reference_assembly.pattern(d, 3 * b.N), LAM, MU).tocsr()
    a = np.array([[1.0, 0.4, -0.2], [0.3, -0.5, 0.7], [-0.6, 0.2, 0.9]]) * 1e-4
    u_exact = (a @ b.doflocs).T + np.array([1e-5, -2e-5, 3e-5])
    bnd = b.get_dofs().all()
    fixed = np.zeros(3 * b.N, dtype=bool)
    fixed[(3 * bnd[:, None] + np.arange(3)).ravel()] = True
    u = u_exact.ravel().copy()
    free = ~fixed
    from scipy.sparse.linalg import spsolve
    u[free] = spsolve(k[free][:, free].tocsc(), -k[free][:, fixed] @ u[fixed])
    assert np.abs(u - u_exact.ravel()).max() <= 1e-9 * np.abs(u_exact).max()
    g = assembly.scalar_gradients(b)
    sig = cauchy_stress(displacement_gradient(g, u.reshape(-1, 3)[b.element_dofs.T]), LAM, MU)
    eps = 0.5 * (a + a.T)
    sig_exact = LAM * np.trace(eps) * np.eye(3) + 2 * MU * eps
    assert np.abs(sig - sig_exact).max() <= 1e-8 * np.abs(sig_exact).max()


def test_pattern_scatter_reuses_topology():
    """The cached scatter map gives the same matrix for a second geometry of one topology."""
    m1 = _mesh("hex", pitch=0.15)
    m2 = _mesh("hex", pitch=0.10)
    spec = ELEMENTS["HexS2"]
    b1 = Basis(m1, spec.make(), intorder=4)
    d = assembly.vector_dofs(b1.element_dofs)
    pat = reference_assembly.pattern(d, 3 * b1.N)
    b2 = Basis(m2, spec.make(), intorder=4)
    k_ref = asm(linear_elasticity(LAM, MU), Basis(m2, ElementVector(spec.make()), intorder=4))
    k = reference_assembly.stiffness(b2, d, pat, LAM, MU)
    assert abs(k - k_ref).max() <= 1e-13 * abs(k_ref).max()


@pytest.mark.parametrize("name", list(ELEMENTS))
def test_node_blocks_equal_skfem_asm_with_a_material_per_element(name, monkeypatch):
    """The node-block kernel (fem.assembly.element_blocks, several cache passes and scatter
    batches) against skfem's asm of the same weak form with lam, mu scaled per element."""
    from skfem import BilinearForm
    from skfem.helpers import ddot, eye, sym_grad, trace

    from fem import blocks

    monkeypatch.setattr(assembly, "CACHE_CHUNK", 5)
    spec = ELEMENTS[name]
    m = _mesh(spec.mesh_kind)
    b = Basis(m, spec.make(), intorder=spec.intorder)
    vb = Basis(m, ElementVector(spec.make()), intorder=spec.intorder)
    s = np.random.default_rng(1).uniform(0.5, 2.0, m.t.shape[1])  # a material scale per element

    @BilinearForm
    def weighted(u, v, w):
        eps_u, eps_v = sym_grad(u), sym_grad(v)
        return w.s * ddot(2.0 * MU * eps_u + LAM * eye(trace(eps_u), 3), eps_v)

    k_ref = asm(weighted, vb, s=np.repeat(s[:, None], b.dx.shape[1], axis=1))
    k = blocks.stiffness(b, blocks.element_pattern(b.element_dofs.T, b.N), LAM * s, MU * s, chunk=7)
    assert k.blocksize == (3, 3)
    assert abs(k.tocsr() - k_ref).max() <= 1e-13 * abs(k_ref).max()
    # the vector-DOF order of the same kernel (the weld's element matrices)
    ke = reference_assembly.element_stiffness(assembly.scalar_gradients(b), b.dx, LAM, MU)
    d = assembly.vector_dofs(b.element_dofs)
    k_vec = sp.csr_matrix((ke.ravel(), (np.repeat(d, d.shape[1], axis=1).ravel(), np.tile(d, (1, d.shape[1])).ravel())),
                          shape=k_ref.shape)
    k_one = asm(linear_elasticity(LAM, MU), vb)
    assert abs(k_vec - k_one).max() <= 1e-13 * abs(k_one).max()


@pytest.mark.parametrize("name", list(ELEMENTS))
def test_element_forces_from_the_stress_sum_to_skfem_s_stiffness_times_u(name):
    """``reference_assembly.element_forces`` (``fem.shaft.component_element_forces``: the weld's nodal forces from the stress, no element matrix):
    scattered over the mesh they equal skfem's assembled K u for a random displacement."""
    spec = ELEMENTS[name]
    m = _mesh(spec.mesh_kind)
    b = Basis(m, spec.make(), intorder=spec.intorder)
    vb = Basis(m, ElementVector(spec.make()), intorder=spec.intorder)
    u = np.random.default_rng(3).standard_normal(vb.N)
    d = assembly.vector_dofs(b.element_dofs)
    q = reference_assembly.element_forces(assembly.scalar_gradients(b), b.dx, u.reshape(-1, 3)[b.element_dofs.T], LAM, MU)
    ku = asm(linear_elasticity(LAM, MU), vb) @ u
    got = np.bincount(d.ravel(), weights=q.ravel(), minlength=vb.N)
    assert np.abs(got - ku).max() <= 1e-12 * np.abs(ku).max()
