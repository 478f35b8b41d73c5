"""Reading a workflow config file for the commands that take ``--config``.

The workflow config (``workflow/config/config.yaml`` in a project checkout) holds only the
overrides of a run: every default lives with its option declaration (:mod:`vppdic.config`).
So a command run outside a checkout, where that default path does not exist, runs with the
built-in defaults (and says so), while a config file named explicitly must exist and parse.
"""
from __future__ import annotations

import logging
import os
from pathlib import Path
from typing import Any, Mapping

import yaml

from vppdic.io.yamlsafe import EXP_FLOAT, load_yaml_numbers

#: where a command looks for the workflow config when none is given (relative to the cwd)
DEFAULT_CONFIG = "workflow/config/config.yaml"

log = logging.getLogger(__name__)


def read_config_file(path: str | os.PathLike | None) -> dict[str, Any]:
    """The mapping of a workflow config file (section -> options).

    ``None``: :data:`DEFAULT_CONFIG` if it exists in the working directory, else ``{}`` (the
    built-in defaults) with a warning; ``""``: ``{}``; any other path must be a readable YAML
    mapping, else ``ValueError`` naming the file and what was expected.
    """
    if path is None:
        if not Path(DEFAULT_CONFIG).is_file():
            log.warning("no %s under %s: using the built-in defaults (give --config PATH to "
                        "use a workflow config)", DEFAULT_CONFIG, Path.cwd())
            return {}
        path = DEFAULT_CONFIG
    if str(path) == "":
        return {}
    p = Path(path)
    if not p.is_file():
        raise ValueError(f"{p}: config file {'is a folder' if p.is_dir() else 'not found'}; "
                         f"expected a workflow config YAML (e.g. {DEFAULT_CONFIG} of the "
                         f"project), or '' for the built-in defaults")
    try:
        data = load_yaml_numbers(p.read_text(encoding="utf-8"), p)
    except UnicodeDecodeError as exc:
        raise ValueError(f"{p}: not UTF-8 text ({exc.reason} at byte {exc.start}); expected a "
                         f"workflow config YAML") from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"line {mark.line + 1}: " if mark is not None else ""
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise ValueError(f"{p}: {where}not valid YAML ({problem}); expected 'section:' "
                         f"mappings of options (vppdic config --schema)") from None
    if data is None:
        return {}
    if not isinstance(data, dict):
        raise ValueError(f"{p}: top level is a {type(data).__name__}; expected a mapping of "
                         f"sections (dic:, strain:, models:, ...)")
    return data


def config_section(path: str | os.PathLike | None, name: str) -> dict[str, Any]:
    """The options of section ``name`` of the config :func:`read_config_file` reads (``{}``
    if the section is absent or empty); a section that is not a mapping is a ``ValueError``."""
    section = read_config_file(path).get(name)
    if section is None:
        return {}
    if not isinstance(section, dict):
        where = DEFAULT_CONFIG if path is None else path
        raise ValueError(f"{where}: section {name!r}: found {section!r}; expected a mapping of "
                         f"its options ('{name}:' followed by indented 'option: value' lines)")
    return dict(section)


def config_help(section: str) -> str:
    """The ``--config`` help text of a command that uses section ``section``."""
    return (f"workflow config YAML whose '{section}' section is used [{DEFAULT_CONFIG} if it "
            f"exists here, else the built-in defaults; '' = the defaults]")


def check_config_numbers(paths) -> None:
    """Refuse, in each of the config files ``paths``, the integers that YAML 1.1 reads in
    another base than ten (``025`` is 21, ``1:20`` is 80: :mod:`vppdic.io.yamlsafe`).
    Snakemake parses the workflow's config files itself and would pass those on silently; the
    workflow calls this on them first. A missing file is Snakemake's to report."""
    for path in paths:
        p = Path(path)
        if p.is_file():
            load_yaml_numbers(p.read_text(encoding="utf-8"), p)


def exponent_numbers(config: dict[str, Any], schema: Mapping[str, Any]) -> list[str]:
    """Turn into floats, in place, the options of ``config`` (section -> option -> value)
    that the JSON ``schema`` types as numbers and that arrived as text in exponent notation
    without a decimal point (``1e-4``: text to YAML 1.1, and so to Snakemake). Returns their
    dotted names. Text anywhere else (names, lists) is left as it is."""
    changed = []
    for section, options in config.items():
        props = schema.get("properties", {}).get(section, {}).get("properties", {})
        if not isinstance(options, dict):
            continue
        for key, value in options.items():
            if (props.get(key, {}).get("type") == "number" and isinstance(value, str)
                    and EXP_FLOAT.match(value.strip())):
                options[key] = float(value)
                changed.append(f"{section}.{key}")
    return changed
