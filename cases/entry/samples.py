"""The library's distribution entry: :func:`run_life_samples` gives what ``flightlife life --samples N``
prints and writes (``cases.uncertainty``).

Without an inspection: the life distribution of the case's ``[uncertainty]`` (P5, P50, P95, mean,
P(fail by H) for each ``by`` hour, governing shares), the Sobol' indices and the plan from the
samples' lives. With ``inspection``: the posterior of every uncertain key given the file's
inspections, the remaining-life distribution from the latest one, and the plan with the expected
narrowing of the rate by the next inspection. :meth:`SamplesResult.summary` is exactly the dict
``--json`` prints (and ``uncertainty.json`` holds); the command draws the plots and writes the files.
"""

from __future__ import annotations

import math
import shutil
import tempfile
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from ..input.errors import CaseError
from ..input.loader import Case
from .life import as_case


@dataclass(frozen=True)
class SamplesResult:
    """A distribution run (``run_life_samples``): its summary and what the plots are drawn from."""

    body: dict
    case: Case
    dist: Any = None  # ``cases.uncertainty.analysis.LifeDistribution`` (no inspection)
    rows: tuple = ()  # the posterior draws' rows (after an inspection)
    nominal: dict = field(default_factory=dict)  # the nominal inputs' remaining life (after an inspection)
    fit: Any = None  # the rate fitted to every campaign (after an inspection)
    data: Any = None  # ``cases.uncertainty.update.Inspections``
    warnings: tuple[str, ...] = ()

    def summary(self) -> dict:
        """Exactly the dict ``flightlife life --samples N --json`` prints."""
        return self.body


def check_options(samples: int, by: Iterable[float], seed: int, sobol_samples: int | None) -> int:
    """The sample count (``cases.uncertainty.sampling.check_samples``) after a one-line refusal of any bad option."""
    from ..uncertainty.sampling import check_samples

    n = check_samples(samples)
    for h in by:
        if not h > 0 or h == float("inf"):
            raise CaseError(f"--by = {h!r}: allowed operating hours > 0")
    if seed < 0:
        raise CaseError(f"--seed = {seed!r}: allowed a whole number >= 0")
    if sobol_samples is not None and (sobol_samples < 2 or sobol_samples & (sobol_samples - 1)):
        raise CaseError(f"--sobol-samples = {sobol_samples!r}: allowed a power of 2 >= 2")
    return n


def run_life_samples(
    case: str | Path | Case,
    overrides: Mapping[str, Any] | Iterable[str] | None = None,
    *,
    samples: int,
    inspection: str | Path | None = None,
    by: Iterable[float] = (),
    seed: int = 0,
    sobol_samples: int | None = None,
    lives: str = "auto",
    work_dir: str | Path | None = None,
    backend=None,
    resume: bool = False,
    progress: bool = False,
) -> SamplesResult:
    """The life of ``case`` as a distribution of ``samples`` draws (``by``: hours of P(fail by H)), or with
    ``inspection`` the remaining life from the latest inspection; the lives' store in ``work_dir``
    (default a temporary folder, removed), run on ``backend`` (``cases.sweep.Backend``, default local
    processes), continued with ``resume``; ``lives``: ``cases.uncertainty.lives`` (the distribution's full
    lives: ``auto``, ``every``, ``fitted``)."""
    from ..sweep import Backend
    from ..uncertainty.analysis import uncertain_keys

    case_file = case.source if isinstance(case, Case) else str(case)
    case, texts = as_case(case, overrides)
    by = list(by)
    n = check_options(samples, by, seed, sobol_samples)
    backend = backend or Backend(kind="processes")
    unc = uncertain_keys(case)
    data = None
    if inspection:
        from ..input.inspection import read_inspections
        from ..uncertainty.update import Inspections

        data = Inspections(read_inspections(inspection, case), case["inspection.gauge_sigma_m"])
        if not unc:
            raise CaseError(
                "--inspection with --samples: the case has no [uncertainty]; allowed a case with "
                "at least one uncertain key to update (docs/uncertainty.md)"
            )
    work = Path(tempfile.mkdtemp(prefix="flightlife-samples-")) if work_dir is None else Path(work_dir)
    opts = {"n": n, "seed": seed, "by": by, "work": work, "backend": backend, "resume": resume, "progress": progress}
    try:
        if data is not None:
            return _update(case, unc, data, {"case_file": case_file, "inspection": str(inspection)}, **opts)
        head = {"case_file": case_file, "overrides": texts}
        return _distribution(case, head, sobol_samples=sobol_samples, lives=lives, **opts)
    finally:
        if work_dir is None:
            shutil.rmtree(work, ignore_errors=True)


