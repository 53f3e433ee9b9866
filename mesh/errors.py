"""The mesh package's user-error class."""

from __future__ import annotations


class MeshError(ValueError):
    """Invalid geometry, profile or mesh parameter.

    The message is one line naming the field, its value and the allowed range.
    The CLI prints any exception whose class has ``user_error = True`` as one
    line and exits with code 2.
    """

    user_error = True


def bad(field: str, value, allowed: str, hint: str = "") -> MeshError:
    """The standard one-line message ``field = value: allowed ...``."""
    msg = f"{field} = {value!r}: allowed {allowed}"
    if hint:
        msg += f" ({hint})"
    return MeshError(msg)
