"""fem.blocks (pattern and constraint map on 3 x 3 node blocks) against the scalar-DOF
construction they replace: the same CSR, the same scatter, K_r equal to T^T K T."""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.sparse as sp
from skfem import Basis

import fem
import mesh as meshpkg
from fem import assembly, blocks
from fem.analysis import topology
from fem.constraints import match_periodic, rotation_z, transformation
from fem.elements import ELEMENTS

MAT = fem.Material()
G = meshpkg.FlightGeometry(0.02, 0.1, 0.15)


def _mesh(kind, **kw):
    return meshpkg.build_flight(G, meshpkg.ThicknessProfile.constant(0.008), kind=kind, radial_elements=3,
                                thickness_layers=2, radial_grading=1.2, engine="numpy", **kw)


@pytest.mark.parametrize("name", list(ELEMENTS))
def test_block_stiffness_equals_the_scalar_assembly(name):
    """K assembled on node blocks equals the scalar-DOF assembly: same CSR pattern, same entries."""
    spec = ELEMENTS[name]
    fm = _mesh(spec.mesh_kind, extent_deg=30.0, circumferential_elements=3)
    b = Basis(fm.mesh, spec.make(), intorder=spec.intorder)
    d = assembly.vector_dofs(b.element_dofs)
    ref = assembly.stiffness(b, d, assembly.pattern(d, 3 * b.N), MAT.lame_lambda_pa, MAT.shear_modulus_pa)
    kb = blocks.stiffness(b, blocks.element_pattern(b.element_dofs.T, b.N), MAT.lame_lambda_pa,
                          MAT.shear_modulus_pa, chunk=7)  # several chunks
    got = kb.tocsr()
    got.sort_indices()
    np.testing.assert_array_equal(got.indptr, ref.indptr)
    np.testing.assert_array_equal(got.indices, ref.indices)
    np.testing.assert_allclose(got.data, ref.data, rtol=0, atol=1e-14 * abs(ref.data).max())


def _k(fm, spec, topo):
    b = Basis(fm.mesh, spec.make(), intorder=spec.intorder)
    return b, blocks.stiffness(b, topo.pattern, MAT.lame_lambda_pa, MAT.shear_modulus_pa)


@pytest.mark.parametrize("name,ends,extent", [("HexS2", "helical", 20.0), ("TetP2", "helical", 20.0),
                                              ("Hex2", "open", 30.0), ("HexS2", "translation", 360.0)])
def test_block_reduction_equals_t_transpose_k_t(name, ends, extent):
    spec = ELEMENTS[name]
    kw = dict(turns=1, circumferential_elements=12) if extent == 360.0 else dict(extent_deg=extent,
                                                                               circumferential_elements=2)
    fm = _mesh(spec.mesh_kind, **kw)
    topo = topology(fm, name, ends)
    b, k = _k(fm, spec, topo)
    if ends == "open":
        ref = k.tocsr()[topo.free][:, topo.free]
    else:
        ref = topo.t.T @ k @ topo.t
        # the map is the one fem.constraints builds from the DOF positions
        shaft = b.get_dofs(fm.mesh.boundaries["shaft"]).all()
        start = b.get_dofs(fm.mesh.boundaries["start"]).all()
        end = b.get_dofs(fm.mesh.boundaries["end"]).all()
        ext = fm.extent_rad
        slaves = match_periodic(b.doflocs, start, end, ext, G.pitch_m * ext / (2 * math.pi), 1e-9)
        t, _ = transformation(b.N, shaft, start, slaves, rotation_z(ext))
        assert abs(t - topo.t).max() == 0.0
    got = topo.reduction.reduce(k)
    assert got.shape == ref.shape
    assert abs(got - ref).max() <= 1e-13 * abs(ref).max()
    assert got.has_sorted_indices


def test_upper_triangle_equals_scipy_triu():
    rng = np.random.default_rng(0)
    a = sp.random(300, 300, density=0.05, random_state=rng, format="csr")
    a = (a + a.T).tocsr()
    a.sort_indices()
    got = blocks.upper_triangle(a)
    ref = sp.triu(a, format="csr")
    assert abs(got - ref).max() == 0.0 and got.nnz == ref.nnz


def test_upper_blocks_hold_the_upper_triangle_once():
    """The upper block triangle of a symmetric BSR matrix: together with its transpose, less the
    diagonal blocks counted twice, it is the matrix; its scalar upper triangle is scipy's triu."""
    rng = np.random.default_rng(2)
    a = sp.random(120, 120, density=0.08, random_state=rng, format="csr")
    a = (a + a.T + sp.eye(120)).tobsr(blocksize=(3, 3))
    a.sort_indices()
    u = blocks.upper_blocks(a)
    diag = sp.block_diag([a.tocsr()[3 * i:3 * i + 3, 3 * i:3 * i + 3] for i in range(40)])
    assert abs(u + u.T - diag - a).max() == 0.0
    assert abs(sp.triu(u) - sp.triu(a)).max() == 0.0 and sp.tril(u, -3).nnz == 0


def test_node_pattern_of_sorted_pairs_is_the_sorted_case_of_np_unique():
    """The fast path (pairs already strictly increasing) gives what the sorting path gives."""
    rng = np.random.default_rng(3)
    rows, cols = np.divmod(np.unique(rng.integers(0, 50 * 50, 400)), 50)
    fast, pos = blocks.node_pattern(rows, cols, 50)
    assert np.array_equal(pos, np.arange(rows.size))
    perm = rng.permutation(rows.size)
    slow, pos_slow = blocks.node_pattern(rows[perm], cols[perm], 50)  # not sorted: np.unique
    np.testing.assert_array_equal(fast.indptr, slow.indptr)
    np.testing.assert_array_equal(fast.indices, slow.indices)
    np.testing.assert_array_equal(pos_slow, perm)
    dense = np.zeros((50, 50), dtype=bool)
    dense[rows, cols] = True
    assert np.array_equal(np.diff(fast.indptr), dense.sum(axis=1))


def test_sorted_unique_equals_np_unique():
    rng = np.random.default_rng(4)
    key = rng.integers(0, 300, 2000)
    uniq, inv = blocks.sorted_unique(key)
    ref, ref_inv = np.unique(key, return_inverse=True)
    np.testing.assert_array_equal(uniq, ref)
    np.testing.assert_array_equal(inv, ref_inv)


@pytest.mark.parametrize("name", list(ELEMENTS))
def test_element_pattern_equals_np_unique_of_the_elements_node_pairs(name):
    """The pattern from each element's nodes in increasing order (one sorted run per element) is
    np.unique of the element node pairs in the elements' own order: the same CSR, and every
    pair's block position (the former construction)."""
    spec = ELEMENTS[name]
    fm = _mesh(spec.mesh_kind, extent_deg=30.0, circumferential_elements=3)
    b = Basis(fm.mesh, spec.make(), intorder=spec.intorder)
    nodes = b.element_dofs.T
    nel, nb = nodes.shape
    got = blocks.element_pattern(nodes, b.N)
    key = np.repeat(nodes, nb, axis=1).ravel().astype(np.int64) * b.N + np.tile(nodes, (1, nb)).ravel()
    uniq, pos = np.unique(key, return_inverse=True)
    np.testing.assert_array_equal(got.nodes.indices, uniq % b.N)
    np.testing.assert_array_equal(np.diff(got.nodes.indptr), np.bincount(uniq // b.N, minlength=b.N))
    np.testing.assert_array_equal(got.pos, pos.reshape(nel, nb, nb))
