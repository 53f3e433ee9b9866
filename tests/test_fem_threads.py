"""fem.threads: the element ranges of an assembly on worker threads give the one-thread matrix."""

from __future__ import annotations

import multiprocessing as mp

import numpy as np
import pytest

import fem
import mesh as meshpkg
from fem import blocks, threads
from fem.analysis import topology
from fem.cells import cell_values
from fem.elements import ELEMENTS

MAT = fem.Material()


@pytest.fixture(autouse=True)
def _back_to_the_rule():
    yield
    threads.limit(None)


@pytest.mark.parametrize("n, largest, t", [(0, 10, 2), (5, 10, 2), (255, 2048, 2), (256, 2048, 2), (1000, 2048, 3),
                                           (1000, 300, 2), (9600, 2048, 8)])
def test_ranges_cover_every_item_once_in_order(n, largest, t):
    spans = threads.ranges(n, largest, t)
    covered = np.concatenate([np.arange(lo, hi) for lo, hi in spans])
    np.testing.assert_array_equal(covered, np.arange(n))
    assert all(hi - lo <= largest for lo, hi in spans)
    # as many ranges as threads where each gets MIN_ELEMENTS, fewer below, more only for the memory bound
    want = max(1, min(t, n // threads.MIN_ELEMENTS))
    assert len(spans) == max(want, -(-n // largest)) or n == 0


def test_count_follows_omp_num_threads(monkeypatch):
    monkeypatch.setenv("OMP_NUM_THREADS", "1")
    assert threads.count() == 1
    monkeypatch.setenv("OMP_NUM_THREADS", "3")
    assert threads.count() == 3
    threads.limit(2)
    assert threads.count() == 2
    with pytest.raises(ValueError, match="allowed >= 1"):
        threads.limit(0)


def test_run_returns_in_span_order_from_the_threads():
    threads.limit(2)
    got = threads.run(lambda lo, hi: (lo, hi, np.arange(lo, hi).sum()), [(0, 3), (3, 7), (7, 8)])
    assert got == [(0, 3, 3), (3, 7, 18), (7, 8, 7)]


def test_upper_triangle_on_two_threads_equals_one_thread():
    """The jam scene's kind of model (an open turn of HexS2, 288 elements: two ranges of 144): the upper
    block triangle of K_r assembled on two threads equals the one-thread sum to round-off (the two
    ranges' scatters are added once more)."""
    fm = meshpkg.build_flight(meshpkg.FlightGeometry(0.02, 0.1, 0.15), meshpkg.ThicknessProfile.constant(0.008),
                              kind="hex", radial_elements=4, thickness_layers=2, extent_deg=360.0,
                              circumferential_elements=36, engine="numpy")
    spec = ELEMENTS["HexS2"]
    topo = topology(fm, "HexS2", "open")
    basis = cell_values(fm.mesh, spec.make(), topo.element_dofs, topo.n_scalar, intorder=spec.intorder)
    assert basis.dx.shape[0] == 288
    threads.limit(1)
    one = blocks.stiffness(basis, topo.upper, MAT.lame_lambda_pa, MAT.shear_modulus_pa)
    threads.limit(2)
    assert len(threads.ranges(288, 288)) == 2  # blocks.stiffness: one range per thread, at most nel
    two = blocks.stiffness(basis, topo.upper, MAT.lame_lambda_pa, MAT.shear_modulus_pa)
    np.testing.assert_array_equal(two.indptr, one.indptr)
    np.testing.assert_array_equal(two.indices, one.indices)
    np.testing.assert_allclose(two.data, one.data, rtol=0, atol=1e-15 * np.abs(one.data).max())
    assert not np.array_equal(two.data, 0.0 * one.data)


def _child(q):
    q.put(threads.run(lambda lo, hi: hi - lo, [(0, 2), (2, 5)]))


@pytest.mark.skipif("fork" not in mp.get_all_start_methods(), reason="no fork here")
def test_a_forked_child_makes_its_own_pool():
    """The parent's pool has threads; a forked child has none of them and must not wait on them."""
    threads.limit(2)
    threads.run(lambda lo, hi: hi - lo, [(0, 1), (1, 2)])  # the parent's pool exists now
    ctx = mp.get_context("fork")
    q = ctx.Queue()
    p = ctx.Process(target=_child, args=(q,))
    p.start()
    p.join(30)
    assert p.exitcode == 0
    assert q.get(timeout=5) == [2, 3]


def test_the_scatter_values_are_long_enough_for_every_thread():
    """``blocks._ones`` grown by threads asking for different lengths at once: each gets n ones."""
    from concurrent.futures import ThreadPoolExecutor

    sizes = [int(s) for s in np.random.default_rng(3).integers(1, 200_000, 400)]
    with ThreadPoolExecutor(4) as pool:
        got = list(pool.map(lambda n: (n, blocks._ones(n)), sizes))
    assert all(a.size == n and a[-1] == 1.0 and not a.flags.writeable for n, a in got)
