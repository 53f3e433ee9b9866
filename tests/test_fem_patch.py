"""The contact patch load (``fem.loads.PatchLoad``): where it acts, its split, its torque.

A lump pressed on the carrying face at the outer edge resists the flight's motion with
the normal force N (along -n) and the friction mu N (along the helix tangent d,
opposing the motion). Its moment against the rotation is the torque T the patch is
given. Independent references: with n = (s c sin, -s c cos, r) / rho and
d = (s r e_theta + c e_z) / rho (rho = sqrt(r^2 + c^2), c = H / 2 pi), the
circumferential resisting force per unit normal force is (c + mu r) / rho, so the patch's
resultant normal force is N = T / (r (c + mu r) / rho) up to the spread of r over the
patch (second order in its radial width), the friction is mu N, and the axial force is
N (mu c - r) / rho.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import fem
from fem.errors import FemError
from fem.loads import PatchLoad
from test_fem_support import sector

H, RA = 0.15, 0.10
C = H / (2 * math.pi)
MU = math.tan(math.radians(21.77))
T = 100.0


def _patch(centre_deg=15.0, width_m=0.004):
    return PatchLoad(centre_angle_rad=math.radians(centre_deg), half_angle_rad=0.008 / RA,
                     inner_radius_m=RA - width_m, outer_radius_m=RA, torque_nm=T, friction=MU)


def test_patch_torque_split_and_place():
    sm = sector(pitch=H, t=0.008, extent_deg=30.0, nr=20, nc=30, nl=1)
    res = fem.solve(sm, fem.Material(), fem.Loads(patch=_patch()), ends="open")
    assert res.applied_moment_nm[2] == pytest.approx(T, rel=1e-12)      # right-handed: +z resists
    assert res.reaction_moment_nm[2] == pytest.approx(-T, rel=1e-8)     # the clamp takes it
    r = RA - 0.002
    rho = math.hypot(r, C)
    n_force = T / (r * (C + MU * r) / rho)
    f = res.applied_load_n
    assert f[2] == pytest.approx(n_force * (MU * C - r) / rho, rel=2e-3)
    assert np.linalg.norm(f) == pytest.approx(n_force * math.hypot(1, MU), rel=2e-3)
    # it acts where it was put: the horizontal resultant points along -s e_theta's opposite at 15 deg
    th = math.radians(15.0)
    e_theta = np.array([-math.sin(th), math.cos(th)])
    assert np.dot(f[:2], e_theta) / np.linalg.norm(f[:2]) == pytest.approx(1.0, abs=2e-3)


def test_patch_is_on_the_turn_of_its_centre():
    """Two turns: the patch at 400 deg loads the second turn only (unwrapped by z)."""
    sm = sector(pitch=H, t=0.008, extent_deg=720.0, nr=6, nc=240, nl=1)
    mesh = sm.mesh
    res = fem.solve(sm, fem.Material(), fem.Loads(patch=_patch(centre_deg=400.0)), ends="open")
    assert res.applied_moment_nm[2] == pytest.approx(T, rel=1e-12)
    # the axial load sits at the second turn's height: its moment about z = s c theta_c
    from skfem import Basis
    from fem.elements import element_spec
    from fem.analysis import load_vector
    spec = element_spec("HexS2")
    b = Basis(mesh, spec.make(), intorder=spec.intorder)
    f, *_ = load_vector(sm, b, spec, fem.Material(), fem.Loads(patch=_patch(centre_deg=400.0)))
    loaded = np.abs(f.reshape(-1, 3)).sum(axis=1) > 0
    z = b.doflocs[2, loaded]
    assert z.min() > C * math.radians(390) and z.max() < C * math.radians(410) + 0.008


def test_patch_off_the_mesh_is_refused():
    sm = sector(pitch=H, t=0.008, extent_deg=30.0, nr=4, nc=4, nl=1)
    with pytest.raises(FemError, match="patch"):
        fem.solve(sm, fem.Material(), fem.Loads(patch=_patch(centre_deg=180.0)), ends="open")


@pytest.mark.parametrize("hand", ["right", "left"])
@pytest.mark.parametrize("centre_deg, inner, outer", [
    (15.5, 0.085, 0.097),   # straddles element boundaries in both directions
    (15.0, 0.09, 0.10),     # exactly the outermost radial element (the jam's spread patch), centred on a node
    (0.3, 0.021, 0.1),      # the whole width, cut by the start face
])
def test_patch_load_on_its_facets_equals_the_whole_face(hand, centre_deg, inner, outer):
    """fem.analysis.load_vector evaluates a patch alone on the facets it loads only: the load vector,
    its resultant and moment are the whole carrying face's to round-off, and the clamp takes it all."""
    from fem import assembly
    from fem.analysis import carrying_values, load_vector
    from fem.elements import element_spec
    from fem.facets import facet_values
    from fem.loads import facet_load
    from skfem import Basis

    sm = sector(pitch=H, t=0.008, extent_deg=30.0, nr=8, nc=30, nl=1, handedness=hand)
    mesh, spec = sm.mesh, element_spec("HexS2")
    patch = PatchLoad(centre_angle_rad=math.radians(centre_deg), half_angle_rad=math.radians(1.7),
                      inner_radius_m=inner, outer_radius_m=outer, torque_nm=T, friction=MU)
    loads = fem.Loads(patch=patch)
    b = Basis(mesh, spec.make(), intorder=spec.intorder)
    f, _, fe_face, fb = load_vector(sm, b, spec, fem.Material(), loads)
    whole = facet_values(mesh, spec.make(), mesh.boundaries["carrying"], spec.intorder)
    fe_whole = facet_load(whole, loads, sm.geometry)
    f_whole = np.zeros(3 * b.N)
    np.add.at(f_whole, assembly.vector_dofs(whole.element_dofs).ravel(), fe_whole.ravel())
    assert 0 < fb.dx.shape[0] < whole.dx.shape[0]
    np.testing.assert_allclose(f, f_whole, rtol=0, atol=1e-13 * np.abs(f_whole).max())
    loaded = np.abs(fe_whole).sum(axis=1) > 0
    assert set(whole.ref.find[loaded]) <= set(fb.ref.find)  # every loaded facet is kept
    assert carrying_values(mesh, spec, fem.Loads(patch=patch, uniform_pressure_pa=1.0),
                           sm.geometry).dx.shape == whole.dx.shape  # another load: the whole face
    res = fem.solve(sm, fem.Material(), loads, ends="open")
    np.testing.assert_allclose(res.reaction_n, -res.applied_load_n, atol=1e-9 * np.linalg.norm(res.applied_load_n))
    np.testing.assert_allclose(res.reaction_moment_nm, -res.applied_moment_nm, atol=1e-9 * T)
