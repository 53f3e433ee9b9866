"""The Gmsh engine and its traps: twists below pi, pitch 0 merging a cut ring's end faces, session hygiene."""

from __future__ import annotations

import math

import gmsh
import numpy as np
import pytest

from mesh import FlightGeometry, MeshError, ThicknessProfile, build_flight
from mesh.build import make_spec
from mesh.gmsh_engine import _build, twist_chunks
from mesh.gmsh_session import gmsh_session
from mesh.grid import layer_heights, radial_grid
from mesh.measure import face_area_m2, mesh_volume_m3

RI, RA, T = 0.02, 0.10, 0.008
PROF = ThicknessProfile.linear(RI, 0.010, RA, 0.005)


def _sorted_nodes(fm):
    i, j, k = fm.node_index
    return fm.mesh.p[:, np.lexsort((k, i, j))]


@pytest.mark.parametrize("extent_deg", [1.0, 179.9, 180.0, 181.0, 360.0, 1080.0])
def test_gmsh_nodes_are_the_parameterisation(extent_deg):
    """Gmsh's twisted extrusion places the nodes where the numpy parameterisation does."""
    geom = FlightGeometry(RI, RA, 0.15, thickness_basis="axial")
    a = build_flight(geom, PROF, extent_deg=extent_deg, engine="gmsh", hardfacing_thickness_m=0.002)
    b = build_flight(geom, PROF, extent_deg=extent_deg, engine="numpy", hardfacing_thickness_m=0.002)
    assert a.mesh.t.shape == b.mesh.t.shape
    assert np.abs(_sorted_nodes(a) - _sorted_nodes(b)).max() <= 1e-12
    ref = math.radians(extent_deg) * (RA - RI) * (RI * (2 * 0.010 + 0.005) + RA * (0.010 + 2 * 0.005)) / 6
    assert mesh_volume_m3(a) == pytest.approx(ref, rel=1e-3)


def test_twist_chunks_stay_below_pi():
    d = math.radians(3.0)
    chunks = twist_chunks(360, d)  # three turns of 3-degree elements
    assert sum(chunks) == 360 and max(chunks) * d < math.pi and len(chunks) == 9
    assert twist_chunks(1, math.radians(2.0)) == [1]
    with pytest.raises(MeshError, match="max_rad = 3.14"):
        twist_chunks(10, d, max_rad=math.pi)
    with pytest.raises(MeshError, match="circumferential element angle = 190 deg"):
        twist_chunks(1, math.radians(190.0))


def _unlayered_twist_volume(total_deg: float, pieces: int) -> float:
    """Volume of Gmsh's free tetrahedral mesh of the rectangular section twisted in ``pieces`` twists."""
    ang = math.radians(total_deg) / pieces
    with gmsh_session() as g:
        geo = g.model.geo
        p = [geo.addPoint(RI, 0, 0), geo.addPoint(RA, 0, 0), geo.addPoint(RA, 0, T), geo.addPoint(RI, 0, T)]
        cur = [(2, geo.addPlaneSurface([geo.addCurveLoop([geo.addLine(p[i], p[(i + 1) % 4]) for i in range(4)])]))]
        for _ in range(pieces):
            cur = [geo.twist(cur, 0, 0, 0, 0, 0, 0.15 * ang / (2 * math.pi), 0, 0, 1, ang)[0]]
        geo.synchronize()
        g.option.setNumber("Mesh.MeshSizeMax", 0.006)
        g.model.mesh.generate(3)
        _, en = g.model.mesh.getElementsByType(4)
        tags, xyz, _ = g.model.mesh.getNodes()
        pos = np.zeros(int(tags.max()) + 1, dtype=int)
        pos[tags.astype(int)] = np.arange(tags.size)
        x = xyz.reshape(-1, 3)[pos[en.astype(int)].reshape(-1, 4)]
        e1, e2, e3 = x[:, 1] - x[:, 0], x[:, 2] - x[:, 0], x[:, 3] - x[:, 0]
        return float(np.abs(np.einsum("ij,ij->i", e1, np.cross(e2, e3))).sum() / 6)


def test_twist_trap_beyond_pi_breaks_the_solid_and_chaining_fixes_it():
    """The trap itself (Gmsh 4.15): one geo.twist of 270 deg gives a wrong solid; three of 90 deg do not."""
    ref = math.radians(270.0) * T * (RA**2 - RI**2) / 2
    assert abs(_unlayered_twist_volume(270.0, 1) / ref - 1) > 0.01
    assert abs(_unlayered_twist_volume(270.0, 3) / ref - 1) < 0.005
    fm = build_flight(FlightGeometry(RI, RA, 0.15, thickness_basis="axial"), ThicknessProfile.constant(T), extent_deg=270.0)
    assert mesh_volume_m3(fm) == pytest.approx(ref, rel=1e-3)


