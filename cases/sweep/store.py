"""The results store: one SQLite file, one row per design.

``DIR/results.sqlite`` holds two tables:

- ``designs``: one row per design, keyed by ``design_id``. Planned rows start
  with ``status = 'pending'``; a finished design is written in one transaction
  as ``ok`` or ``error`` with its outputs, or the error's type and message.
  Input columns are the sweep's case keys (``"operation.speed_rpm"``, booleans
  as 0/1); output columns are whatever the runner returns (``life_hours``,
  ``governing_criterion``, ``margin.<criterion>``, ``seconds.<phase>`` ...), added
  as they first appear.
- ``meta``: key/value text about the sweep (file, base case, keys, runner).

The journal is WAL with ``synchronous = FULL``: a row whose transaction has
committed survives a SIGKILL of the sweep (and a power cut). Only the driver
process writes; workers return rows to it. The driver folds the WAL into the main
file (:func:`checkpoint`) when a run ends, interrupted or not, so ``results.sqlite``
alone then holds every result. Read it with :func:`read_results`
or ``pandas.read_sql("SELECT * FROM designs", sqlite3.connect(path))``.

A store that SQLite cannot read (truncated, overwritten, not a database) is found by
:func:`damage` before a run; :func:`salvage` moves it aside and reads back the finished
rows that can still be read, row by row.
"""

from __future__ import annotations

import json
import os
import sqlite3
from collections.abc import Iterable, Mapping
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from ..input.errors import CaseError
from ..input.schema import KEYS

STORE_NAME = "results.sqlite"

_FIXED = (
    ("design_id", "TEXT PRIMARY KEY"),
    ("seq", "INTEGER"),
    ("label", "TEXT"),
    ("status", "TEXT NOT NULL"),
    ("error", "TEXT"),
    ("error_type", "TEXT"),
    ("user_error", "INTEGER"),
    ("wall_s", "REAL"),
    ("worker", "TEXT"),
    ("finished_utc", "TEXT"),
    ("throughput_kg_per_s", "REAL"),
    ("case_json", "TEXT"),
)


def q(name: str) -> str:
    """Quote an SQL identifier (column names contain dots)."""
    return '"' + name.replace('"', '""') + '"'


LOCK_NAME = "results.lock"


