"""``python -m vppdic.bench NAME [ARGS...]`` runs ``vppdic.bench.NAME.main()``."""
from __future__ import annotations

import importlib
import pkgutil
import sys

import vppdic.bench


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    names = sorted(m.name for m in pkgutil.iter_modules(vppdic.bench.__path__)
                   if not m.name.startswith("_"))
    if not argv or argv[0] in ("-h", "--help"):
        print("usage: python -m vppdic.bench NAME [ARGS...]\navailable: " + ", ".join(names))
        return 0 if argv else 2
    name = argv[0].replace("-", "_")
    if name not in names:
        print(f"unknown benchmark {argv[0]!r}; available: {', '.join(names)}", file=sys.stderr)
        return 2
    module = importlib.import_module(f"vppdic.bench.{name}")
    sys.argv = [f"python -m vppdic.bench {argv[0]}", *argv[1:]]
    return int(module.main() or 0)


if __name__ == "__main__":
    sys.exit(main())
