"""Cell quadrature data of a morphed mesh: only the geometry is recomputed.

A stock ``skfem.CellBasis`` recomputes on every new mesh the reference basis values and gradients (``Element.lbasis``, one Python call per
basis function and quadrature set), the Jacobian entry by entry (``MappingIsoparametric.J``,
a Python loop over the geometric nodes for each of the 9 entries), then ``detDF`` and
``invDF`` from it, and the DOF numbering. On the morphed meshes of the life loop only the
node positions change, so:

- :class:`CellReference` holds what depends on the element, the quadrature and the topology
  only: reference values ``phi`` and gradients ``dphi`` of the element's basis, the
  geometric (vertex) element's gradients ``dN`` and values ``N`` at the quadrature points,
  and the DOF numbering. It is cached per topology (LRU).
- :func:`cell_values` computes, per geometry, J = sum_k x_k (x) grad N_k at every quadrature
  point of every element in one ``einsum``; det J and J^-1 by the cofactor formula in one
  vectorised pass (the same formula as skfem's ``MappingIsoparametric.detDF`` / ``invDF``);
  the physical gradients J^-T dphi in one ``einsum``.

:class:`CellValues` offers the part of skfem's ``CellBasis`` interface that ``fem`` uses
(``basis[a][0].grad``, ``basis[a][0].value``, ``dx``, ``Nbfun``, ``N``, ``element_dofs``,
``global_coordinates()``, ``doflocs``, ``elem``); ``tests/test_fem_cells.py`` checks it
against a fresh stock ``CellBasis`` on a morphed mesh to round-off, for every element.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property, lru_cache

import numpy as np

from .cache import LruCache, array_key
from .errors import FemError

#: Cell reference data by mesh connectivity, element and quadrature.
CELL_REFERENCES: LruCache[CellReference] = LruCache(16)


@dataclass(frozen=True, eq=False)
class CellReference:
    """What depends on the element, the quadrature points and the mesh topology only."""

    elem: object  # the skfem element
    X: np.ndarray  # reference quadrature points (dim, nq)
    W: np.ndarray  # weights (nq,)
    phi: np.ndarray  # basis values (nb, nq)
    dphi: np.ndarray  # reference basis gradients (nb, dim, nq)
    geo_n: np.ndarray  # geometric (vertex) basis values (nv, nq)
    geo_dn: np.ndarray  # geometric basis gradients (nv, dim, nq)
    geo_at_dofs: np.ndarray  # geometric basis values at the element's reference DOF locations (nv, nloc)
    element_dofs: np.ndarray  # (nb, nel)
    n_dofs: int  # scalar DOFs (skfem's ``Basis.N``)


@dataclass(frozen=True, eq=False)
class CellValues:
    """Cell quadrature data of one geometry (duck-types skfem's CellBasis where fem uses it)."""

    ref: CellReference
    p: np.ndarray  # mesh vertices (dim, nv_mesh)
    t: np.ndarray  # connectivity (nv, nel)
    grads: np.ndarray  # physical gradients (nb, dim, nel, nq)
    dx: np.ndarray  # |det J| w (nel, nq)

    @property
    def elem(self):
        return self.ref.elem

    @property
    def Nbfun(self) -> int:  # noqa: N802 - skfem's name
        return self.ref.phi.shape[0]

    @property
    def N(self) -> int:  # noqa: N802 - skfem's name
        return self.ref.n_dofs

    @property
    def element_dofs(self) -> np.ndarray:
        return self.ref.element_dofs

    @cached_property
    def basis(self) -> list:
        from skfem.element import DiscreteField

        nel, nq = self.dx.shape
        return [
            (DiscreteField(value=np.broadcast_to(self.ref.phi[a], (nel, nq)), grad=self.grads[a]),)
            for a in range(self.Nbfun)
        ]

    def global_coordinates(self) -> np.ndarray:
        """Quadrature points in physical space (dim, nel, nq)."""
        return np.einsum("ike,kq->ieq", self.p[:, self.t], self.ref.geo_n)

    @cached_property
    def doflocs(self) -> np.ndarray:
        """Physical location of every scalar DOF (dim, N)."""
        loc = np.einsum("ike,kd->ide", self.p[:, self.t], self.ref.geo_at_dofs)  # (dim, nloc, nel)
        out = np.zeros((loc.shape[0], self.N))
        out[:, self.ref.element_dofs] = loc
        return out


def cell_reference(
    mesh, elem, quadrature: tuple[np.ndarray, np.ndarray], element_dofs: np.ndarray, n_dofs: int
) -> CellReference:
    """The cached :class:`CellReference` of ``elem`` on ``mesh``'s topology at ``quadrature``."""
    x_ref, w = (np.asarray(q, dtype=float) for q in quadrature)
    key = (array_key(mesh.t), type(elem).__name__, x_ref.tobytes(), w.tobytes())
    return CELL_REFERENCES.get(key, lambda: _build_cell_reference(mesh, elem, x_ref, w, element_dofs, n_dofs))


def _build_cell_reference(mesh, elem, x_ref: np.ndarray, w: np.ndarray, element_dofs, n_dofs: int) -> CellReference:
    vel = mesh.elem()  # the geometric element of the mesh (ElementHex1, ElementTetP1)
    phi, dphi = zip(*(elem.lbasis(x_ref, a) for a in range(elem.doflocs.shape[0])))
    gn, gdn = zip(*(vel.lbasis(x_ref, k) for k in range(mesh.t.shape[0])))
    at_dofs = np.stack([vel.lbasis(elem.doflocs.T, k)[0] for k in range(mesh.t.shape[0])])
    return CellReference(
        elem=elem,
        X=x_ref,
        W=w,
        phi=np.stack(phi),
        dphi=np.stack(dphi),
        geo_n=np.stack(gn),
        geo_dn=np.stack(gdn),
        geo_at_dofs=at_dofs,
        element_dofs=np.asarray(element_dofs),
        n_dofs=int(n_dofs),
    )


def jacobians(p: np.ndarray, t: np.ndarray, geo_dn: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """J (3, 3, nel, nq), det J (nel, nq) and J^-1 (3, 3, nel, nq) in one pass.

    J_ij = sum_k x_i(k) dN_k/dX_j at the same reference points in every element
    (``geo_dn`` (nv, 3, nq)): one matrix product, the vertex coordinates (3 nel x nv) times the
    gradients (nv x 3 nq); det J and J^-1 by the cofactors. See :func:`gathered_jacobians`.
    """
    nv, dim, nq = geo_dn.shape
    x = p[:, t].transpose(0, 2, 1).reshape(-1, nv)  # (3 nel, nv)
    jac = (x @ geo_dn.reshape(nv, dim * nq)).reshape(p.shape[0], t.shape[1], dim, nq)
    return _det_inv(np.ascontiguousarray(jac.transpose(0, 2, 1, 3)))


def gathered_jacobians(xe: np.ndarray, geo_dn: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The same with element vertex coordinates ``xe`` (3, nv, nel) and per-element reference
    points (``geo_dn`` (nv, 3, nel, nq), e.g. facet points located in their parents)."""
    return _det_inv(np.einsum("ike,kjeq->ijeq", xe, geo_dn))


def _det_inv(jac: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """det and inverse by cofactors (adj J / det J), the formula of skfem's
    ``MappingIsoparametric.detDF`` / ``invDF``, vectorised over elements and points."""
    (a0, a1, a2), (b0, b1, b2), (c0, c1, c2) = jac  # the rows a, b, c of J
    # cof[i] = the i-th row of the cofactor matrix: b x c, c x a, a x b
    cof = np.array(
        [
            [b1 * c2 - b2 * c1, b2 * c0 - b0 * c2, b0 * c1 - b1 * c0],
            [c1 * a2 - c2 * a1, c2 * a0 - c0 * a2, c0 * a1 - c1 * a0],
            [a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0],
        ]
    )
    det = a0 * cof[0, 0] + a1 * cof[0, 1] + a2 * cof[0, 2]
    if np.any(det == 0.0):
        raise FemError(
            "mesh elements = degenerate: allowed elements with a non-zero Jacobian determinant "
            "(the flight is worn to a film or an element is a sliver)"
        )
    # (J^-1)_ji = cof_ij / det: cof[i] is the i-th row of the cofactor matrix
    inv = np.swapaxes(cof, 0, 1) / det
    return jac, det, inv


@lru_cache(maxsize=8)
def quadrature_rule(refdom, intorder: int) -> tuple[np.ndarray, np.ndarray]:
    """skfem's rule of degree ``intorder`` on ``refdom`` (cells or facets), computed once."""
    from skfem.quadrature import get_quadrature

    return get_quadrature(refdom, intorder)


#: skfem's DOF numbering (``Dofs``) by connectivity and element: a function of the topology only.
DOFS: LruCache = LruCache(8)


def dofs(mesh, elem):
    """The cached skfem ``Dofs`` of ``elem`` on ``mesh``'s topology (its element_dofs, N, facet DOFs)."""
    from skfem.assembly import Dofs

    return DOFS.get((array_key(mesh.t), type(elem).__name__), lambda: Dofs(mesh, elem))


def cell_values(
    mesh,
    elem,
    element_dofs: np.ndarray,
    n_dofs: int,
    intorder: int | None = None,
    quadrature: tuple[np.ndarray, np.ndarray] | None = None,
) -> CellValues:
    """Cell quadrature data of ``mesh``'s current geometry (see the module docstring).

    ``quadrature`` (points, weights) or ``intorder`` (skfem's rule of that degree), as for
    a ``CellBasis``; ``element_dofs`` (nb, nel) and ``n_dofs`` are the topology's numbering.
    """
    if quadrature is None:
        quadrature = quadrature_rule(mesh.refdom, intorder)
    ref = cell_reference(mesh, elem, quadrature, element_dofs, n_dofs)
    grads, det = physical_gradients(mesh.p, mesh.t, ref)
    return CellValues(ref=ref, p=mesh.p, t=mesh.t, grads=grads, dx=np.abs(det) * ref.W[None, :])


def physical_gradients(p: np.ndarray, t: np.ndarray, ref: CellReference) -> tuple[np.ndarray, np.ndarray]:
    """(grad phi_a = J^-T dphi_a (nb, dim, nel, nq), det J (nel, nq)) of the elements ``t`` (nv, nel), which
    may be a few columns of the mesh's connectivity (``fem.sections``: the elements of one line)."""
    _, det, inv = jacobians(p, t, ref.geo_dn)
    return np.einsum("ijeq,aiq->ajeq", inv, ref.dphi), det


class Numbering:
    """skfem's DOF numbering of ``elem`` on ``mesh`` with the DOF locations, without a CellBasis.

    The part of a basis that ``fem.topologies.topology`` needs (``N``, ``element_dofs``,
    ``doflocs``, ``get_dofs(facets)``, :meth:`facet_dofs`): skfem's own ``Dofs`` object, and the
    DOF locations by the mesh's geometric map at the element's reference DOF points (as
    :meth:`CellValues.doflocs`), without a stock CellBasis' mapping evaluations. Equal to the
    CellBasis' numbering, locations to round-off (tests/test_fem_cells.py).
    """

    def __init__(self, mesh, elem):
        self.mesh, self.elem = mesh, elem
        self.dofs = dofs(mesh, elem)
        self.N = self.dofs.N
        self.element_dofs = self.dofs.element_dofs
        vel = mesh.elem()
        at = np.stack([vel.lbasis(elem.doflocs.T, k)[0] for k in range(mesh.t.shape[0])])  # (nv, nloc)
        loc = np.einsum("ike,kd->ide", mesh.p[:, mesh.t], at)  # (dim, nloc, nel)
        self.doflocs = np.zeros((mesh.p.shape[0], self.N))
        self.doflocs[:, self.element_dofs] = loc

    def get_dofs(self, facets):
        """The DOFs on ``facets`` (facet indices), as skfem's ``Basis.get_dofs``."""
        return self.dofs.get_facet_dofs(np.asarray(facets), doflocs=self.doflocs)

    def facet_dofs(self, facets) -> np.ndarray:
        """The DOFs on ``facets`` (facet indices), sorted: ``get_dofs(facets).all()``, from each
        facet's parent element (``mesh.f2t``, its local facet by ``mesh.t2f``) and the parent's
        local DOFs on that facet (:func:`local_facet_dofs`). skfem's ``get_facet_dofs`` builds the
        facet-to-edge map of the whole mesh first (``Mesh.f2e``, a ``np.unique`` over every
        facet's edges); this uses the mesh's facets and their parents, which the facet integrals
        build anyway."""
        f = np.asarray(facets, dtype=np.int64)
        parent = self.mesh.f2t[0, f]
        local = np.argmax(self.mesh.t2f[:, parent] == f, axis=0)  # (nf,) the facet's place in its parent
        on = local_facet_dofs(self.mesh, self.elem)[local]  # (nf, nb)
        return np.unique(self.element_dofs[:, parent].T[on])


def local_facet_dofs(mesh, elem) -> np.ndarray:
    """(n_facets, nb) whether local DOF ``a`` of ``elem`` lies on local facet ``k`` of the reference
    cell (the facets ``mesh.t2f`` numbers, ``mesh.refdom.facets``): its reference location on the
    facet's plane (vertex, edge and facet DOFs of it; never an interior one)."""
    vert = mesh.elem().doflocs[np.asarray(mesh.refdom.facets)]  # (nf, nvf, dim) reference vertices
    normal = np.cross(vert[:, 1] - vert[:, 0], vert[:, 2] - vert[:, 0])
    dist = np.einsum("kd,kad->ka", normal, elem.doflocs[None, :, :] - vert[:, :1, :])
    return np.abs(dist) < 1e-12
