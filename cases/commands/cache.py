"""``flightlife cache``: where the topology store is, how big, its cap; ``--clear`` empties it.

The store (``fem.store``) keeps an open model's topology on disk between processes, in
``FLIGHTLIFE_CACHE_DIR`` (default ``~/.cache/flightlife``; ``off``: no store), at most
``FLIGHTLIFE_CACHE_MAX_MB`` MB (default 200) and 32 files, the least recently used going first.
"""

from __future__ import annotations

import argparse

from .common import print_json

HELP = "show the topology store's place, size and cap (--clear: empty it)"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--clear", action="store_true", help="remove every file of the store")
    parser.add_argument("--json", action="store_true", help="print a JSON summary instead of text")


def run(args: argparse.Namespace) -> int:
    from fem import store

    folder = store.directory()
    cap = store.max_bytes()
    removed = store.clear(folder) if args.clear and folder is not None else (0, 0)
    files, size = store.usage(folder)
    summary = {
        "directory": None if folder is None else str(folder),
        "files": files,
        "bytes": size,
        "max_bytes": cap,
        "max_files": store.MAX_FILES,
        "removed_files": removed[0],
        "removed_bytes": removed[1],
    }
    if args.json:
        print_json(summary)
        return 0
    if folder is None:
        print(f"topology store off ({store.ENV}=off): nothing kept between processes")
        return 0
    if args.clear:
        print(f"removed {removed[0]} files, {removed[1] / 1e6:.1f} MB from {folder}")
    print(
        f"topology store {folder}: {files} files, {size / 1e6:.1f} MB (cap {cap / 1e6:g} MB, {store.MAX_MB_ENV}; "
        f"at most {store.MAX_FILES} files; the least recently used go first)"
    )
    return 0
