"""Output folders that are either complete or absent, and the JSON they hold.

A run writes into a hidden staging folder next to the target and renames it into place
only when every file is written. A failed or interrupted run leaves no folder that
looks complete. An existing result folder is never deleted: it is moved aside to
``DIR.old-YYYYmmdd-HHMMSS`` first. A staging folder left by a killed run (its process
is gone) is removed by the next run into the same target, which says so on stderr.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import shutil
import sys
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np


def jsonable(obj: Any) -> Any:
    """``obj`` with numpy arrays and scalars as Python lists and numbers, inf/nan as None."""
    if isinstance(obj, np.ndarray):
        return [jsonable(x) for x in obj.tolist()]
    if isinstance(obj, np.generic):
        return jsonable(obj.item())
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    if isinstance(obj, dict):
        return {k: jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [jsonable(v) for v in obj]
    return obj


def json_text(obj: Any) -> str:
    """The JSON of every output (summary.json, study.json, ``--json``): indent 1, a final newline."""
    return json.dumps(jsonable(obj), indent=1) + "\n"


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # another user's live process
        return True
    return True


def remove_stale_staging(target: Path) -> list[Path]:
    """Remove ``.NAME.partial-<pid>`` folders next to ``target`` whose process has ended."""
    removed = []
    for d in target.parent.glob(f".{target.name}.partial-*"):
        pid = d.name.rpartition("-")[2]
        if d.is_dir() and pid.isdigit() and int(pid) != os.getpid() and not _alive(int(pid)):
            shutil.rmtree(d, ignore_errors=True)
            print(f"flightlife: removed {d} (left by process {pid}, which is no longer running)", file=sys.stderr)
            removed.append(d)
    return removed


@contextlib.contextmanager
def staged_output(out_dir: str | Path) -> Iterator[Path]:
    """Yield a staging folder; on success it becomes ``out_dir``."""
    target = Path(out_dir).resolve()
    target.parent.mkdir(parents=True, exist_ok=True)
    remove_stale_staging(target)
    staging = target.parent / f".{target.name}.partial-{os.getpid()}"
    if staging.exists():
        shutil.rmtree(staging)
    staging.mkdir()
    try:
        yield staging
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
    if target.exists():
        stamp = time.strftime("%Y%m%d-%H%M%S")
        aside = target.parent / f"{target.name}.old-{stamp}"
        n = 1
        while aside.exists():
            aside = target.parent / f"{target.name}.old-{stamp}-{n}"
            n += 1
        target.rename(aside)
    staging.rename(target)
