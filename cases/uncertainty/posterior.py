"""The posterior of the uncertain keys given inspections: a gauge-scatter likelihood and adaptive
importance sampling (population Monte Carlo, Cappe et al. 2004) from the prior (``cases.uncertainty.update``
describes the method)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy import special, stats

from ..input import adapters
from ..input.distributions import Uncertain
from ..input.errors import CaseError
from ..input.loader import Case
from ..life import SECONDS_PER_HOUR
from .readings import U_EPS, Inspections, thickness_at
from .scaling import rate_exponents


class Likelihood:
    """ln L(x) for a batch of inputs; wear models cached per geometry."""

    def __init__(self, case: Case, keys: Sequence[str], data: Inspections):
        self.case, self.keys, self.data = case.deterministic(), tuple(keys), data
        exps = rate_exponents(self.case)
        self.rate = {j: exps[k] for j, k in enumerate(self.keys) if k in exps}
        self.geo = [j for j in range(len(self.keys)) if j not in self.rate]
        self._models: dict[tuple, list] = {}

    def _models_for(self, x_row: np.ndarray) -> list:
        """Per inspection: (wear model, state, rate factor of ``x_row``'s rate keys)."""
        key = tuple(x_row[self.geo].tolist())
        if key not in self._models:
            c = self.case.with_overrides({k: float(v) for k, v in zip(self.keys, x_row)})
            self._models[key] = [
                (*adapters.wear_setup(c, i.radius_m), float(self._scale(x_row)[0])) for i in self.data.items
            ]
        return self._models[key]

    def _scale(self, x: np.ndarray) -> np.ndarray:
        """The rate keys' time factor prod key^exponent of each row of ``x`` (n, keys) (or one row)."""
        x = np.atleast_2d(x)
        s = np.ones(x.shape[0])
        for j, e in self.rate.items():  # a loop over the rate keys, not the draws
            s *= x[:, j] ** e
        return s

    def __call__(self, x: np.ndarray) -> np.ndarray:
        out = np.zeros(x.shape[0])
        # draws sharing the geometry keys share one wear model (np.unique: no loop over the draws)
        _, group, counts = np.unique(x[:, self.geo], axis=0, return_inverse=True, return_counts=True)
        by_group = np.split(np.argsort(group.ravel(), kind="stable"), np.cumsum(counts)[:-1])
        scale = self._scale(x)
        for rows in by_group:
            models = self._models_for(x[rows[0]])
            s = scale[rows]
            for (wm, st, s_ref), insp in zip(models, self.data.items):
                # rates scale with s: the state at T under s is the model's at T s / s_ref
                t_pred = thickness_at(wm, st, insp.operating_hours * SECONDS_PER_HOUR * s / s_ref)
                res = (insp.thickness_m[None, :] - t_pred) / self.data.sigma_m
                out[rows] += -0.5 * np.sum(res * res, axis=1)
        return out


def _to_x(uncertain: Sequence[Uncertain], z: np.ndarray) -> np.ndarray:
    u = np.clip(special.ndtr(z), U_EPS, 1 - U_EPS)
    return np.column_stack([unc.ppf(u[:, j]) for j, unc in enumerate(uncertain)])


def _ess(logw: np.ndarray) -> float:
    w = np.exp(logw - logw.max())
    return float(w.sum() ** 2 / np.sum(w * w))


def _normalised(logw: np.ndarray) -> np.ndarray:
    w = np.exp(logw - logw.max())
    return w / w.sum()


@dataclass(frozen=True, eq=False)
class Posterior:
    keys: tuple[str, ...]
    uncertain: tuple[Uncertain, ...]
    x: np.ndarray  # (n, d) weighted points
    weights: np.ndarray  # (n,), sum 1
    ess: float
    rounds: int
    beta: float

    def quantile(self, j: int, p) -> np.ndarray:
        o = np.argsort(self.x[:, j])
        cw = np.cumsum(self.weights[o])
        idx = np.searchsorted(cw, np.atleast_1d(p) * cw[-1])
        return self.x[o, j][np.minimum(idx, len(o) - 1)]

    def resample(self, n: int, seed: int) -> np.ndarray:
        """``n`` draws by systematic resampling."""
        rng = np.random.default_rng(seed)
        pos = (rng.random() + np.arange(n)) / n
        idx = np.minimum(np.searchsorted(np.cumsum(self.weights), pos), len(self.weights) - 1)
        return self.x[idx]

    def summary(self) -> dict[str, Any]:
        out = {}
        for j, u in enumerate(self.uncertain):
            q = self.quantile(j, [0.05, 0.5, 0.95])
            mean = float(np.sum(self.weights * self.x[:, j]))
            sd = float(np.sqrt(np.sum(self.weights * (self.x[:, j] - mean) ** 2)))
            prior = u.ppf(np.array([0.05, 0.5, 0.95]))
            out[u.key] = {
                "prior": {"P5": float(prior[0]), "P50": float(prior[1]), "P95": float(prior[2])},
                "posterior": {"P5": float(q[0]), "P50": float(q[1]), "P95": float(q[2]), "mean": mean, "sd": sd},
            }
        return out


def posterior(
    case: Case, uncertain: Sequence[Uncertain], data: Inspections, n: int = 1024, seed: int = 0, max_rounds: int = 30
) -> Posterior:
    """The posterior of the uncertain keys given the inspections (module doc)."""
    uncertain = tuple(uncertain)
    d = len(uncertain)
    if d == 0:
        raise CaseError(
            "--inspection with --samples: the case has no [uncertainty]; allowed a case with at least "
            "one uncertain key to update (docs/uncertainty.md)"
        )
    keys = tuple(u.key for u in uncertain)
    loglik = Likelihood(case, keys, data)
    rng = np.random.default_rng(seed)
    mu, cov = np.zeros(d), np.eye(d)
    z = rng.standard_normal((n, d))
    beta, logw, rounds = 0.0, np.zeros(n), 0
    for rounds in range(1, max_rounds + 1):
        if rounds > 1:
            n_def = max(1, n // 10)
            z = np.vstack([rng.multivariate_normal(mu, cov, size=n - n_def), rng.standard_normal((n_def, d))])
        logq = (
            np.logaddexp(
                np.log(0.9) + stats.multivariate_normal(mu, cov, allow_singular=True).logpdf(z),
                np.log(0.1) + stats.multivariate_normal(np.zeros(d), np.eye(d)).logpdf(z),
            )
            if rounds > 1
            else stats.multivariate_normal(np.zeros(d), np.eye(d)).logpdf(z)
        )
        logp = -0.5 * np.sum(z * z, axis=1) - 0.5 * d * math.log(2 * math.pi)
        ll = loglik(_to_x(uncertain, z))
        logw = logp + ll - logq
        ess = _ess(logw)
        if ess >= n / 2 and rounds > 1:
            beta = 1.0
            break
        beta = 1.0
        if ess < n / 4:  # temper the fit only: the largest beta with ESS >= n / 4
            lo, hi = 0.0, 1.0
            for _ in range(40):
                mid = 0.5 * (lo + hi)
                lo, hi = (mid, hi) if _ess(logp + mid * ll - logq) >= n / 4 else (lo, mid)
            beta = lo
        w = _normalised(logp + beta * ll - logq)
        mu = w @ z
        dz = z - mu
        cov = (w[:, None] * dz).T @ dz + 1e-9 * np.eye(d)
        if beta < 1.0:
            cov *= 1.5  # wider than the tempered fit: the next round must still cover the posterior
    x = _to_x(uncertain, z)
    return Posterior(
        keys=keys, uncertain=uncertain, x=x, weights=_normalised(logw), ess=_ess(logw), rounds=rounds, beta=beta
    )
