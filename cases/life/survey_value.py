"""The expected value of the next inspection: how much a survey at a given hour narrows the
wear rate's uncertainty, and what that does to the replace-by hour (``cases.life.plan``).

The survey is taken at the radii of the last one (a new flight: nine radii from 10 % to 90 %
of the flight's width). Its Fisher information about ln s (s the rate factor) at the current
rate is I = sum_k (d t_k / d ln s)^2 / sigma^2 (sigma = ``inspection.gauge_sigma_m``), the
derivative by the time scaling t(T; s e^h) = t(T e^h; s). The rate's spread after it is
sd_after = (sd^-2 + I)^-1/2, and the replace-by hour that spread gives, if the rate is as
estimated, is the median life times exp(-z_p sd_after) (z_p the standard normal's 1 - p
quantile, p = ``plan.risk``), never before the survey.

Assumptions: the rate's lognormal (Laplace) shape about the fit; the gauge scatter the only misfit.
"""

from __future__ import annotations

import math
from statistics import NormalDist
from typing import Any

import numpy as np

from ..input import adapters
from ..input.loader import Case
from .results import SECONDS_PER_HOUR

Z90 = 1.6448536269514722  # the standard normal's 95 % quantile: a 90 % interval is x/ exp(Z90 sd) to x exp(Z90 sd)


def survey_radii(case: Case, last_radii_m: np.ndarray | None) -> tuple[np.ndarray, str]:
    """The radii (m) of the next survey and its description: the last one's, else nine across the flight."""
    if last_radii_m is not None and len(last_radii_m):
        return np.asarray(last_radii_m, dtype=float), f"a survey at the {len(last_radii_m)} radii of the last one"
    ri, ra = case["flight.inner_radius_m"], case["flight.outer_radius_m"]
    return ri + (ra - ri) * np.linspace(0.1, 0.9, 9), "a survey at nine radii, 10-90 % of the flight's width"


def fisher_information(case: Case, rate_case: Case, radii_m: np.ndarray, hours: float) -> float:
    """Information on ln s of one survey at ``hours`` (module doc), at the rate of ``rate_case``:
    a central difference of the model's thickness in ln s (the time scaling: t(T; s e^h) = t(T e^h; s))."""
    wm, st = adapters.wear_setup(rate_case, np.asarray(radii_m, dtype=float))
    h = 1e-4
    tp = np.asarray(wm.advance(st, hours * SECONDS_PER_HOUR * math.exp(h)).thickness_left_m)
    tm = np.asarray(wm.advance(st, hours * SECONDS_PER_HOUR * math.exp(-h)).thickness_left_m)
    d = (tp - tm) / (2 * h)
    return float(np.sum(d * d)) / case["inspection.gauge_sigma_m"] ** 2


def expected_narrowing(
    case: Case,
    rate_case: Case,
    sd_log: float,
    last_radii_m: np.ndarray | None,
    at_hours: float,
    median_life_hours: float,
) -> dict[str, Any]:
    """What a survey at ``at_hours`` is expected to do to the rate's spread (module doc: Fisher
    information at the rate of ``rate_case``) and to the replace-by hour, if the rate is as estimated."""
    radii, survey = survey_radii(case, last_radii_m)
    info = fisher_information(case, rate_case, radii, at_hours)
    sd_after = 1.0 / math.sqrt(sd_log**-2 + info)
    z = NormalDist().inv_cdf(1 - case["plan.risk"])
    return {
        "survey": survey,
        "at_hours": at_hours,
        "sd_ln_now": sd_log,
        "sd_ln_after": sd_after,
        "factor90_now": math.exp(Z90 * sd_log),
        "factor90_after": math.exp(Z90 * sd_after),
        "replace_by_after_hours": max(at_hours, median_life_hours * math.exp(-z * sd_after)),
    }
