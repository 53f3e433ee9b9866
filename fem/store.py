"""Index maps kept on disk between processes: the topology of an open model (``fem.analysis``).

An open model's topology (skfem's DOF numbering, the element node-pair pattern, the clamp's
reduction and the upper-triangle scatter) is a function of the connectivity, the boundaries and
the code that builds it, so it is written once to a file and read back by every later process,
as a compiler keeps its object files: building it is tens of ms on the jam scene's open turn,
reading it under 1 ms (docs/benchmarks.md, the jam scene).

**Where.** ``FLIGHTLIFE_CACHE_DIR``, else ``$XDG_CACHE_HOME/flightlife``, else
``~/.cache/flightlife``; ``FLIGHTLIFE_CACHE_DIR=off`` turns the store off.

**How much.** At most :data:`DEFAULT_MAX_MB` MB (``FLIGHTLIFE_CACHE_MAX_MB`` sets another cap) and
:data:`MAX_FILES` files: after every write the least recently used files (the oldest modification
time; a read touches its file) go until both hold, and a value larger than the whole cap is not
stored at all. ``flightlife cache`` prints the store's place and size, ``flightlife cache --clear``
empties it (:func:`usage`, :func:`clear`).

**When a file is used.** Its name is the SHA-256 of everything the value depends on: the
caller's key (the connectivity's and boundaries' bytes, element, ends), the bytes of the source
files that build it (:data:`SOURCES`), and numpy's and scikit-fem's versions, so a changed
mesh, code or library reads no stale file. A file that cannot be read (truncated, another
format) is removed and the value built again. Files are written to a temporary name and
renamed, so a concurrent reader (a sweep's workers) sees a whole file or none. Any failure to
write (read-only or full disk) leaves the store out of it: the value is still returned.
"""

from __future__ import annotations

import hashlib
import json
import mmap
import os
import tempfile
import time
from functools import lru_cache
from pathlib import Path

import numpy as np

ENV = "FLIGHTLIFE_CACHE_DIR"
#: The environment variable of the size cap, in MB.
MAX_MB_ENV = "FLIGHTLIFE_CACHE_MAX_MB"
#: The default size cap: 200 MB, 20-40 topologies of the default jam turn (5-10 MB each), the
#: largest value an accuracy ladder stores (open turns:3 20x4) included.
DEFAULT_MAX_MB = 200.0
#: Files kept in the store at most (each open turn's topology is 5-10 MB).
MAX_FILES = 32
#: The sources whose code decides what is stored (a change to any of them changes every name).
SOURCES = ("blocks.py", "cells.py", "constraints.py", "elements.py", "store.py", "topologies.py")
FORMAT = "flightlife-store-1"


def directory() -> Path | None:
    """The store's folder, or None when it is off."""
    env = os.environ.get(ENV)
    if env is not None:
        return None if env.strip().lower() in ("", "off", "0", "none") else Path(env)
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "flightlife"


def max_bytes() -> int:
    """The size cap in bytes (``FLIGHTLIFE_CACHE_MAX_MB``, else :data:`DEFAULT_MAX_MB`)."""
    from .errors import FemError

    text = os.environ.get(MAX_MB_ENV)
    if text is None or not text.strip():
        return int(DEFAULT_MAX_MB * 1e6)
    try:
        mb = float(text)
    except ValueError:
        mb = float("nan")
    if not (mb > 0 and mb < float("inf")):
        raise FemError(f"{MAX_MB_ENV} = {text!r}: allowed a size in MB > 0 (default {DEFAULT_MAX_MB:g})")
    return int(mb * 1e6)


def usage(folder: Path | None = None) -> tuple[int, int]:
    """(files, bytes) in the store (0, 0 when it is off or empty)."""
    folder = directory() if folder is None else folder
    if folder is None or not folder.is_dir():
        return 0, 0
    sizes = []
    for p in folder.glob("*.bin"):
        try:
            sizes.append(p.stat().st_size)
        except OSError:  # removed meanwhile by another process's pruning
            pass
    return len(sizes), sum(sizes)


def clear(folder: Path | None = None) -> tuple[int, int]:
    """Remove every file of the store (its values and any writer's temporary files); (files, bytes) removed."""
    folder = directory() if folder is None else folder
    if folder is None or not folder.is_dir():
        return 0, 0
    n = size = 0
    for p in list(folder.glob("*.bin")) + list(folder.glob("*.tmp")):
        try:
            b = p.stat().st_size
            p.unlink()
        except OSError:
            continue
        n, size = n + (p.suffix == ".bin"), size + b
    return n, size


@lru_cache(maxsize=1)
def _code_digest() -> bytes:
    import skfem

    h = hashlib.sha256(FORMAT.encode())
    here = Path(__file__).resolve().parent
    for name in SOURCES:
        h.update((here / name).read_bytes())
    h.update(f"numpy {np.__version__} skfem {getattr(skfem, '__version__', '?')}".encode())
    return h.digest()


