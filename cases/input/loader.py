"""Load and validate a case: a TOML file plus ``--set key=value`` overrides.

Every problem is a :class:`~cases.input.errors.CaseError` with one line naming the
key, its value and the allowed range. Nothing here knows any physics beyond
the consistency of the inputs.
"""

from __future__ import annotations

import math
import tomllib
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Any

from .errors import CaseError, out_of_range
from .paths import read_text
from .schema import DUTY_KEYS, KEYS, REQUIRED, SECTIONS, Key


@dataclass(frozen=True)
class DutyPoint:
    """One operating point of a duty schedule and its share of the time."""

    speed_rpm: float
    fill: float
    share: float


@dataclass(frozen=True)
class Case:
    """A validated case: flat dotted keys to values, plus the duty schedule.

    ``duty`` always has at least one point: without a ``[[duty]]`` table it is
    the rated operating point with share 1.
    """

    values: Mapping[str, Any]
    duty: tuple[DutyPoint, ...]
    source: str = ""
    explicit_duty: bool = field(default=False)
    #: keys whose value was resolved from other keys (``wear.coefficient`` from the kinematics preset,
    #: ``cases.input.calibrated``); ``to_dict`` leaves them out, so a re-validated copy resolves them again
    defaulted: frozenset = field(default=frozenset())
    #: the checked ``[uncertainty]`` table as written (``cases.input.distributions``)
    uncertainty: Mapping[str, Any] = field(default_factory=lambda: MappingProxyType({}))
    #: the checked ``[requirements]`` table as written (``cases.input.requirements``; a design check)
    requirements: Mapping[str, Any] = field(default_factory=lambda: MappingProxyType({}))

    def __getitem__(self, key: str) -> Any:
        return self.values[key]

    def to_dict(self) -> dict[str, Any]:
        """Nested plain dict (for JSON summaries and re-writing as TOML)."""
        out: dict[str, Any] = {}
        for name, v in self.values.items():
            sec, key = name.split(".", 1)
            if v is not None and name not in self.defaulted:
                out.setdefault(sec, {})[key] = v
        if self.explicit_duty:
            out["duty"] = [vars(d).copy() for d in self.duty]
        if self.uncertainty:
            out["uncertainty"] = {k: dict(v) for k, v in self.uncertainty.items()}
        if self.requirements:
            out["requirements"] = {
                k: list(v) if isinstance(v, (list, tuple)) else v for k, v in self.requirements.items()
            }
        return out

    def deterministic(self) -> Case:
        """The same case without its ``[uncertainty]`` table (the nominal values)."""
        return Case(
            values=self.values,
            duty=self.duty,
            source=self.source,
            explicit_duty=self.explicit_duty,
            defaulted=self.defaulted,
        )

    def with_overrides(self, overrides: Mapping[str, Any]) -> Case:
        """A new validated case with some dotted keys replaced."""
        nested = self.to_dict()
        for k, v in overrides.items():
            _set_dotted(nested, k, v)
        return validate(nested, source=self.source)


def _set_dotted(nested: dict, key: str, value: Any) -> None:
    if "." not in key:
        raise CaseError(f"{key} = {value!r}: allowed keys are section.name, e.g. operation.speed_rpm")
    sec, name = key.split(".", 1)
    if key not in KEYS:
        raise CaseError(f"{key} = {value!r}: unknown key; allowed keys: {', '.join(sorted(KEYS))}")
    nested.setdefault(sec, {})[name] = value


def parse_override(text: str) -> tuple[str, Any]:
    """``"operation.speed_rpm=200"`` -> ``("operation.speed_rpm", 200)``.

    The value is read as a TOML value; a bare word (``left``) is a string.
    """
    if "=" not in text:
        raise CaseError(f"--set {text!r}: allowed form is key=value, e.g. --set operation.speed_rpm=200")
    key, raw = (s.strip() for s in text.split("=", 1))
    try:
        value = tomllib.loads(f"v = {raw}")["v"]
    except tomllib.TOMLDecodeError:
        value = raw
    if isinstance(value, str) and raw.lower() in {"nan", "inf", "+inf", "-inf"}:
        value = float(raw)
    return key, value


