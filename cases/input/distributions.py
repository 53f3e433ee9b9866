"""The ``[uncertainty]`` table of a case: one distribution per uncertain number key.

::

    [uncertainty]
    "wear.coefficient" = { dist = "lognormal", median = 3.685e-4, factor_95 = 3.0 }
    "wear.hardness_pa" = { dist = "normal", mean = 2.33e9, sd = 1.2e8 }
    "operation.fill"   = { dist = "uniform", lo = 0.7, hi = 0.9 }

Distributions (every one truncated to the key's schema range, ``cases.input.schema.KEYS``):

- ``normal``: ``mean`` (default: the case's value of the key), ``sd`` > 0;
- ``lognormal``: ``median`` (default: the case's value), ``factor_95`` > 1, so that 95 % of
  the untruncated mass lies in [median / factor_95, median * factor_95]
  (sigma of ln x = ln(factor_95) / 1.959964);
- ``uniform``: ``lo`` < ``hi``.

A distribution is mapped from the unit interval by its truncated inverse CDF,
x = F^-1(F(a) + u (F(b) - F(a))) on the range [a, b], so a QMC point set in [0, 1)^d
(``cases.uncertainty.sampling``) becomes a sample of the inputs.

Every problem is one line naming the key, the field, its value and the allowed range.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from .errors import CaseError
from .schema import KEYS

DISTS = {"normal": ("mean", "sd"), "lognormal": ("median", "factor_95"), "uniform": ("lo", "hi")}
#: the location parameter that defaults to the case's own value
LOCATION = {"normal": "mean", "lognormal": "median"}
Z95 = 1.959963984540054  # two-sided 95 % quantile of the standard normal


@dataclass(frozen=True)
class Uncertain:
    """One uncertain key: its distribution, parameters and the truncation range [a, b]."""

    key: str
    dist: str
    params: tuple[tuple[str, float], ...]
    lo: float  # truncation, from the schema range (or -inf / inf)
    hi: float

    @property
    def p(self) -> dict[str, float]:
        return dict(self.params)

    def frozen(self):
        """The untruncated scipy.stats distribution."""
        from scipy import stats

        p = self.p
        if self.dist == "normal":
            return stats.norm(loc=p["mean"], scale=p["sd"])
        if self.dist == "lognormal":
            return stats.lognorm(s=math.log(p["factor_95"]) / Z95, scale=p["median"])
        return stats.uniform(loc=p["lo"], scale=p["hi"] - p["lo"])

    def mass_bounds(self) -> tuple[float, float]:
        """The untruncated CDF at the truncation range [lo, hi]. In ``math`` (the closed forms
        scipy.stats evaluates, ndtr = erfc(-z / sqrt 2) / 2): every case load validates these,
        and importing scipy.stats would be a large part of every command's start."""
        return self._cdf(self.lo), self._cdf(self.hi)

    def _cdf(self, x: float) -> float:
        p = self.p
        if self.dist == "uniform":
            return min(1.0, max(0.0, (x - p["lo"]) / (p["hi"] - p["lo"])))
        if self.dist == "lognormal":
            if x <= 0.0:
                return 0.0
            if math.isinf(x):
                return 1.0
            z = (math.log(x) - math.log(p["median"])) / (math.log(p["factor_95"]) / Z95)
        else:
            if math.isinf(x):
                return 1.0 if x > 0 else 0.0
            z = (x - p["mean"]) / p["sd"]
        return 0.5 * math.erfc(-z / math.sqrt(2.0))

    def ppf(self, u) -> np.ndarray:
        """Truncated inverse CDF of unit values ``u`` in [0, 1)."""
        d = self.frozen()
        fa, fb = self.mass_bounds()
        x = d.ppf(fa + np.asarray(u, dtype=float) * (fb - fa))
        return np.clip(x, self.lo, self.hi)

    def cdf(self, x) -> np.ndarray:
        d = self.frozen()
        fa, fb = self.mass_bounds()
        return np.clip((d.cdf(np.asarray(x, dtype=float)) - fa) / (fb - fa), 0.0, 1.0)

    def pdf(self, x) -> np.ndarray:
        fa, fb = self.mass_bounds()
        x = np.asarray(x, dtype=float)
        inside = (x >= self.lo) & (x <= self.hi)
        return np.where(inside, self.frozen().pdf(x) / (fb - fa), 0.0)

    def describe(self) -> str:
        return f"{self.dist}(" + ", ".join(f"{k}={v:.4g}" for k, v in self.params) + ")"


