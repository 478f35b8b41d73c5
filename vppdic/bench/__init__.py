"""Benchmarks and accuracy-versus-time studies: ``vppdic bench NAME`` or
``python -m vppdic.bench NAME`` runs ``vppdic.bench.NAME.main()`` (docs/performance.md)."""
from __future__ import annotations

import pkgutil

#: modules of this package that serve the benchmarks and are not benchmarks themselves
HELPERS = frozenset({"folders", "naive_reference", "tradeoff"})


def available() -> list[str]:
    """Names of the benchmarks (module names with dashes: ``dic-speed``, ``accuracy-cost``)."""
    return sorted(m.name.replace("_", "-") for m in pkgutil.iter_modules(__path__)
                  if not m.name.startswith("_") and m.name not in HELPERS)
