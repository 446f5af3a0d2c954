"""Compile the test environment's modules once, on every core, before the suite imports them (make test).

uv installs no .pyc files, and the suite's two test processes and their servers would otherwise compile
the same fresh modules side by side. ``compileall -j`` keeps its parent busy handing out one file at a
time (44-45 s here, on 1.3 of 2 cores); one plain ``compileall`` per core, each over its share of the
folders and files (balanced by source size), took 29 s for the same 17,000 files, back to back.

Usage: ``python tests/precompile.py -x REGEX PATH...`` (REGEX: what not to compile, as compileall's ``-x``;
a PATH that is a folder is split into its entries). The exit status is the worst of the compilers'.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
from pathlib import Path


def source_bytes(path: Path) -> int:
    """The size of the Python source at ``path`` (a file, or every .py file under a folder)."""
    if path.is_file():
        return path.stat().st_size
    return sum((Path(root) / name).stat().st_size
               for root, _, names in os.walk(path) for name in names if name.endswith(".py"))


def shares(paths: list[Path], count: int) -> list[list[Path]]:
    """``paths`` in ``count`` groups of about equal source size, largest first into the lightest group."""
    groups: list[list[Path]] = [[] for _ in range(count)]
    sizes = [0] * count
    for size, path in sorted(((source_bytes(p), p) for p in paths), key=lambda item: -item[0]):
        lightest = sizes.index(min(sizes))
        groups[lightest].append(path)
        sizes[lightest] += size
    return [group for group in groups if group]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("-x", dest="exclude", required=True, help="a regex of paths not to compile (compileall -x)")
    parser.add_argument("paths", nargs="+", type=Path, help="folders (split into their entries) and files")
    args = parser.parse_args(argv)
    entries = [entry for path in args.paths for entry in (sorted(path.iterdir()) if path.is_dir() else [path])]
    compilers = [subprocess.Popen([sys.executable, "-m", "compileall", "-q", "-x", args.exclude, *map(str, group)])
                 for group in shares(entries, os.cpu_count() or 1)]
    return max(compiler.wait() for compiler in compilers)


if __name__ == "__main__":
    sys.exit(main())
