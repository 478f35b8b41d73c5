"""Bounded, strict YAML loading for lab files (manifests): no aliases, no duplicate keys,
bounded size and nesting, finite numbers only, text encodings named.

A manifest is a few hundred bytes of plain keys and values. Everything YAML allows beyond
that is refused here, with the line, before anything is built from it:

- files larger than :data:`MAX_BYTES` (read no further than that);
- anchors/aliases (``&a`` / ``*a``): an alias expansion ("billion laughs") can turn a few
  hundred bytes into gigabytes; no manifest needs them, so the first alias is an error;
- nesting deeper than :data:`MAX_DEPTH` (a pathological ``[[[[...`` would exhaust the stack);
- a key given twice in one mapping (YAML keeps the last value silently);
- ``.nan`` / ``.inf`` / overflowing floats such as ``1.0e+400``, anywhere in the document;
- text that is not UTF-8: UTF-16/32 (a Windows editor's "Unicode"), binary content;
- integers that YAML 1.1 reads in another base: a leading zero (``012`` is octal 10), ``0x``
  (hexadecimal), ``0b`` (binary) and ``1:20`` (base 60, read as 80). A lab file means
  decimal; the value is refused with what YAML would have made of it.

Numbers in exponent notation without a decimal point (``5e-2``, ``2E5``), which YAML 1.1
reads as text, are read as the floats they are (as YAML 1.2 does).

Errors are :class:`YamlError` (a ValueError) as ``<file>: line <n>: <what>; expected <what>``.
"""
from __future__ import annotations

import math
import re
from pathlib import Path
from typing import Any

import yaml

#: largest accepted file [bytes] (a full manifest is ~2 kB)
MAX_BYTES = 256 * 1024
#: deepest accepted nesting of mappings / sequences
MAX_DEPTH = 20

_BOMS = ((b"\x00\x00\xfe\xff", "UTF-32 (big-endian)"), (b"\xff\xfe\x00\x00", "UTF-32 (little-endian)"),
         (b"\xfe\xff", "UTF-16 (big-endian)"), (b"\xff\xfe", "UTF-16 (little-endian)"))


class YamlError(ValueError):
    """A YAML file is too large, not UTF-8, malformed, or uses a refused construct."""


class _Refused(yaml.YAMLError):
    def __init__(self, line: int, what: str):
        super().__init__(what)
        self.line = line
        self.what = what


_Base = getattr(yaml, "CSafeLoader", yaml.SafeLoader)  #: libyaml's parser when available


def _check_events(text: str) -> None:
    """Refuse aliases and deep nesting from the event stream, before any node is composed."""
    depth = 0
    for event in yaml.parse(text, Loader=_Base):
        if isinstance(event, yaml.AliasEvent):
            raise _Refused(event.start_mark.line + 1,
                           f"YAML alias '*{event.anchor}'; expected plain values (anchors and "
                           f"aliases are not allowed in a lab file: write each value out)")
        if isinstance(event, (yaml.MappingStartEvent, yaml.SequenceStartEvent)):
            depth += 1
            if depth > MAX_DEPTH:
                raise _Refused(event.start_mark.line + 1,
                               f"nesting deeper than {MAX_DEPTH} levels; expected a flat manifest "
                               f"of sections and values")
        elif isinstance(event, (yaml.MappingEndEvent, yaml.SequenceEndEvent)):
            depth -= 1


#: integers YAML 1.1 reads in a base other than ten (sexagesimal ``1:20`` included)
_OTHER_BASE = re.compile(r"^[-+]?(0[0-9_]+|0[xX][0-9a-fA-F_]+|0b[01_]+|[1-9][0-9_]*(:[0-5]?[0-9])+)$")
#: exponent notation without a decimal point, text to YAML 1.1
EXP_FLOAT = re.compile(r"^[-+]?[0-9][0-9_]*[eE][-+]?[0-9]+$")