def _distribution(
    case, head: dict, *, n, seed, by, work, backend, resume, progress, sobol_samples, lives="auto"
) -> SamplesResult:
    from ..uncertainty.analysis import life_distribution

    dist = life_distribution(
        case,
        n,
        seed=seed,
        by_hours=by,
        out_dir=work,
        backend=backend,
        resume=resume,
        progress=progress,
        n_sobol=sobol_samples,
        lives=lives,
    )
    body = {**head, **dist.summary()}
    lives = [
        None if not ok else (None if v == float("inf") else float(v)) for v, ok in zip(dist.lives(), _ok(dist.rows))
    ]
    body["plan"] = plan_block(
        case, lives, 0.0, None, f"the empirical quantile of {dist.design.n} prior samples (every uncertain key)"
    )
    return SamplesResult(body=body, case=case, dist=dist)


def _update(case, unc, data, head: dict, *, n, seed, by, work, backend, resume, progress) -> SamplesResult:
    from ..uncertainty.update import fit_rate, fit_warnings, posterior, rate_factor_limit, rate_key, remaining_life

    key = rate_key(case.deterministic())  # issue 26: readings that disagree with the model are warned
    prior = next((u for u in unc if u.key == key), None)
    fit = fit_rate(case, data, prior)
    warnings = tuple(fit_warnings(fit, *rate_factor_limit(case, prior)))
    post = posterior(case, unc, data, n=max(n, 512), seed=seed)
    rem = remaining_life(
        case, post, data, n, seed=seed, by_hours=by, out_dir=work, backend=backend, resume=resume, progress=progress
    )
    rows, nominal = rem.pop("rows"), rem.pop("nominal")
    body = {
        **head,
        "inspections_hours": [i.operating_hours for i in data.items],
        "gauge_sigma_m": data.sigma_m,
        "posterior": post.summary(),
        "posterior_ess": post.ess,
        "posterior_rounds": post.rounds,
        "posterior_points": int(post.x.shape[0]),
        "by_clock": "operating hours since new",
        "nominal_remaining_hours": nominal.get("remaining_hours"),
        "remaining": rem,
    }
    body["plan"] = plan_block(
        case,
        [r.get("life_hours") for r in rows if r.get("status") == "ok"],
        data.last.operating_hours,
        data.last.date,
        f"the empirical quantile of {len(rows)} posterior draws (every uncertain key)",
        data,
        fit,
    )
    return SamplesResult(body=body, case=case, rows=tuple(rows), nominal=nominal, fit=fit, data=data, warnings=warnings)


def _ok(rows) -> list[bool]:
    return [r.get("status", "ok") == "ok" for r in rows]


def plan_block(case, lives, last_hours, last_date, basis, data=None, fit=None) -> dict:
    """Issue 23: the replace-by hour at plan.risk from the sample's lives, the next inspection, and
    (after inspections) the expected narrowing of the rate by it (``cases.life.plan``)."""
    from ..life.plan import expected_narrowing, plan_from_draws

    plan = plan_from_draws(case, lives, last_hours=last_hours, basis=basis, last_date=last_date)
    if data is not None and plan.replace_by_hours is not None and plan.next_inspection_hours > last_hours:
        from ..uncertainty.update import restart_inspection

        median, at = plan.median_life_hours, plan.next_inspection_hours
        if math.isfinite(fit.sd_log) and median is not None and at is not None:
            rate_case = restart_inspection(case.deterministic(), fit, data.last)[0]
            plan = replace(
                plan, narrowing=expected_narrowing(case, rate_case, fit.sd_log, data.last.radius_m, at, median)
            )
    return {**plan.summary(), "lines": plan.lines()}
