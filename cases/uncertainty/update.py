"""Bayesian updating of the uncertain inputs from inspections, and the remaining life.

Data: inspections (``cases.input.inspection.read_inspections``), each a thickness profile
measured at radii r_k after T_i operating hours of a flight that was new at 0 h.

Model: the wear model of the case with the inputs x (``wear.evolution``): the thickness
t(r_k, T_i; x) of the flight at T_i. The rates do not depend on the thickness, so the
depth at a radius is piecewise linear in time, through the hardfacing at its rate, then
the base metal at its, until worn through (``thickness_at``; equal to
``WearModel.advance`` to round-off, tested).

Likelihood: every reading independent and normal about the model with the gauge's
standard deviation sigma = ``inspection.gauge_sigma_m``:
ln L(x) = -1/2 sum_ik ((t_meas,ik - t(r_k, T_i; x)) / sigma)^2. Assumptions: the gauge
scatter is the only misfit (no model error, no bias, no correlation between radii), and
the flight was new at 0 h with the case's other, certain inputs.

Posterior: adaptive importance sampling (population Monte Carlo, Cappe et al. 2004) in
normal scores z (z = Phi^-1(F(x)) per key, F the truncated prior CDF: the prior is N(0, I)).
Each round draws ``n`` points from a defensive mixture 0.9 N(mu, S) + 0.1 N(0, I), weights
them by prior x likelihood / proposal, and refits mu, S to the weighted points; while the
weights are too uneven (effective sample size < n / 4) the likelihood is tempered (L^beta,
beta < 1, the largest beta with ESS >= n / 4) for the fit only. It stops when a round at
beta = 1 has ESS >= n / 2 (or after ``max_rounds``); the last round's weighted points are
the posterior, and its ESS is reported.

Remaining life: ``n`` posterior draws (systematic resampling), each the life of
the model under that draw from new (``run_samples``: grouped and time-scaled like a prior
sample, ``scaling``) minus the latest inspection's hours. Between and beyond the readings
the thickness is the model's under the draw, constrained by the readings through the
likelihood, so the outer edge (where the flight wears fastest and the life is decided)
comes from the physics, never from the nearest reading; a misfit beyond the gauge scatter
is reported (``fit_warnings``), not extrapolated.

The plain restart (``flightlife life --inspection`` without ``--samples``):
the one rate factor s that best explains every campaign (``fit_rate``): the minimum of
1/2 chi^2(s) - ln p(ln s), maximum a posteriori when the case's ``[uncertainty]`` gives the
rate key a prior, weighted least squares (p = 1) otherwise; its standard deviation in ln s
from the curvature there (Laplace). The restart state is the model's at the latest
inspection under s (``restart_inspection``).
"""

from __future__ import annotations

import hashlib
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from scipy import special, stats

from ..input import adapters
from ..input.distributions import Uncertain
from ..input.inspection import Inspection
from ..input.loader import Case
from ..life import SECONDS_PER_HOUR
from ..sweep import Backend
from .posterior import Likelihood, Posterior, posterior  # noqa: F401  (their old place)
from .readings import U_EPS, Inspections, thickness_at  # noqa: F401  (their old place)
from .run import run_samples
from .scaling import rate_exponents
from .statistics import life_statistics

#: bounds of the fitted rate factor s (a factor 10^6 either way of the case's rate: hours in seconds are 1 / 3,600)
FIT_FACTOR_RANGE = (1e-6, 1e6)
#: a residual rms above this many gauge sigmas is reported (expected: 1 for a model that fits)
RESIDUAL_WARN_SIGMAS = 3.0