class _StrictLoader(_Base):
    """Safe loader whose mappings refuse duplicate keys (aliases and depth: :func:`_check_events`),
    integers in another base than ten refused, exponent notation read as a float."""

    def construct_yaml_int(self, node):
        text = str(node.value)
        if _OTHER_BASE.match(text):
            value = super().construct_yaml_int(node)
            base = ("base 60" if ":" in text else "hexadecimal" if "x" in text.lower()
                    else "binary" if "b" in text else "octal")
            raise _Refused(node.start_mark.line + 1,
                           f"'{text}' is read by YAML as the {base} number {value}; expected a "
                           f"plain decimal number (quote it if it is a name, a date or a time)")
        return super().construct_yaml_int(node)

    def construct_mapping(self, node, deep=False):
        seen: dict[Any, int] = {}
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=True)
            try:
                hash(key)
            except TypeError:
                raise _Refused(key_node.start_mark.line + 1,
                               "a mapping key that is not a plain value; expected a key name") from None
            line = key_node.start_mark.line + 1
            if key in seen:
                raise _Refused(line, f"key {key!r} is given twice (first on line {seen[key]}); "
                                     f"expected each key once (YAML would silently keep the last)")
            seen[key] = line
        return super().construct_mapping(node, deep=deep)


_StrictLoader.add_constructor("tag:yaml.org,2002:int", _StrictLoader.construct_yaml_int)
_StrictLoader.add_implicit_resolver("tag:yaml.org,2002:float", EXP_FLOAT, list("-+0123456789"))


def decode_yaml_bytes(raw: bytes, path: str | Path) -> str:
    """UTF-8 text of a YAML file, or a YamlError naming the encoding or the bad line."""
    for bom, name in _BOMS:
        if raw.startswith(bom):
            raise YamlError(f"{path}: the file is {name} text; expected UTF-8 (save it as "
                            f"'UTF-8' in the editor; Notepad's 'Unicode' is UTF-16)")
    if b"\x00" in raw:
        line = raw[:raw.index(b"\x00")].count(b"\n") + 1
        hint = (" (it looks like UTF-16 without a byte-order mark)"
                if raw[1::2].count(0) > len(raw) // 4 or raw[0::2].count(0) > len(raw) // 4 else
                " (a binary file, not text)")
        raise YamlError(f"{path}: line {line}: NUL bytes{hint}; expected a UTF-8 text file")
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = raw[:exc.start].count(b"\n") + 1
        raise YamlError(f"{path}: line {line}: byte {raw[exc.start:exc.start + 1]!r} is not "
                        f"UTF-8; expected a UTF-8 text file (re-save it as UTF-8)") from None


def non_finite_fields(obj: Any, where: tuple = ()) -> list[tuple[str, float]]:
    """Dotted paths and values of every NaN or infinite float in a nested mapping/list."""
    out: list[tuple[str, float]] = []
    if isinstance(obj, float) and not math.isfinite(obj):
        out.append((".".join(map(str, where)) or "(top level)", obj))
    elif isinstance(obj, dict):
        for k, v in obj.items():
            out += non_finite_fields(v, where + (k,))
    elif isinstance(obj, list):
        for i, v in enumerate(obj):
            out += non_finite_fields(v, where + (i,))
    return out


def load_yaml_numbers(text: str, path: str | Path) -> Any:
    """Parse YAML ``text`` (of the file ``path``) with this module's number rules and
    duplicate-key refusal only (for config files, which may be larger and use anchors).
    Refusals are :class:`YamlError`; other YAML errors propagate as ``yaml.YAMLError``."""
    loader = _StrictLoader(text)
    try:
        return loader.get_single_data()
    except _Refused as exc:
        raise YamlError(f"{path}: line {exc.line}: {exc.what}") from None
    finally:
        loader.dispose()


def load_yaml_strict(path: str | Path, *, max_bytes: int = MAX_BYTES) -> Any:
    """Parse a small YAML file under the rules of the module docstring; return the object."""
    path = Path(path)
    with open(path, "rb") as fh:
        raw = fh.read(max_bytes + 1)
    if len(raw) > max_bytes:
        raise YamlError(f"{path}: larger than {max_bytes // 1024} KiB; expected a small text "
                        f"manifest (is this the right file?)")
    text = decode_yaml_bytes(raw, path)
    try:
        _check_events(text)
        data = load_yaml_numbers(text, path)
    except _Refused as exc:
        raise YamlError(f"{path}: line {exc.line}: {exc.what}") from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None) or getattr(exc, "context_mark", None)
        where = f"line {mark.line + 1}: " if mark is not None else ""
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise YamlError(f"{path}: {where}not valid YAML ({problem}); expected 'key: value' "
                        f"lines as in the manifest example of docs/raw-data.md") from None
    except RecursionError:
        raise YamlError(f"{path}: nesting too deep; expected a flat manifest") from None
    bad = non_finite_fields(data)
    if bad:
        raise YamlError("\n".join(f"{path}: field {f}: found {v}; expected a finite number"
                                  for f, v in bad))
    return data