def _num(label: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise CaseError(f"{label} = {value!r}: allowed a finite number")
    return float(value)


def _range(key: str) -> tuple[float, float]:
    k = KEYS[key]
    lo = -math.inf if k.lo is None else k.lo
    hi = math.inf if k.hi is None else k.hi
    # an open bound is approached, never reached (the truncated ppf is clipped inside it)
    if k.lo_open:
        lo = math.nextafter(lo, math.inf)
    if k.hi_open:
        hi = math.nextafter(hi, -math.inf)
    return lo, hi


def parse_one(key: str, raw: Any, nominal: Any) -> Uncertain:
    """Check one ``[uncertainty]`` entry against the key's schema range."""
    label = f'uncertainty."{key}"'
    if key not in KEYS:
        raise CaseError(
            f"{label}: unknown key; allowed: the number keys of cases/input/schema.py, e.g. wear.coefficient"
        )
    if KEYS[key].kind is not float:
        raise CaseError(f"{label}: a {KEYS[key].kind.__name__} key; allowed only number (float) keys")
    if not isinstance(raw, Mapping):
        raise CaseError(f'{label} = {raw!r}: allowed a table {{ dist = "normal" | "lognormal" | "uniform", ... }}')
    dist = raw.get("dist")
    if dist not in DISTS:
        raise CaseError(f"{label}.dist = {dist!r}: allowed one of {', '.join(repr(d) for d in DISTS)}")
    names = DISTS[dist]
    for k in raw:
        if k != "dist" and k not in names:
            raise CaseError(f"{label}.{k}: unknown parameter of {dist!r}; allowed: {', '.join(names)}")
    params: dict[str, float] = {}
    for name in names:
        if name in raw:
            params[name] = _num(f"{label}.{name}", raw[name])
        elif name == LOCATION.get(dist) and nominal is not None:
            params[name] = float(nominal)
        else:
            raise CaseError(f"{label}.{name}: missing; allowed a number (parameters of {dist!r}: {', '.join(names)})")
    k = KEYS[key]
    allowed = k.allowed()
    for name in ("mean", "median", "lo", "hi"):
        if name in params and not k.in_range(params[name]):
            raise CaseError(f"{label}.{name} = {params[name]!r}: allowed {allowed} (the range of {key})")
    if dist == "normal" and not params["sd"] > 0:
        raise CaseError(f"{label}.sd = {params['sd']!r}: allowed > 0")
    if dist == "lognormal":
        if not params["factor_95"] > 1:
            raise CaseError(f"{label}.factor_95 = {params['factor_95']!r}: allowed > 1")
        if not params["median"] > 0:
            raise CaseError(f"{label}.median = {params['median']!r}: allowed > 0 (a lognormal is positive)")
    if dist == "uniform" and not params["lo"] < params["hi"]:
        raise CaseError(f"{label}.lo = {params['lo']!r}: allowed below hi = {params['hi']!r}")
    lo, hi = _range(key)
    u = Uncertain(key=key, dist=dist, params=tuple(params.items()), lo=lo, hi=hi)
    fa, fb = u.mass_bounds()
    if not fb - fa > 1e-9:
        raise CaseError(
            f"{label} = {u.describe()}: allowed a distribution with mass inside {allowed} "
            f"(the range of {key}); this one has {fb - fa:.2g}"
        )
    return u


def parse_uncertainty(raw: Any, values: Mapping[str, Any]) -> tuple[Uncertain, ...]:
    """The ``[uncertainty]`` table -> uncertain keys, in file order."""
    if raw is None:
        return ()
    if not isinstance(raw, Mapping):
        raise CaseError(f'uncertainty = {raw!r}: allowed a table [uncertainty] of "key" = {{ dist = ... }}')
    return tuple(parse_one(k, v, values.get(k)) for k, v in raw.items())
