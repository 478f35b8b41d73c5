"""The ``vppdic`` command line.

Subcommands live one per module in :mod:`vppdic.commands`; each module defines
``register(subparsers)`` that adds its parser and sets ``func`` (a callable taking the parsed
``argparse.Namespace`` and returning an exit code). ``vppdic --help`` lists them all.
"""
from __future__ import annotations

import argparse
import importlib
import logging
import os
import pkgutil
import signal
import sys
import threading

import vppdic
import vppdic.commands


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="vppdic",
        description="Four-point bending of vacuum-packed particle beams: synth, ingest, dic, "
                    "strain, profiles, stiffness, models, compare, report, config, bench, docs.")
    parser.add_argument("--version", action="version", version=f"vppdic {vppdic.__version__}")
    parser.add_argument("-v", "--verbose", action="count", default=0,
                        help="more log output (-v info, -vv debug)")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for info in sorted(pkgutil.iter_modules(vppdic.commands.__path__), key=lambda m: m.name):
        if info.name.startswith("_"):
            continue
        module = importlib.import_module(f"vppdic.commands.{info.name}")
        module.register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    level = (logging.WARNING, logging.INFO, logging.DEBUG)[min(args.verbose, 2)]
    logging.basicConfig(level=level, format="%(asctime)s %(name)s %(levelname)s: %(message)s",
                        stream=sys.stderr)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    # a terminated run unwinds like an interrupted one, so atomic writes remove their
    # temporary files (SIGKILL cannot be caught; the workflow's onstart removes those)
    main_thread = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGTERM, _terminate) if main_thread else None
    try:
        return int(args.func(args) or 0)
    except BrokenPipeError:  # output piped into e.g. `head`, which stopped reading
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 1
    except (ValueError, OSError) as exc:  # caller mistakes, bad input, a file system refusal
        logging.getLogger("vppdic").debug("traceback", exc_info=True)
        print(f"vppdic {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"vppdic {args.command}: interrupted", file=sys.stderr)
        return 130
    finally:
        if main_thread:
            signal.signal(signal.SIGTERM, previous)


def _terminate(signum, frame):
    raise KeyboardInterrupt


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