def name(kind: str, parts: tuple) -> str:
    """The file name of a value of ``kind`` keyed by ``parts`` (arrays, strings, numbers)."""
    h = hashlib.sha256(_code_digest())
    h.update(kind.encode())
    for p in parts:
        if isinstance(p, np.ndarray):
            a = np.asarray(p, order="C")
            h.update(f"{a.dtype.str}{a.shape}".encode())
            h.update(a.tobytes())
        else:
            h.update(repr(p).encode())
    return f"{kind}-{h.hexdigest()[:40]}.bin"


def load(kind: str, parts: tuple) -> dict[str, np.ndarray] | None:
    """The arrays stored for (``kind``, ``parts``), or None (store off, no file, unreadable file)."""
    folder = directory()
    if folder is None:
        return None
    path = folder / name(kind, parts)
    try:
        with open(path, "rb") as fh:  # private (copy-on-write) map: pages never read are never loaded
            buf = mmap.mmap(fh.fileno(), 0, access=mmap.ACCESS_COPY)
    except (OSError, ValueError):  # no such file, unreadable or empty: a miss
        return None
    try:
        out = _unpack(buf)
    except (ValueError, KeyError, TypeError):  # truncated or not ours: build it again
        try:
            path.unlink()
        except OSError:
            pass
        return None
    try:
        os.utime(path)  # recently used: pruned last
    except OSError:
        pass
    return out


#: The file layout: MAGIC, the header's length (8 bytes, little-endian), the header (JSON: each
#: array's name, dtype, shape and offset), then every array's bytes at a 64-byte aligned offset.
#: The file is mapped (copy-on-write) and the arrays are views of the map: only the pages a solve
#: reads are loaded (numpy's npz would read a zip member and copy each array).
MAGIC = b"FLSTORE1"
ALIGN = 64


def _write(fh, arrays: dict[str, np.ndarray]) -> None:
    """Write ``arrays`` to ``fh`` in the layout above, each straight from its own memory."""
    items, offset, data = [], 0, []
    for key, value in arrays.items():
        a = np.asarray(value, order="C")  # (not ascontiguousarray: it makes a 0-d array 1-d)
        offset = -(-offset // ALIGN) * ALIGN
        items.append({"name": key, "dtype": a.dtype.str, "shape": list(a.shape), "offset": offset})
        data.append((offset, a))
        offset += a.nbytes
    header = json.dumps(items).encode()
    start = -(-(len(MAGIC) + 8 + len(header)) // ALIGN) * ALIGN
    fh.write(MAGIC + len(header).to_bytes(8, "little") + header)
    at = len(MAGIC) + 8 + len(header)
    for off, a in data:
        fh.write(b"\0" * (start + off - at))
        if a.nbytes:
            fh.write(a.reshape(-1).view(np.uint8).data)
        at = start + off + a.nbytes


def _unpack(buf) -> dict[str, np.ndarray]:
    if bytes(buf[: len(MAGIC)]) != MAGIC:
        raise ValueError("not a flightlife store file")
    n = int.from_bytes(buf[len(MAGIC) : len(MAGIC) + 8], "little")
    items = json.loads(bytes(buf[len(MAGIC) + 8 : len(MAGIC) + 8 + n]))
    start = -(-(len(MAGIC) + 8 + n) // ALIGN) * ALIGN
    out = {}
    for it in items:
        dt = np.dtype(it["dtype"])
        count = int(np.prod(it["shape"], dtype=np.int64))
        if start + it["offset"] + count * dt.itemsize > len(buf):
            raise ValueError("truncated store file")
        out[it["name"]] = np.frombuffer(buf, dtype=dt, count=count, offset=start + it["offset"]).reshape(
            tuple(it["shape"])
        )
    return out


def save(kind: str, parts: tuple, arrays: dict[str, np.ndarray]) -> bool:
    """Store ``arrays`` for (``kind``, ``parts``); True when written. Never raises for the disk."""
    folder = directory()
    if folder is None:
        return False
    cap = max_bytes()
    if sum(np.asarray(a).nbytes for a in arrays.values()) > cap:
        return False  # larger than the whole cap: it would evict everything else and then itself
    try:
        folder.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=folder, suffix=".tmp")
        try:
            with os.fdopen(fd, "wb") as fh:
                _write(fh, arrays)
            os.replace(tmp, folder / name(kind, parts))
        except BaseException:
            os.unlink(tmp)
            raise
        _prune(folder, cap)
        return True
    except OSError:
        return False


def _prune(folder: Path, cap_bytes: int) -> None:
    """Remove the least recently used files until at most :data:`MAX_FILES` of at most
    ``cap_bytes`` in all are left, and every temporary file of a writer that died an hour ago or more."""
    files = []
    for p in folder.glob("*.bin"):
        try:
            st = p.stat()
        except OSError:  # another process pruned it meanwhile
            continue
        files.append((st.st_mtime, st.st_size, p))
    files.sort(key=lambda f: f[0])
    total = sum(f[1] for f in files)
    drop = []
    for i, (_, size, p) in enumerate(files):
        if len(files) - i <= MAX_FILES and total <= cap_bytes:
            break
        drop.append(p)
        total -= size
    now = time.time()
    for t in folder.glob("*.tmp"):
        try:
            if t.stat().st_mtime < now - 3600:
                drop.append(t)
        except OSError:
            pass
    for old in drop:
        try:
            old.unlink()
        except OSError:
            pass