@dataclass(frozen=True)
class RateFit:
    """The wear rate that best explains every campaign: ``key`` = ``nominal`` x ``factor``."""

    key: str
    nominal: float
    factor: float
    sd_log: float  # sd of ln factor (Laplace); inf: the readings carry no rate information
    method: str  # "weighted least squares" or "maximum a posteriori"
    prior: str | None  # the prior's description for MAP
    readings: int
    campaigns_hours: tuple[float, ...]
    sigma_m: float
    rms_residual_m: float
    worst_residual: tuple[float, float, float]  # (reading - model, m; radius, m; hours)

    @property
    def value(self) -> float:
        return self.nominal * self.factor

    def interval(self, level: float = 0.90) -> tuple[float, float]:
        if not math.isfinite(self.sd_log):
            return (math.nan, math.nan)
        z = float(special.ndtri(0.5 + level / 2))
        return (self.value * math.exp(-z * self.sd_log), self.value * math.exp(z * self.sd_log))

    def summary(self) -> dict[str, Any]:
        lo, hi = self.interval()
        return {
            "key": self.key,
            "method": self.method,
            "prior": self.prior,
            "nominal": self.nominal,
            "fitted": self.value,
            "factor": self.factor,
            "sd_ln": _finite(self.sd_log),
            "interval90": [_finite(lo), _finite(hi)],
            "readings": self.readings,
            "campaigns_hours": list(self.campaigns_hours),
            "gauge_sigma_m": self.sigma_m,
            "rms_residual_m": self.rms_residual_m,
            "worst_residual": {
                "residual_m": self.worst_residual[0],
                "radius_m": self.worst_residual[1],
                "operating_hours": self.worst_residual[2],
            },
        }

    def describe(self) -> str:
        n = len(self.campaigns_hours)
        lo, hi = self.interval()
        band = f" [{lo:.4g}, {hi:.4g}] (90 %)" if math.isfinite(lo) else " (the readings carry no wear to learn from)"
        return (
            f"wear rate from {n} inspection{'s' if n != 1 else ''} ({self.readings} readings at "
            f"{', '.join(f'{h:,.0f}' for h in self.campaigns_hours)} h; {self.method}"
            f"{', prior ' + self.prior if self.prior else ''}): {self.key} = {self.value:.4g}{band}, "
            f"{self.factor:.3g}x the case's {self.nominal:.4g}; residual rms {self.rms_residual_m * 1e3:.3f} mm "
            f"(gauge sigma {self.sigma_m * 1e3:.3g} mm)"
        )


def rate_key(case: Case) -> str:
    """The key the fitted rate factor scales: K, or the verification mode's uniform rate."""
    return "wear.coefficient" if rate_exponents(case).get("wear.coefficient") else "life.uniform_wear_rate_m_per_s"


def fit_rate(case: Case, data: Inspections, prior: Uncertain | None = None) -> RateFit:
    """The rate factor that best explains every campaign (module doc): a vectorised scan of
    ln s over ``FIT_FACTOR_RANGE`` (within the key's schema range), refined by a parabola
    through the best three points; sd of ln s from the curvature."""
    c = case.deterministic()
    key = rate_key(c)
    nominal = float(c[key])
    objective = _rate_objective(c, data, prior, nominal)
    lo, hi = _factor_range(key, nominal)
    g_best, sd = _minimum(objective, np.linspace(math.log(lo), math.log(hi), 4001))
    return _rate_fit(key, nominal, g_best, sd, objective, data, prior)


def _factor_range(key: str, nominal: float) -> tuple[float, float]:
    """``FIT_FACTOR_RANGE`` within the key's schema range, as factors of ``nominal``."""
    from ..input.schema import KEYS

    k = KEYS[key]
    lo = max(FIT_FACTOR_RANGE[0], (k.lo if k.lo is not None else 0.0) / nominal * (1 + 1e-12))
    hi = min(FIT_FACTOR_RANGE[1], (k.hi if k.hi is not None else math.inf) / nominal)
    return lo, hi


def _rate_objective(c: Case, data: Inspections, prior: Uncertain | None, nominal: float):
    """g = ln s -> (the negative log posterior (or half the chi-square without a prior), each campaign's
    predicted thickness), vectorised over an array of g."""
    models = [adapters.wear_setup(c, i.radius_m) for i in data.items]
    sigma = data.sigma_m

    def objective(g: np.ndarray) -> tuple[np.ndarray, list[np.ndarray]]:
        s = np.exp(g)
        j = np.zeros(g.shape)
        preds = []
        for (wm, st), insp in zip(models, data.items):
            pred = thickness_at(wm, st, insp.operating_hours * SECONDS_PER_HOUR * s)
            preds.append(pred)
            res = (insp.thickness_m - pred) / sigma
            j += 0.5 * np.sum(res * res, axis=-1)
        if prior is not None:
            with np.errstate(divide="ignore"):
                j -= np.log(prior.pdf(nominal * s)) + g  # the prior density of ln(key)
        return j, preds

    return objective


def _minimum(objective, grid: np.ndarray) -> tuple[float, float]:
    """(g at the objective's minimum over ``grid``, refined by the parabola through the best three points;
    the sd of g from the curvature there); (0, inf) when the objective is flat (no wear, no prior)."""
    j, _ = objective(grid)
    if not np.isfinite(j).any() or np.ptp(j[np.isfinite(j)]) < 1e-12:  # no wear, no prior: the case's rate
        return 0.0, math.inf
    i = int(np.clip(np.nanargmin(np.where(np.isfinite(j), j, np.inf)), 1, grid.size - 2))
    g3, j3 = grid[i - 1 : i + 2], j[i - 1 : i + 2]
    den = j3[0] - 2 * j3[1] + j3[2]
    g_best = float(g3[1] + 0.5 * (g3[1] - g3[0]) * (j3[0] - j3[2]) / den) if den > 0 else float(g3[1])
    g_best = float(np.clip(g_best, grid[0], grid[-1]))
    h = 1e-3
    jj, _ = objective(np.array([g_best - h, g_best, g_best + h]))
    curv = (jj[0] - 2 * jj[1] + jj[2]) / (h * h)
    return g_best, (1.0 / math.sqrt(curv) if np.isfinite(curv) and curv > 1e-12 else math.inf)


