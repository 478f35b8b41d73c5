"""``vppdic config``: validate a workflow config file and print the resolved sections, or print
the config's JSON schema (``--schema``), generated from the option declarations."""
from __future__ import annotations

import json
import sys

import yaml

from vppdic.config import config_schema, load_sections
from vppdic.io.config_file import DEFAULT_CONFIG, read_config_file


def _run(args) -> int:
    if args.schema:
        yaml.safe_dump(config_schema(), sys.stdout, sort_keys=False, width=100)
        return 0
    sections = load_sections(read_config_file(args.path))
    print(json.dumps({k: v.to_dict() for k, v in sections.items()}, indent=2))
    return 0


def register(sub) -> None:
    p = sub.add_parser("config", help="validate a workflow config and print it resolved "
                                      "(--schema: print the config schema)")
    p.add_argument("path", nargs="?", default=None,
                   help=f"workflow config YAML [{DEFAULT_CONFIG} if it exists here, else the "
                        f"built-in defaults]")
    p.add_argument("--schema", action="store_true",
                   help="print the JSON schema (YAML syntax) of the workflow config; it is "
                        "vppdic/schemas/config.schema.yaml")
    p.set_defaults(func=_run)
