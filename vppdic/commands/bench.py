"""``vppdic bench NAME [ARGS...]``: run a benchmark module ``vppdic.bench.NAME`` (dashes become
underscores), e.g. ``vppdic bench accuracy-cost``, ``vppdic bench dic``, ``vppdic bench fullscale``."""
from __future__ import annotations

import importlib
import sys

from vppdic.bench import available


def _run(args) -> int:
    name = args.name.replace("-", "_")
    if name.replace("_", "-") not in available():
        raise ValueError(f"unknown benchmark {args.name!r}; available: {', '.join(available())}")
    module = importlib.import_module(f"vppdic.bench.{name}")
    saved = sys.argv
    sys.argv = [f"vppdic bench {args.name}", *args.rest]
    try:
        return int(module.main() or 0)
    finally:
        sys.argv = saved


def register(sub) -> None:
    p = sub.add_parser("bench", help="run a benchmark / accuracy-vs-time study "
                                     "(vppdic bench NAME --help)")
    p.add_argument("name", help="benchmark name, e.g. accuracy-cost, dic, render, ingest, fullscale")
    p.add_argument("rest", nargs="...", help="arguments passed to the benchmark")
    p.set_defaults(func=_run)