def _check_value(key: Key, label: str, value: Any) -> Any:
    if key.kind is bool:
        if not isinstance(value, bool):
            raise out_of_range(label, value, key.allowed())
        return value
    if key.kind is str:
        if hasattr(value, "isoformat") and not isinstance(value, str):  # a TOML date (plan.start_date): ISO text
            value = value.isoformat()
        if not isinstance(value, str) or (key.choices and value not in key.choices):
            raise out_of_range(label, value, key.allowed())
        return value
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise out_of_range(label, value, f"a number in {key.allowed()}")
    v = float(value) if key.kind is float else value
    if key.kind is int and not isinstance(value, int):
        raise out_of_range(label, value, f"a whole number in {key.allowed()}")
    if not key.in_range(float(v)):
        hint = ""
        if key.hi is not None and math.isfinite(v) and v > key.hi and label.endswith("_m"):
            hint = "a length in metres; was it given in mm?"
        elif key.hi is not None and math.isfinite(v) and v > key.hi and label.endswith("_pa"):
            hint = "a stress or hardness in Pa"
        raise out_of_range(label, value, key.allowed(), hint)
    return v


def validate(nested: Mapping[str, Any], source: str = "") -> Case:
    """Validate a nested dict as read from TOML; return a :class:`Case`."""
    values: dict[str, Any] = {}
    for sec, body in nested.items():
        if sec in ("duty", "uncertainty", "requirements"):
            continue
        if sec not in SECTIONS:
            raise CaseError(
                f"[{sec}]: unknown section; allowed sections: {', '.join(SECTIONS)}, duty, uncertainty, requirements"
            )
        if not isinstance(body, Mapping):
            raise CaseError(f"{sec} = {body!r}: allowed a table [{sec}]")
        for name, v in body.items():
            full = f"{sec}.{name}"
            if full not in KEYS:
                known = sorted(k for k in KEYS if k.startswith(sec + "."))
                raise CaseError(f"{full} = {v!r}: unknown key; allowed in [{sec}]: {', '.join(known)}")
            values[full] = _check_value(KEYS[full], full, v)
    for full, key in KEYS.items():
        if full not in values:
            if key.default is REQUIRED and not key.optional:
                raise CaseError(f"{full}: missing; allowed {key.allowed()}" + (f" ({key.doc})" if key.doc else ""))
            values[full] = None if key.default is REQUIRED else key.default

    _check_consistency(values)
    defaulted: frozenset[str] = frozenset()
    if values["wear.coefficient"] is None:  # K belongs to its model (cases.input.calibrated; issue 22)
        from .calibrated import default_coefficient

        values["wear.coefficient"], defaulted = default_coefficient(values), frozenset({"wear.coefficient"})
    duty, explicit = _duty(nested.get("duty"), values)
    from .distributions import parse_uncertainty

    raw_unc = nested.get("uncertainty")
    parse_uncertainty(raw_unc, values)  # checked here, so a bad table fails every command
    unc = MappingProxyType({k: MappingProxyType(dict(v)) for k, v in (raw_unc or {}).items()})
    from .requirements import parse_requirements

    raw_req = nested.get("requirements")
    parse_requirements(raw_req, unc)  # checked here, so a bad table fails every command
    req = MappingProxyType({k: tuple(v) if isinstance(v, list) else v for k, v in (raw_req or {}).items()})
    return Case(
        values=MappingProxyType(values),
        duty=duty,
        source=source,
        explicit_duty=explicit,
        defaulted=defaulted,
        uncertainty=unc,
        requirements=req,
    )


def _check_consistency(v: dict[str, Any]) -> None:
    ri, ra = v["flight.inner_radius_m"], v["flight.outer_radius_m"]
    if ri >= ra:
        raise CaseError(f"flight.inner_radius_m = {ri!r}: allowed below flight.outer_radius_m = {ra!r}")
    t, pitch = v["flight.thickness_m"], v["flight.pitch_m"]
    if pitch > 0 and t >= pitch:
        raise CaseError(f"flight.thickness_m = {t!r}: allowed below flight.pitch_m = {pitch!r} (turns would overlap)")
    if t >= ra - ri:
        raise CaseError(f"flight.thickness_m = {t!r}: allowed below the flight width r_a - r_i = {ra - ri:g} m")
    lump, gap = v["jam.lump_size_m"], v["casing.clearance_m"]
    if lump <= gap:
        raise CaseError(
            f"jam.lump_size_m = {lump!r}: allowed above casing.clearance_m = {gap!r} "
            "(a smaller lump passes through the gap and cannot wedge)"
        )
    if pitch > 0 and lump > pitch:
        raise CaseError(
            f"jam.lump_size_m = {lump!r}: allowed up to flight.pitch_m = {pitch!r} "
            "(a larger lump does not fit between the flights)"
        )
    edge = v["flight.edge_thickness_m"]
    if v["flight.form"] == "helicoid":
        if edge is None:  # volume constancy of the rolled strip (cases.input.rolled; issue 22)
            from .rolled import rolled_edge_thickness_m

            edge = v["flight.edge_thickness_m"] = rolled_edge_thickness_m(t, ri, ra, pitch, v["flight.thickness_basis"])
        if edge > t:
            raise CaseError(
                f"flight.edge_thickness_m = {edge!r}: allowed (0, {t!r}] (a helicoid flight is "
                f"thickest at the root, flight.thickness_m = {t!r})"
            )
    elif edge is not None:
        raise CaseError(
            f"flight.edge_thickness_m = {edge!r}: allowed only with flight.form = 'helicoid' "
            f"(flight.form = {v['flight.form']!r} has one thickness)"
        )
    if v["flight.thickness_basis"] == "normal" and pitch > 0 and t >= ri:
        raise CaseError(
            f"flight.thickness_m = {t!r}: allowed below flight.inner_radius_m = {ri!r} with "
            "flight.thickness_basis = 'normal' (a normal offset of the helicoid reaches past the axis)"
        )
    if v["hardfacing.enabled"]:
        thinnest = t if edge is None else edge
        if v["hardfacing.thickness_m"] >= thinnest:
            raise CaseError(
                f"hardfacing.thickness_m = {v['hardfacing.thickness_m']!r}: allowed below "
                f"{'flight.thickness_m' if edge is None else 'flight.edge_thickness_m'} = {thinnest!r}"
            )


