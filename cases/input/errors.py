"""User-facing input errors.

Every bad input ends as one line on stderr and exit code 2 (see ``cases.cli``).
The lower packages (``wear``, ``mesh``, ``fem``) raise their own ``InputError``
subclasses of :class:`ValueError`; the CLI treats those the same way.
"""

from __future__ import annotations


class CaseError(ValueError):
    """A case file, override, sweep file or data file is invalid.

    The message is one line naming the field, its value and the allowed range.
    """

    #: The CLI prints any exception whose class has ``user_error = True`` as
    #: one line and exits 2. ``wear``, ``mesh`` and ``fem`` mark their own
    #: input errors the same way without importing this module.
    user_error = True


def out_of_range(key: str, value, allowed: str, hint: str = "") -> CaseError:
    """Build the standard one-line message ``key = value: allowed ...``."""
    msg = f"{key} = {value!r}: allowed {allowed}"
    if hint:
        msg += f" ({hint})"
    return CaseError(msg)
