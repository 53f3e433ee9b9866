"""The user errors of ``fem``: one line naming the field, its value and the allowed range."""

from __future__ import annotations


class FemError(ValueError):
    """A bad input to the finite-element model (element, ends, load, model size ...)."""

    #: The CLI prints any exception whose class has ``user_error = True`` as one line, exit 2.
    user_error = True


def out_of_range(field: str, value, allowed: str, hint: str = "") -> FemError:
    """``field = value: allowed ...`` (and a hint in brackets)."""
    msg = f"{field} = {value!r}: allowed {allowed}"
    if hint:
        msg += f" ({hint})"
    return FemError(msg)
