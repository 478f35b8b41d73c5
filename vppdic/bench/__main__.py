"""``python -m vppdic.bench NAME [ARGS...]`` runs ``vppdic.bench.NAME.main()`` (the same
benchmarks as ``vppdic bench NAME``; dashes and underscores in NAME are the same)."""
from __future__ import annotations

import importlib
import sys

from vppdic.bench import available


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    names = available()
    if not argv or argv[0] in ("-h", "--help"):
        print("usage: python -m vppdic.bench NAME [ARGS...]\navailable: " + ", ".join(names))
        return 0 if argv else 2
    if argv[0].replace("_", "-") not in names:
        print(f"unknown benchmark {argv[0]!r}; available: {', '.join(names)}", file=sys.stderr)
        return 2
    module = importlib.import_module(f"vppdic.bench.{argv[0].replace('-', '_')}")
    sys.argv = [f"python -m vppdic.bench {argv[0]}", *argv[1:]]
    return int(module.main() or 0)


if __name__ == "__main__":
    sys.exit(main())