def _rate_fit(
    key: str, nominal: float, g_best: float, sd: float, objective, data: Inspections, prior: Uncertain | None
) -> RateFit:
    """The fit at ``g_best`` with its residuals (RMS and the worst: value, radius, hours)."""
    _, preds = objective(np.array(g_best))
    res = np.concatenate([insp.thickness_m - p for p, insp in zip(preds, data.items)])
    rad = np.concatenate([i.radius_m for i in data.items])
    hrs = np.concatenate([np.full(i.radius_m.size, i.operating_hours) for i in data.items])
    w = int(np.argmax(np.abs(res)))
    return RateFit(
        key=key,
        nominal=nominal,
        factor=math.exp(g_best),
        sd_log=sd,
        method="maximum a posteriori" if prior is not None else "weighted least squares",
        prior=prior.describe() if prior is not None else None,
        readings=int(res.size),
        campaigns_hours=tuple(i.operating_hours for i in data.items),
        sigma_m=data.sigma_m,
        rms_residual_m=float(np.sqrt(np.mean(res * res))),
        worst_residual=(float(res[w]), float(rad[w]), float(hrs[w])),
    )


#: the prior's spread beyond which a fitted rate is warned, without ``inspection.max_rate_factor``:
#: 4 standard deviations (a 6e-5 two-sided chance under the prior, the readings' own scatter aside)
RATE_WARN_SDS = 4.0
#: the factor without the key and without a prior of the rate key (issue 26's probes: 7x passed unwarned at 10)
RATE_WARN_FACTOR_NO_PRIOR = 10.0


def rate_factor_limit(case: Case, prior: Uncertain | None) -> tuple[float, str]:
    """(the factor beyond which a fitted rate disagrees with the model, where it comes from):
    ``inspection.max_rate_factor`` if set; else the ``prior`` of the rate key's 4-sd factor either way,
    max(ppf(Phi(4)) / nominal, nominal / ppf(Phi(-4))) (the default K's lognormal, factor 1.42 at 95 %:
    2.05); else 10."""
    if case["inspection.max_rate_factor"] is not None:
        return float(case["inspection.max_rate_factor"]), "inspection.max_rate_factor"
    if prior is None:
        return RATE_WARN_FACTOR_NO_PRIOR, "no prior of the rate key: the default"
    nominal = float(case[prior.key])
    tail = float(stats.norm.cdf(-RATE_WARN_SDS))
    factor = max(float(prior.ppf(np.array([1.0 - tail]))[0]) / nominal, nominal / float(prior.ppf(np.array([tail]))[0]))
    return factor, f"{RATE_WARN_SDS:g} sd of the prior of {prior.key}"


def fit_warnings(fit: RateFit, max_factor: float, source: str = "inspection.max_rate_factor") -> list[str]:
    """Readings that disagree with the model (issue 26 item 3): an implied rate beyond
    ``max_factor`` (``inspection.max_rate_factor``) either way, a misfit beyond the gauge scatter."""
    out = []
    head = (
        f"the readings imply a wear rate {fit.factor:.3g}x the model's ({fit.key} {fit.value:.3g} against the "
        f"case's {fit.nominal:.3g}; more than {max_factor:.3g}x, {source}, "
    )
    last = fit.campaigns_hours[-1]
    if fit.factor > max_factor:
        out.append(
            head + "faster): likely causes: operating_hours counted from a later start than new (since a "
            "repair or the last inspection?), readings of another flight, or thickness in the wrong unit; "
            "else the case's rate is far too low. The prediction uses the fitted rate"
        )
    elif fit.factor < 1 / max_factor:
        out.append(
            head + f"slower): likely causes: operating_hours written in seconds or minutes ({last:g} s = "
            f"{last / SECONDS_PER_HOUR:,.1f} h), hours far beyond the flight's life, or readings of a newer "
            "flight; else the case's rate is far too high. The prediction uses the fitted rate"
        )
    if fit.rms_residual_m > RESIDUAL_WARN_SIGMAS * fit.sigma_m:
        e, r, h = fit.worst_residual
        out.append(
            f"the readings scatter about the model at the fitted rate by {fit.rms_residual_m * 1e3:.3f} mm rms "
            f"({fit.rms_residual_m / fit.sigma_m:.1f} gauge sigmas, inspection.gauge_sigma_m = "
            f"{fit.sigma_m:g}; largest {e * 1e3:+.3f} mm at radius {r * 1e3:.1f} mm after {h:,.0f} h): the "
            "measured profile's shape is not the model's (local damage, a repair, another flight, or a "
            "gauge sigma too small); the life is the model's at the fitted rate and may be optimistic "
            "where the flight is thinner than the model"
        )
    return out


