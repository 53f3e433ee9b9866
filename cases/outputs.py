"""Output folders that are either complete or absent.

A run writes into a hidden staging folder next to the target and renames it into place
only when every file is written. A failed or interrupted run leaves no folder that
looks complete. An existing result folder is never deleted: it is moved aside to
``DIR.old-YYYYmmdd-HHMMSS`` first.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import time
from pathlib import Path
from typing import Iterator


@contextlib.contextmanager
def staged_output(out_dir: str | Path) -> Iterator[Path]:
    """Yield a staging folder; on success it becomes ``out_dir``."""
    target = Path(out_dir).resolve()
    target.parent.mkdir(parents=True, exist_ok=True)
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