def _duty(raw: Any, values: dict[str, Any]) -> tuple[tuple[DutyPoint, ...], bool]:
    if raw is None:
        return (DutyPoint(values["operation.speed_rpm"], values["operation.fill"], 1.0),), False
    if not isinstance(raw, list) or not raw or not all(isinstance(d, Mapping) for d in raw):
        raise CaseError(f"duty = {raw!r}: allowed a non-empty array of tables [[duty]] with speed_rpm, fill, share")
    points = []
    for i, entry in enumerate(raw):
        got = {}
        for name, v in entry.items():
            label = f"duty[{i}].{name}"
            if name not in DUTY_KEYS:
                raise CaseError(f"{label} = {v!r}: unknown key; allowed: {', '.join(DUTY_KEYS)}")
            got[name] = _check_value(DUTY_KEYS[name], label, v)
        for name, key in DUTY_KEYS.items():
            if name not in got:
                raise CaseError(f"duty[{i}].{name}: missing; allowed {key.allowed()}")
        points.append(DutyPoint(**got))
    total = sum(p.share for p in points)
    if abs(total - 1.0) > 1e-6:
        raise CaseError(f"duty.share (sum) = {total:g}: allowed 1 (the shares of time must add up to 1)")
    return tuple(points), True


def read_toml(path: Path, what: str) -> dict:
    """A TOML file as a dict; a missing or malformed file is one line naming ``what``."""
    if not path.is_file():
        raise CaseError(f"{what} = {str(path)!r}: allowed an existing .toml file")
    try:
        return tomllib.loads(read_text(path, what))
    except tomllib.TOMLDecodeError as exc:
        raise CaseError(f"{what} = {str(path)!r}: not valid TOML ({exc})") from None


def read_nested(path: str | Path, _seen: tuple[Path, ...] = ()) -> dict:
    """A case file as a nested dict, with ``base = "other.toml"`` resolved.

    A variant names its base case (relative to itself) and states only what differs:
    its tables are merged key by key over the base's; a ``[[duty]]`` array replaces the
    base's schedule whole, and so does an ``[uncertainty]`` table the base's (an empty
    ``[uncertainty]`` makes a deterministic variant).
    """
    p = Path(path)
    nested = read_toml(p, "case file")
    base = nested.pop("base", None)
    if base is None:
        return nested
    if not isinstance(base, str):
        raise CaseError(f'base = {base!r} in {p.name}: allowed the file name of another case, e.g. "lx200.toml"')
    bp = (p.parent / base).resolve()
    if bp in _seen or bp == p.resolve():
        raise CaseError(f"base = {base!r} in {p.name}: allowed a case that does not lead back to this one")
    merged = read_nested(bp, _seen + (p.resolve(),))
    for sec, body in nested.items():
        if sec not in ("uncertainty", "requirements") and isinstance(body, dict) and isinstance(merged.get(sec), dict):
            merged[sec] = {**merged[sec], **body}
        else:
            merged[sec] = body
    return merged


def load_case(path: str | Path, overrides: Iterable[str] = ()) -> Case:
    """Read a case file (and its ``base``), apply ``key=value`` overrides, validate."""
    p = Path(path)
    nested = read_nested(p)
    for text in overrides:
        key, value = parse_override(text)
        _set_dotted(nested, key, value)
    return validate(nested, source=str(p))