def test_pitch_zero_trap_merges_end_faces_and_the_builder_avoids_it():
    geom = FlightGeometry(RI, RA, 0.0, thickness_basis="axial")
    prof = ThicknessProfile.constant(T)
    spec = make_spec(geom, prof, extent_deg=360.0, turns=None, start_deg=0.0, kind="hex", radial_elements=4,
                     circumferential_elements=None, thickness_layers=2, hardfacing_layers=1, radial_grading=1.2,
                     thickness_floor_m=None, hardfacing_thickness_m=None, engine="gmsh")
    radii, _ = radial_grid(geom, spec, prof)
    heights = layer_heights(geom, spec, prof, radii, None)
    structured = radii.size * (spec.circumferential_elements + 1) * (spec.layers + 1)
    # the trap: a flat full-turn twist with Gmsh's defaults glues the end face onto the start face
    _, _, hexes = _build(geom, spec, radii, heights, lead=0.0)
    assert np.unique(hexes).size == structured - radii.size * (spec.layers + 1)
    # the builder keeps a cut ring: distinct start and end nodes at the same place
    fm = build_flight(geom, prof, turns=1, radial_elements=4)
    assert fm.mesh.p.shape[1] == structured
    s, e = fm.periodic_pairs()
    assert np.intersect1d(s, e).size == 0
    np.testing.assert_allclose(fm.mesh.p[:, s], fm.mesh.p[:, e], atol=1e-15)
    assert face_area_m2(fm, "start") == pytest.approx((RA - RI) * T, rel=1e-12)
    assert face_area_m2(fm, "carrying") == pytest.approx(math.pi * (RA**2 - RI**2), rel=1e-3)


@pytest.mark.parametrize("pitch", [1e-9, 1e-4, 0.004])
def test_pitch_tending_to_zero_keeps_the_ring_cut(pitch):
    """Below Gmsh's tolerance and below twice the thickness: still a cut ring with all its nodes."""
    fm = build_flight(FlightGeometry(RI, RA, pitch, thickness_basis="axial"), ThicknessProfile.constant(T), turns=1, radial_elements=4)
    s, e = fm.periodic_pairs()
    assert fm.mesh.p.shape[1] == 5 * 121 * 3 and np.intersect1d(s, e).size == 0
    np.testing.assert_allclose(fm.mesh.p[2, e] - fm.mesh.p[2, s], pitch, rtol=1e-6, atol=1e-15)
    assert mesh_volume_m3(fm) == pytest.approx(math.pi * T * (RA**2 - RI**2), rel=1e-3)


def test_session_finalises_even_on_error_and_respects_a_callers_gmsh():
    assert not gmsh.isInitialized()
    with pytest.raises(ZeroDivisionError):
        with gmsh_session():
            assert gmsh.isInitialized()
            1 / 0
    assert not gmsh.isInitialized()
    build_flight(FlightGeometry(RI, RA, 0.15, thickness_basis="axial"), PROF, extent_deg=2.0)
    assert not gmsh.isInitialized()
    gmsh.initialize([], readConfigFiles=False, interruptible=False)
    try:
        gmsh.model.add("callers")
        before = gmsh.model.list()
        build_flight(FlightGeometry(RI, RA, 0.15, thickness_basis="axial"), PROF, extent_deg=2.0)
        assert gmsh.isInitialized() and gmsh.model.list() == before
        assert gmsh.model.getCurrent() == "callers"
    finally:
        gmsh.finalize()


def _sector_volume(seed: int) -> float:
    fm = build_flight(FlightGeometry(RI, RA, 0.15 + 0.01 * seed, thickness_basis="axial"), PROF, extent_deg=2.0)
    return mesh_volume_m3(fm)


def test_builds_in_worker_processes():
    from concurrent.futures import ProcessPoolExecutor
    import multiprocessing as mp

    with ProcessPoolExecutor(max_workers=2, mp_context=mp.get_context("spawn")) as pool:
        vols = list(pool.map(_sector_volume, range(4)))
    ref = math.radians(2.0) * (RA - RI) * (RI * (2 * 0.010 + 0.005) + RA * (0.010 + 2 * 0.005)) / 6
    np.testing.assert_allclose(vols, ref, rtol=1e-3)


@pytest.mark.parametrize("hardfacing_m", [None, 0.002])
def test_a_kept_gmsh_topology_equals_a_fresh_build_of_another_geometry(hardfacing_m):
    """mesh.gmsh_engine keeps Gmsh's topology by the grid's counts: a second geometry on the
    same grid and twist sense (other radii, pitch, thickness, grading; a steep pitch) gets
    exactly the connectivity, node indices and positions a fresh Gmsh build gives it."""
    from mesh import gmsh_engine

    others = [FlightGeometry(0.03, 0.12, 0.40), FlightGeometry(0.025, 0.09, 0.22, handedness="left"),
              FlightGeometry(RI, RA, 0.012)]
    kw = dict(extent_deg=30.0, radial_elements=6, circumferential_elements=5, thickness_layers=2,
              engine="gmsh", hardfacing_thickness_m=hardfacing_m)
    for geom, prof in zip(others, (ThicknessProfile.constant(0.012), PROF, ThicknessProfile.constant(0.004))):
        gmsh_engine._TOPOLOGIES.clear()
        fresh = build_flight(geom, prof, radial_grading=1.1, **kw)
        gmsh_engine._TOPOLOGIES.clear()
        build_flight(FlightGeometry(RI, RA, 0.15, handedness=geom.handedness), PROF, **kw)  # fills it
        n_kept = len(gmsh_engine._TOPOLOGIES)
        kept = build_flight(geom, prof, radial_grading=1.1, **kw)
        assert len(gmsh_engine._TOPOLOGIES) == n_kept  # no new Gmsh run for the same grid
        np.testing.assert_array_equal(kept.mesh.t, fresh.mesh.t)
        np.testing.assert_array_equal(kept.node_index, fresh.node_index)
        np.testing.assert_array_equal(kept.mesh.p, fresh.mesh.p)
