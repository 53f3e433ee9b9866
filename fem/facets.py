"""Facet integrals on morphed meshes, without repeating skfem's FacetBasis set-up.

A stock ``FacetBasis`` construction spends almost all of its time in
``MappingIsoparametric.invF``: Newton iterations that locate every facet quadrature point
in its parent element, twice per construction. Those reference coordinates depend on the
topology only: the parent element's map restricted to one of its faces is that face's own
(bilinear or affine) map, whatever the node positions. So they follow exactly from
which parent vertex each facet node is, once per topology and facet set (a cold mesh pays
no Newton iteration either), and each new geometry (a morphed mesh of the life loop) needs only the parent's forward map and Jacobian at the known reference
points (``fem.cells.gathered_jacobians``, one vectorised pass), the normals from J^-T, and
the surface measure by Nanson's formula: no Newton iterations, no per-node Python loops.

:class:`FacetValues` offers the part of skfem's ``FacetBasis`` interface that
``fem.loads.facet_load`` and the recovery use (``global_coordinates()``, ``normals``,
``basis``, ``Nbfun``, ``dx``, ``tind``, ``element_dofs``); tests check it against a
stock ``FacetBasis`` on a morphed mesh to round-off.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from .cache import LruCache, array_key
from .cells import dofs, gathered_jacobians, quadrature_rule
from .errors import FemError

#: Facet reference data by mesh connectivity, facets, element and quadrature order.
FACET_REFERENCES: LruCache[FacetReference] = LruCache(16)


@dataclass(frozen=True, eq=False)
class FacetReference:
    """What depends on the topology only: facets, parents, reference points, basis values."""

    find: np.ndarray  # facet indices
    tind: np.ndarray  # parent element of each facet
    X: np.ndarray  # quadrature points on the reference facet (dim - 1, nq)
    W: np.ndarray  # their weights (nq,)
    Y: np.ndarray  # the same points in each parent's reference element (dim, nf, nq)
    n_ref: np.ndarray  # outward reference normal of each facet in its parent (dim, nf)
    phi: np.ndarray  # parent basis values at Y (nb, nf, nq): mapping-independent for H1
    element_dofs: np.ndarray  # (nb, nf)
    nodes: np.ndarray  # vertices of each parent (nv, nf)
    geo_n: np.ndarray  # the parent's geometric (vertex) basis values at Y (nv, nf, nq)
    geo_dn: np.ndarray  # and their reference gradients (nv, dim, nf, nq)
    area_ratio: np.ndarray  # facet-reference to parent-reference face area (nf, nq): Nanson's formula


@dataclass(frozen=True, eq=False)
class FacetValues:
    """Facet quadrature data of one geometry (duck-types skfem's FacetBasis where used)."""

    ref: FacetReference
    x: np.ndarray  # (dim, nf, nq) global coordinates
    normals: np.ndarray  # (dim, nf, nq) outward unit normals
    dx: np.ndarray  # (nf, nq) surface measure times weights

    def global_coordinates(self) -> np.ndarray:
        return self.x

    @property
    def basis(self):
        return [(self.ref.phi[a],) for a in range(self.ref.phi.shape[0])]

    @property
    def values(self) -> np.ndarray:
        """The basis values (nb, nf, nq) at once (``basis`` builds a list of all of them per access)."""
        return self.ref.phi

    @property
    def Nbfun(self) -> int:  # noqa: N802 - skfem's name
        return self.ref.phi.shape[0]

    @property
    def tind(self) -> np.ndarray:
        return self.ref.tind

    @property
    def element_dofs(self) -> np.ndarray:
        return self.ref.element_dofs


def facet_reference(mesh, elem, facets, intorder: int) -> FacetReference:
    """The cached :class:`FacetReference` of ``facets`` (built on first use)."""
    f = np.asarray(facets)
    key = (array_key(mesh.t), array_key(f), type(elem).__name__, intorder)
    return FACET_REFERENCES.get(key, lambda: _build_facet_reference(mesh, elem, f, intorder))


def _build_facet_reference(mesh, elem, f: np.ndarray, intorder: int) -> FacetReference:
    # What a stock FacetBasis(mesh, elem, facets=f, intorder=intorder) holds, without its two
    # Newton passes (MappingIsoparametric.invF) that locate the facet points in the parents.
    # The points come exactly from the vertex correspondence instead
    # (_exact_reference_points); tests/test_fem_cells.py checks
    # every field against the stock FacetBasis.
    find = np.asarray(f, dtype=np.int64)
    if find.ndim != 1 or (find.size and (find.min() < 0 or find.max() >= mesh.facets.shape[1])):
        raise FemError(f"facets = array of shape {find.shape}: allowed facet indices 0..{mesh.facets.shape[1] - 1}")
    tind = mesh.f2t[0, find]  # skfem's side 0 parent
    x_ref, w = quadrature_rule(mesh.brefdom, intorder)
    nref_all = mesh.elem.refdom.normals  # (n_faces_of_element, dim)
    local = np.argmax(mesh.t2f[:, tind] == find[None, :], axis=0)
    n_ref = nref_all[local].T.copy()
    # Y from the vertex correspondence is exact and independent of the geometry it was first
    # computed on, so every process gets the same bits (tests/test_fem_cells.py)
    y, area, (first, back) = _exact_reference_points(mesh, find, tind, x_ref)
    # facets that sit on their parents alike share their points Y: the bases are evaluated at one
    # facet of each kind and copied to the others, the same numbers (skfem's lbasis is a Python
    # call per basis function)
    ys = y[:, first]
    vel = mesh.elem()
    gn, gdn = zip(*(vel.lbasis(ys, k) for k in range(mesh.t.shape[0])))
    phi = np.stack([np.broadcast_to(elem.lbasis(ys, a)[0], ys.shape[1:]) for a in range(elem.doflocs.shape[0])])
    return FacetReference(
        find=find,
        tind=tind,
        X=x_ref,
        W=w,
        Y=y,
        n_ref=n_ref,
        phi=phi[:, back],
        element_dofs=dofs(mesh, elem).element_dofs[:, tind],
        nodes=mesh.t[:, tind],
        geo_n=np.stack(gn)[:, back],
        geo_dn=np.stack(gdn)[:, :, back],
        area_ratio=area / np.linalg.norm(n_ref, axis=0)[:, None],
    )


def _exact_reference_points(mesh, find: np.ndarray, tind: np.ndarray, x_ref: np.ndarray):
    """The facet quadrature points ``x_ref`` in their parents' reference coordinates, the
    area ratio |dY/ds x dY/dt| of the facet reference to the parent's reference face, and the
    facets' kinds (first, back): ``first`` one facet of each set of facets whose nodes are the
    same local vertices of their parents (the same points Y), ``back`` each facet's kind.

    The facet's reference map (skfem: bilinear ``ElementQuad1`` on a hexahedron's face,
    affine on a tetrahedron's, over the facet's nodes in ``mesh.facets`` order) sends each
    facet node to its vertex of the parent, whose reference coordinates are the parent's
    ``doflocs`` (0 or 1): Y(s, t) = sum_k N_k(s, t) xi_k, exact.
    """
    from skfem import ElementQuad1, ElementTriP1

    nodes_f = mesh.facets[:, find]  # (nvf, nf)
    par = mesh.t[:, tind]  # (nv, nf)
    loc = np.argmax(par[None, :, :] == nodes_f[:, None, :], axis=1)  # (nvf, nf) local vertex
    xi = mesh.elem().doflocs[loc]  # (nvf, nf, dim)
    bel = ElementQuad1() if nodes_f.shape[0] == 4 else ElementTriP1()
    ns, dns = zip(*(bel.lbasis(x_ref, k) for k in range(nodes_f.shape[0])))
    n, dn = np.stack(ns), np.stack(dns)  # (nvf, nq), (nvf, 2, nq)
    y = np.einsum("kfd,kq->dfq", xi, n)
    ds = np.einsum("kfd,kq->dfq", xi, dn[:, 0])
    dt = np.einsum("kfd,kq->dfq", xi, dn[:, 1])
    code = (loc * par.shape[0] ** np.arange(loc.shape[0])[:, None]).sum(axis=0)
    _, first, back = np.unique(code, return_index=True, return_inverse=True)
    return y, np.linalg.norm(np.cross(ds, dt, axis=0), axis=0), (first, back.reshape(-1))


def subset(ref: FacetReference, keep: np.ndarray) -> FacetReference:
    """The facets ``keep`` (a mask or indices over ``ref.find``) of ``ref``: every per-facet field
    indexed, the quadrature shared. A few facets of a cached reference (``fem.analysis.load_vector``:
    the carrying facets under a contact patch) without building a reference of their own."""
    k = np.asarray(keep)
    return FacetReference(
        find=ref.find[k],
        tind=ref.tind[k],
        X=ref.X,
        W=ref.W,
        Y=ref.Y[:, k],
        n_ref=ref.n_ref[:, k],
        phi=ref.phi[:, k],
        element_dofs=ref.element_dofs[:, k],
        nodes=ref.nodes[:, k],
        geo_n=ref.geo_n[:, k],
        geo_dn=ref.geo_dn[:, :, k],
        area_ratio=ref.area_ratio[k],
    )


def facet_points(mesh, ref: FacetReference) -> np.ndarray:
    """The facets' quadrature points (dim, nf, nq) on ``mesh``'s current geometry: the parent's forward
    map only (no Jacobian), as in :func:`geometry_values` (to round-off), by one batched product per
    facet, (dim x nv) times (nv x nq)."""
    x = np.matmul(mesh.p[:, ref.nodes].transpose(2, 0, 1), ref.geo_n.transpose(1, 0, 2))  # (nf, dim, nq)
    return x.transpose(1, 0, 2)


def facet_values(mesh, elem, facets, intorder: int) -> FacetValues:
    """Facet quadrature data of ``mesh``'s current geometry (see the module docstring)."""
    return geometry_values(mesh, facet_reference(mesh, elem, facets, intorder))


def geometry_values(mesh, ref: FacetReference) -> FacetValues:
    """The :class:`FacetValues` of the facets of ``ref`` (e.g. a :func:`subset`) on ``mesh``'s geometry."""
    xe = mesh.p[:, ref.nodes]  # (dim, nv, nf)
    x = np.einsum("ikf,kfq->ifq", xe, ref.geo_n)
    _, det, inv = gathered_jacobians(xe, ref.geo_dn)  # the parent's map at the facet points
    n = np.einsum("ijkl,ik->jkl", inv, ref.n_ref)  # inverse-transpose of DF on n_ref
    norm = np.linalg.norm(n, axis=0)
    # Nanson: da = |det J| |J^-T N_ref| dA_ref; the face-to-facet reference ratio is the topology's
    dx = np.abs(det) * norm * ref.area_ratio * ref.W[None, :]
    return FacetValues(ref=ref, x=x, normals=n / norm, dx=dx)


def facet_areas(mesh, facets, intorder: int = 2) -> np.ndarray:
    """The areas (nf,) of ``facets`` on ``mesh``'s current geometry from their own maps, which are the
    parents' maps restricted to the faces (module docstring): a triangle's exactly, a bilinear
    quadrilateral's as sum_q w_q |dx/ds x dx/dt| by the facet rule of degree ``intorder``, the same
    points and weights as ``facet_values(mesh, ElementHex1(), facets, intorder).dx.sum(axis=1)``, whose
    Nanson measure it equals to round-off (tests/test_fem_loads.py) without the parents' Jacobians."""
    x = mesh.p[:, mesh.facets[:, np.asarray(facets)]]  # (dim, nvf, nf)
    if x.shape[1] == 3:
        return 0.5 * np.linalg.norm(np.cross(x[:, 1] - x[:, 0], x[:, 2] - x[:, 0], axis=0), axis=0)
    _, w, dn = _quad_rule_gradients(mesh.brefdom, intorder)
    d = np.einsum("ikf,ksq->isfq", x, dn)  # (dim, 2, nf, nq) dx/ds, dx/dt
    return np.linalg.norm(np.cross(d[:, 0], d[:, 1], axis=0), axis=0) @ w


@lru_cache(maxsize=4)
def _quad_rule_gradients(refdom, intorder: int):
    """(points, weights, bilinear ``ElementQuad1`` gradients (4, 2, nq) there) of the facet rule."""
    from skfem import ElementQuad1

    x_ref, w = quadrature_rule(refdom, intorder)
    el = ElementQuad1()
    return x_ref, w, np.stack([el.lbasis(x_ref, k)[1] for k in range(4)])
