"""Files a command reads and paths it writes, checked before any work starts.

Every problem is one :class:`~cases.input.errors.CaseError` line naming the option and the
path (the CLI prints it and exits 2):

- :func:`read_text`: a case, sweep, calibration or inspection file that is missing, not
  readable, binary or not UTF-8;
- :func:`check_output_file` / :func:`check_output_dir`: an output that cannot be written
  (an empty name, a folder given for a file or a file for a folder, a missing parent
  folder for a file, a folder where a new file cannot be created). The check creates a
  probe file and removes it, so it sees what the kernel allows (read-only mounts,
  ``/proc``, permissions), not what the mode bits suggest; it leaves nothing behind.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from .errors import CaseError


def read_text(path: str | Path, what: str) -> str:
    """The UTF-8 text of ``path``; a missing, unreadable, binary or non-UTF-8 file is one line."""
    p = Path(path)
    try:
        data = p.read_bytes()
    except OSError as exc:
        raise CaseError(
            f"{what} = {str(p)!r}: cannot be read ({exc.strerror or exc}); allowed a readable text file"
        ) from None
    if b"\x00" in data:
        raise CaseError(f"{what} = {str(p)!r}: a binary file (it holds NUL bytes); allowed a UTF-8 text file")
    try:  # a UTF-8 byte-order mark (a spreadsheet's "CSV UTF-8") is not part of the text (issue 26)
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise CaseError(
            f"{what} = {str(p)!r}: not UTF-8 text (byte {exc.start} is 0x{data[exc.start]:02x}); "
            "allowed a UTF-8 text file (re-save it as UTF-8)"
        ) from None


def _nonempty(value, what: str) -> Path:
    if value is None or not str(value).strip():
        raise CaseError(f"{what} = {value!r}: allowed a non-empty path")
    return Path(value)


def _probe(folder: Path, what: str, value) -> None:
    """Create and remove a file in ``folder``; refuse when the kernel does not allow it."""
    try:
        fd, name = tempfile.mkstemp(prefix=".flightlife-probe-", dir=folder)
    except OSError as exc:
        raise CaseError(
            f"{what} = {str(value)!r}: cannot write in {str(folder)!r} "
            f"({exc.strerror or exc}); allowed a path in a writable folder"
        ) from None
    os.close(fd)
    os.unlink(name)


def _existing_ancestor(p: Path) -> Path:
    a = p.absolute()
    while not a.exists() and a != a.parent:
        a = a.parent
    return a


def check_output_file(value, what: str) -> Path:
    """``value`` as a file path that can be written: not a folder, in an existing writable folder."""
    p = _nonempty(value, what)
    if p.is_dir():
        raise CaseError(f"{what} = {str(value)!r}: is a folder; allowed a file name")
    parent = p.absolute().parent
    if not parent.is_dir():
        anc = _existing_ancestor(parent)
        why = "is a file" if anc.exists() and not anc.is_dir() else "does not exist"
        raise CaseError(
            f"{what} = {str(value)!r}: its folder {str(parent)!r} {why}; allowed a file in an existing, writable folder"
        )
    _probe(parent, what, value)
    if p.exists() and not os.access(p, os.W_OK):
        raise CaseError(
            f"{what} = {str(value)!r}: an existing file that cannot be overwritten; allowed a writable path"
        )
    return p


def check_output_dir(value, what: str) -> Path:
    """``value`` as an output folder that can be made: not a file; its nearest existing
    ancestor a writable folder (missing parents are created when the results are written)."""
    p = _nonempty(value, what)
    if p.exists() and not p.is_dir():
        raise CaseError(f"{what} = {str(value)!r}: is an existing file; allowed a folder")
    if p.is_dir():
        _probe(p, what, value)
    anc = _existing_ancestor(p.absolute().parent)
    if not anc.is_dir():
        raise CaseError(f"{what} = {str(value)!r}: {str(anc)!r} is a file, not a folder; allowed a folder path")
    _probe(anc, what, value)
    return p
