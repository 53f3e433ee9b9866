"""Clamped and periodic end conditions as one sparse transformation u = T u_reduced.

Helical periodicity: the ``end`` face is the image of the ``start`` face under a rotation
by the sector angle phi about +z and an axial shift s H phi / (2 pi) (s = +1 for a
right-handed flight). A helically uniform flight under helically uniform loads has a
helically symmetric displacement: the displacement rotates with the face,
u(end DOF) = R(phi) u(start DOF). With phi = 2 pi N (whole turns) R is the identity and
the map is the translation-periodic full turn. Clamped DOFs (the shaft weld) get zero
rows. The reduced system is K_r = T^T K T, f_r = T^T f.
"""

from __future__ import annotations

import math

import numpy as np
import scipy.sparse as sp

from .errors import FemError


def rotation_z(angle_rad: float) -> np.ndarray:
    c, s = math.cos(angle_rad), math.sin(angle_rad)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


#: Up to this many candidate points the nearest one is found by brute force in numpy (an end
#: face of the flight is one cross-section: 369 quadratic DOFs at 20 x 4 HexS2); above it by
#: scipy's KD-tree, imported only then (scipy.spatial costs about 80 ms of every start).
BRUTE_FORCE_POINTS = 4096


def nearest(points: np.ndarray, queries: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(distance, index) of the nearest of ``points`` (3, n) to each of ``queries`` (3, m)."""
    if points.shape[1] == 0 or queries.shape[1] == 0:
        return np.zeros(queries.shape[1]), np.zeros(queries.shape[1], dtype=np.int64)
    if points.shape[1] > BRUTE_FORCE_POINTS:
        from scipy.spatial import cKDTree

        return cKDTree(points.T).query(queries.T)
    dist = np.empty(queries.shape[1])
    idx = np.empty(queries.shape[1], dtype=np.int64)
    step = max(1, 2**22 // points.shape[1])  # bounded temporary: about 4M distances per chunk
    for lo in range(0, queries.shape[1], step):
        d2 = ((queries[:, lo : lo + step, None] - points[:, None, :]) ** 2).sum(axis=0)
        i = np.argmin(d2, axis=1)
        idx[lo : lo + step] = i
        dist[lo : lo + step] = np.sqrt(d2[np.arange(i.size), i])
    return dist, idx


def match_periodic(
    doflocs: np.ndarray, start: np.ndarray, end: np.ndarray, angle_rad: float, shift_m: float, tol_m: float
) -> np.ndarray:
    """For each scalar DOF in ``start``, the DOF in ``end`` at its image; FemError if none."""
    img = rotation_z(angle_rad) @ doflocs[:, start] + np.array([[0.0], [0.0], [shift_m]])
    dist, idx = nearest(doflocs[:, end], img)
    worst = float(np.max(dist)) if dist.size else 0.0
    if start.size != end.size or worst > tol_m:
        raise FemError(
            f"ends = 'periodic': end face is not the image of the start face "
            f"(worst mismatch {worst:.3g} m, allowed {tol_m:.3g} m; "
            f"{start.size} start vs {end.size} end DOFs)"
        )
    return end[idx]


def transformation(
    n_scalar: int,
    clamped: np.ndarray,
    masters: np.ndarray | None = None,
    slaves: np.ndarray | None = None,
    rotation: np.ndarray | None = None,
) -> tuple[sp.csr_matrix, np.ndarray]:
    """T (3 n, 3 m) with u = T u_r, and the scalar DOFs that are independent (m of them).

    ``slaves[i]`` follows ``masters[i]`` rotated by ``rotation``. A pair in which either
    DOF is clamped is clamped on both sides.
    """
    none = np.zeros(0, dtype=np.int64)  # no periodic pairs
    masters = none if masters is None else masters
    slaves = none if slaves is None else slaves
    clamped_mask = np.zeros(n_scalar, dtype=bool)
    clamped_mask[clamped] = True
    slave_mask = np.zeros(n_scalar, dtype=bool)
    if slaves.size:
        both = clamped_mask[masters] | clamped_mask[slaves]
        clamped_mask[masters[both]] = True
        clamped_mask[slaves[both]] = True
        keep = ~both
        masters, slaves = masters[keep], slaves[keep]
        slave_mask[slaves] = True
        if np.any(slave_mask[masters]):
            raise FemError(
                "ends = 'periodic': a DOF is both on the start and on the end face "
                "(allowed: disjoint end faces, e.g. a cut ring)"
            )
    indep = np.flatnonzero(~clamped_mask & ~slave_mask)
    col = np.full(n_scalar, -1, dtype=np.int64)
    col[indep] = np.arange(indep.size)
    comp = np.arange(3)
    rows = [(3 * indep[:, None] + comp).ravel()]
    cols = [(3 * col[indep][:, None] + comp).ravel()]
    vals = [np.ones(3 * indep.size)]
    if slaves.size:
        r = rotation if rotation is not None else np.eye(3)
        ii, jj = np.meshgrid(comp, comp, indexing="ij")
        rows.append((3 * slaves[:, None, None] + ii).ravel())
        cols.append((3 * col[masters][:, None, None] + jj).ravel())
        vals.append(np.broadcast_to(r, (slaves.size, 3, 3)).ravel())
    t = sp.csr_matrix(
        (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(3 * n_scalar, 3 * indep.size)
    )
    t.eliminate_zeros()
    return t, indep
