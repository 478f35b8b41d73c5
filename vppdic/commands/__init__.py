"""One module per ``vppdic`` subcommand; each defines ``register(subparsers)``."""
from __future__ import annotations

import argparse


def positive_int(text: str) -> int:
    """argparse type of a count that must be at least 1 (threads, workers)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number >= 1, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a whole number >= 1, got {value}")
    return value
