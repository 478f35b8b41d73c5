"""``vppdic config``: validate a workflow config file and print the resolved sections."""
from __future__ import annotations

import json

import yaml

from vppdic.config import load_sections


def _run(args) -> int:
    with open(args.path, encoding="utf-8") as fh:
        mapping = yaml.safe_load(fh) or {}
    sections = load_sections(mapping)
    print(json.dumps({k: v.to_dict() for k, v in sections.items()}, indent=2))
    return 0


def register(sub) -> None:
    p = sub.add_parser("config", help="validate a workflow config and print it resolved")
    p.add_argument("path", nargs="?", default="workflow/config/config.yaml")
    p.set_defaults(func=_run)