def lock(out_dir: str | Path):
    """Hold an exclusive lock on the store's folder (an open file; close it to release).

    ``flock`` is released by the kernel when the process ends, even on SIGKILL, so a
    killed sweep never leaves a stale lock. Where ``fcntl`` is missing (Windows) no lock
    is taken.
    """
    f = open(Path(out_dir) / LOCK_NAME, "a+")
    try:
        import fcntl
    except ImportError:  # pragma: no cover - not POSIX
        return f
    try:
        fcntl.flock(f.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        f.close()
        raise CaseError(
            f"--out = {str(out_dir)!r}: another sweep is running on this store; "
            "allowed: one sweep per --out folder at a time"
        ) from None
    return f


def store_path(out_dir: str | Path) -> Path:
    p = Path(out_dir)
    return p if p.suffix == ".sqlite" else p / STORE_NAME


def connect(path: str | Path) -> sqlite3.Connection:
    conn = sqlite3.connect(str(path), timeout=30.0)
    conn.execute("PRAGMA journal_mode=WAL")
    conn.execute("PRAGMA synchronous=FULL")
    return conn


def create(path: str | Path) -> sqlite3.Connection:
    conn = connect(path)
    with conn:
        conn.execute("CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT)")
        cols = ", ".join(f"{q(n)} {t}" for n, t in _FIXED)
        conn.execute(f"CREATE TABLE IF NOT EXISTS designs ({cols})")
    return conn


def columns(conn: sqlite3.Connection) -> set[str]:
    return {r[1] for r in conn.execute("PRAGMA table_info(designs)")}


def _sql_type(key: str, value: Any) -> str:
    if key in KEYS:
        return {float: "REAL", int: "INTEGER", bool: "INTEGER", str: "TEXT"}[KEYS[key].kind]
    if isinstance(value, str):
        return "TEXT"
    if isinstance(value, (int, float)):
        return "REAL"
    return ""


def _ensure_columns(conn: sqlite3.Connection, row: Mapping[str, Any]) -> None:
    have = columns(conn)
    for k, v in row.items():
        if k not in have:
            conn.execute(f"ALTER TABLE designs ADD COLUMN {q(k)} {_sql_type(k, v)}".rstrip())
            have.add(k)


def meta(conn: sqlite3.Connection) -> dict[str, str]:
    return dict(conn.execute("SELECT key, value FROM meta"))


def ids_by_status(conn: sqlite3.Connection) -> dict[str, str]:
    return dict(conn.execute("SELECT design_id, status FROM designs"))


def plan(conn: sqlite3.Connection, rows: Iterable[Mapping[str, Any]], info: Mapping[str, Any]) -> int:
    """Insert planned designs not yet in the store as ``pending``; refresh seq and label.

    ``rows`` carry ``design_id``, ``seq``, ``label``, ``case_json`` and the input keys (the
    throughput estimate comes with the finished row). Returns the number inserted.
    """
    added = 0
    with conn:
        for row in rows:
            row = dict(row)
            _ensure_columns(conn, row)
            names = list(row)
            cur = conn.execute(
                f"INSERT OR IGNORE INTO designs ({', '.join(q(n) for n in names)}, status) "
                f"VALUES ({', '.join('?' for _ in names)}, 'pending')",
                [row[n] for n in names],
            )
            if cur.rowcount:
                added += 1
            else:
                conn.execute(
                    "UPDATE designs SET seq = ?, label = ? WHERE design_id = ?",
                    (row["seq"], row["label"], row["design_id"]),
                )
        stamp = datetime.now(UTC).isoformat(timespec="seconds")
        conn.execute("INSERT OR IGNORE INTO meta VALUES ('created_utc', ?)", (stamp,))
        conn.execute("INSERT OR REPLACE INTO meta VALUES ('updated_utc', ?)", (stamp,))
        for k, v in info.items():
            conn.execute("INSERT OR REPLACE INTO meta VALUES (?, ?)", (k, v if isinstance(v, str) else json.dumps(v)))
    return added


def record(conn: sqlite3.Connection, row: Mapping[str, Any]) -> None:
    """Write one finished design, in one transaction."""
    row = dict(row)
    did = row.pop("design_id")
    with conn:
        _ensure_columns(conn, row)
        sets = ", ".join(f"{q(k)} = ?" for k in row)
        cur = conn.execute(f"UPDATE designs SET {sets} WHERE design_id = ?", [*row.values(), did])
        if cur.rowcount != 1:
            raise RuntimeError(f"design {did} is not planned in the store")


def reset(conn: sqlite3.Connection, design_ids: Iterable[str]) -> None:
    """Mark designs pending again (``--retry-errors``)."""
    with conn:
        conn.executemany(
            "UPDATE designs SET status = 'pending', error = NULL, error_type = NULL, "
            "user_error = NULL WHERE design_id = ?",
            [(d,) for d in design_ids],
        )


def read_results(path: str | Path):
    """The ``designs`` table as a pandas DataFrame, in sweep order."""
    import pandas as pd

    p = store_path(path)
    if not p.is_file():
        raise CaseError(f"results store = {str(p)!r}: allowed an existing {STORE_NAME}")
    conn = sqlite3.connect(str(p), timeout=30.0)
    try:
        return pd.read_sql("SELECT * FROM designs ORDER BY seq", conn)
    except (sqlite3.DatabaseError, pd.errors.DatabaseError) as exc:
        raise CaseError(
            f"results store = {str(p)!r}: cannot be read ({exc}); allowed an intact store "
            "(flightlife sweep SWEEP --out DIR --resume recovers the readable rows)"
        ) from None
    finally:
        conn.close()


def checkpoint(conn: sqlite3.Connection) -> None:
    """Fold the WAL into the main file and empty it: ``results.sqlite`` alone holds every row."""
    conn.execute("PRAGMA wal_checkpoint(TRUNCATE)").fetchall()


def damage(path: str | Path) -> str | None:
    """None for an intact store; otherwise what SQLite says is wrong with it (one line)."""
    try:
        conn = sqlite3.connect(str(path), timeout=30.0)
    except sqlite3.DatabaseError as exc:
        return str(exc)
    try:
        bad = [r[0] for r in conn.execute("PRAGMA quick_check").fetchall() if r[0] != "ok"]
        if bad:
            return "; ".join(bad[:3])
        if "status" not in columns(conn):
            return "it holds no designs table"
        return None
    except sqlite3.DatabaseError as exc:
        return str(exc)
    finally:
        conn.close()


def salvage(path: str | Path, max_rowid: int) -> tuple[Path, list[dict[str, Any]]]:
    """Move a damaged store (and its -wal, -shm) aside to ``results.damaged-<UTC stamp>.sqlite``;
    return that path and every finished (``ok``/``error``) row still readable, probing rowids
    1..``max_rowid`` one by one so that one bad page loses only the rows on it."""
    p = Path(path)
    stamp = datetime.now(UTC).strftime("%Y%m%dT%H%M%S")
    aside = p.with_name(f"{p.stem}.damaged-{stamp}{p.suffix}")
    for ext in ("", "-wal", "-shm"):
        if os.path.exists(f"{p}{ext}"):
            os.replace(f"{p}{ext}", f"{aside}{ext}")
    rows: list[dict[str, Any]] = []
    try:
        conn = sqlite3.connect(str(aside), timeout=30.0)
    except sqlite3.DatabaseError:
        return aside, rows
    try:
        names = [r[1] for r in conn.execute("PRAGMA table_info(designs)")]
        for rowid in range(1, max_rowid + 1):
            try:
                r = conn.execute("SELECT * FROM designs WHERE rowid = ?", (rowid,)).fetchone()
            except sqlite3.DatabaseError:
                continue
            if r is not None and len(r) == len(names):
                row = dict(zip(names, r))
                if row.get("status") in ("ok", "error") and row.get("design_id"):
                    rows.append(row)
    except sqlite3.DatabaseError:
        pass
    finally:
        conn.close()
    return aside, rows