def restart_inspection(case: Case, fit: RateFit, last: Inspection) -> tuple[Case, Inspection]:
    """The case at the fitted rate and its model state at the latest inspection, on the life grid."""
    c = case.with_overrides({fit.key: fit.value})
    r = adapters.radial_grid(c)
    wm, st = adapters.wear_setup(c, r)
    t = thickness_at(wm, st, np.array(last.operating_hours * SECONDS_PER_HOUR))
    return c, Inspection(
        radius_m=r,
        thickness_m=np.asarray(t, dtype=float),
        operating_hours=last.operating_hours,
        source=f"the model at the fitted rate ({last.source})",
        date=last.date,
    )


@dataclass(frozen=True, eq=False)
class Restart:
    """A plain restart from an inspection file: the case at the fitted rate, its model state at
    the latest inspection, the fit, the file's inspections and the warnings about them."""

    case: Case
    inspection: Inspection
    fit: RateFit
    items: tuple[Inspection, ...]
    warnings: tuple[str, ...]


def inspection_restart(case: Case, path: str | Path) -> Restart:
    """Read an inspection file and fit the rate to every campaign (MAP under the case's prior of
    the rate key where it has one, else weighted least squares); the restart state at that rate."""
    from ..input.inspection import read_inspections
    from .analysis import uncertain_keys

    items = read_inspections(path, case)
    data = Inspections(items, case["inspection.gauge_sigma_m"])
    key = rate_key(case.deterministic())
    prior = next((u for u in uncertain_keys(case) if u.key == key), None)
    fit = fit_rate(case, data, prior)
    fitted, insp = restart_inspection(case.deterministic(), fit, items[-1])
    return Restart(
        case=fitted,
        inspection=insp,
        fit=fit,
        items=items,
        warnings=tuple(fit_warnings(fit, *rate_factor_limit(case, prior))),
    )


def inspection_digest(inspection: Inspection) -> str:
    h = hashlib.sha256()
    for a in (inspection.radius_m, inspection.thickness_m, np.array([inspection.operating_hours])):
        h.update(np.ascontiguousarray(a, dtype=float).tobytes())
    return h.hexdigest()[:12]


def remaining_life(
    case: Case,
    post: Posterior,
    data: Inspections,
    n: int,
    *,
    seed: int = 0,
    by_hours: Sequence[float] = (),
    out_dir: str | Path,
    backend: Backend = Backend("serial"),
    resume: bool = False,
    progress: bool = False,
    runner=None,
) -> dict[str, Any]:
    """The remaining-life distribution after the latest inspection, over ``n`` posterior draws:
    each draw's life from new under the model (module doc) minus the latest inspection's hours
    (0 for a draw whose life ends before it). ``by_hours``: total operating hours (the
    inspection file's clock)."""
    last = data.last
    nominal = np.array([[case[u.key] if case[u.key] is not None else u.ppf(0.5)[()] for u in post.uncertain]])
    x = np.vstack([post.resample(n, seed), nominal])
    folder = Path(out_dir) / f"remaining-{inspection_digest(last)}"
    kw = {} if runner is None else {"runner": runner}
    out = run_samples(case, post.keys, x, folder, backend=backend, resume=resume, progress=progress, **kw)
    t_last = last.operating_hours
    rows = [_after(r, t_last) for r in out["rows"]]
    st = life_statistics(rows[:n], by_hours, case["life.max_hours"], start_hours=t_last)
    st["nominal"] = rows[-1]
    st["rows"] = rows[:n]
    rem = np.array([np.inf if r.get("remaining_hours") is None else r["remaining_hours"] for r in rows[:n]])
    ok = np.array([r.get("status") == "ok" for r in rows[:n]])
    rem = np.sort(rem[ok])
    st["remaining"] = (
        {f"P{round(100 * p)}": _finite(np.quantile(rem, p, method="inverted_cdf")) for p in (0.05, 0.5, 0.95)}
        if rem.size
        else {}
    )
    st["remaining_sorted_hours"] = [_finite(v) for v in rem]
    st["cost"] = {"lives_run": out["run"], "groups": out["groups"], "seconds": out["seconds"]}
    return st


def _after(row: dict, t_last: float) -> dict:
    """A life-from-new row as seen from the latest inspection: remaining hours (>= 0)."""
    life = row.get("life_hours")
    out = dict(row)
    out["remaining_hours"] = None if life is None else max(0.0, float(life) - t_last)
    if life is not None:
        out["life_hours"] = max(float(life), t_last)
    return out


def _finite(v) -> float | None:
    v = float(v)
    return v if math.isfinite(v) else None
