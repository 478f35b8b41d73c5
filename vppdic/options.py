"""Typed, frozen option sets: the one place where an option's default, unit and range live.

Each numeric core keeps its options next to it (``vppdic.dic.options``,
``vppdic.strain.options``, ``vppdic.mechanics.options``, ``vppdic.models.options``,
``vppdic.report.options``, ``vppdic.io.options``) as a frozen dataclass derived from
:class:`Options`, whose fields are declared with :func:`option`: default, unit, allowed range
and a one-line description. From that single declaration come

* the checks of :meth:`Options.from_mapping` and of construction (unknown keys, wrong types,
  out-of-range values raise ``ValueError`` naming ``section.key``, what was found and what is
  allowed);
* the workflow's JSON schema (:func:`section_schema`; ``vppdic/schemas/config.schema.yaml``
  is written from it and a test keeps the two equal);
* the defaults of the core functions' keyword arguments, which refer to the class attributes
  (e.g. ``window: int = StrainOptions.window_points``).

:mod:`vppdic.config` gathers the option sets into the workflow config sections.
"""
from __future__ import annotations

import dataclasses
import json
import math
import types
import typing
from enum import StrEnum
from typing import Any, ClassVar, Mapping, Self

from vppdic.io.yamlsafe import EXP_FLOAT

#: Unit strings used in option metadata; "1" is dimensionless, "" is a name or switch.
NO_UNIT = ""


def option(default: Any, *, unit: str, doc: str, minimum: float | None = None,
           maximum: float | None = None, exclusive_minimum: float | None = None,
           exclusive_maximum: float | None = None, odd: bool = False,
           runtime: bool = False) -> Any:
    """Declare one option field: its default, unit, description and allowed range.

    Parameters
    ----------
    default
        The default value (immutable: numbers, strings, enums, booleans, tuples).
    unit : str
        Unit of the value (``"px"``, ``"mm"``, ``"1"`` for dimensionless, ``""`` for none).
    doc : str
        One-line description, shown in the schema and in error messages.
    minimum, maximum, exclusive_minimum, exclusive_maximum : float, optional
        Inclusive and exclusive bounds of a number.
    odd : bool
        The value must be an odd integer.
    runtime : bool
        The option changes how a result is computed (speed, job layout), never the result:
        it is left out of :meth:`Options.hashed_dict`, so changing it re-runs nothing.

    Returns
    -------
    dataclasses.Field
        A field for a frozen dataclass derived from :class:`Options`.
    """
    meta = {"unit": unit, "doc": doc, "minimum": minimum, "maximum": maximum,
            "exclusive_minimum": exclusive_minimum, "exclusive_maximum": exclusive_maximum,
            "odd": odd, "runtime": runtime}
    return dataclasses.field(default=default, metadata=meta)


def _describe_type(tp: Any) -> str:
    if isinstance(tp, type) and issubclass(tp, StrEnum):
        return "one of " + ", ".join(repr(m.value) for m in tp)
    return getattr(tp, "__name__", str(tp))


def _coerce(where: str, value: Any, tp: Any) -> Any:
    """Convert ``value`` to the annotated type ``tp`` or raise a ValueError naming ``where``."""
    origin = typing.get_origin(tp)
    if origin in (typing.Union, types.UnionType):
        args = [a for a in typing.get_args(tp) if a is not type(None)]
        if value is None:
            return None
        return _coerce(where, value, args[0])
    if origin is tuple:
        (inner, *_rest) = typing.get_args(tp)
        if not isinstance(value, (list, tuple)):
            raise ValueError(f"config {where}: expected a list, got {value!r}")
        return tuple(_coerce(where, v, inner) for v in value)
    if isinstance(tp, type) and issubclass(tp, StrEnum):
        try:
            return tp(value)
        except ValueError:
            raise ValueError(
                f"config {where}: {value!r} is not allowed; expected {_describe_type(tp)}"
            ) from None
    if tp is bool:
        if not isinstance(value, bool):
            raise ValueError(f"config {where}: expected true or false, got {value!r}")
        return value
    if tp is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ValueError(f"config {where}: expected an integer, got {value!r}")
        return value
    if tp is float:
        if isinstance(value, str) and EXP_FLOAT.match(value.strip()):
            return float(value)  # YAML 1.1 (Snakemake's config) leaves '1e-4' as text
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ValueError(f"config {where}: expected a number, got {value!r}")
        return float(value)
    if tp is str:
        if not isinstance(value, str):
            raise ValueError(f"config {where}: expected a string, got {value!r}")
        return value
    return value


def _range_text(meta: Mapping[str, Any]) -> str:
    parts = []
    if meta.get("minimum") is not None:
        parts.append(f">= {meta['minimum']}")
    if meta.get("exclusive_minimum") is not None:
        parts.append(f"> {meta['exclusive_minimum']}")
    if meta.get("maximum") is not None:
        parts.append(f"<= {meta['maximum']}")
    if meta.get("exclusive_maximum") is not None:
        parts.append(f"< {meta['exclusive_maximum']}")
    if meta.get("odd"):
        parts.append("odd")
    return " and ".join(parts)


def _in_range(value: Any, meta: Mapping[str, Any]) -> bool:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return True
    if isinstance(value, float) and not math.isfinite(value):
        return False
    lo, hi = meta.get("minimum"), meta.get("maximum")
    xlo, xhi = meta.get("exclusive_minimum"), meta.get("exclusive_maximum")
    return ((lo is None or value >= lo) and (hi is None or value <= hi)
            and (xlo is None or value > xlo) and (xhi is None or value < xhi)
            and (not meta.get("odd") or value % 2 == 1))


@dataclasses.dataclass(frozen=True)
class Options:
    """Base of every option set: strict construction from a mapping, range checks from the
    field declarations, a JSON round trip. ``SECTION`` names the workflow config section."""

    SECTION: ClassVar[str] = ""

    @classmethod
    def from_mapping(cls, mapping: Mapping[str, Any] | None) -> Self:
        """Build from a (YAML) mapping; missing keys take their defaults.

        Parameters
        ----------
        mapping : mapping or None
            Option name -> value, as read from the workflow config.

        Returns
        -------
        Options
            The validated, frozen option set.

        Raises
        ------
        ValueError
            For unknown keys (the known ones are listed), wrong types and values outside the
            declared range or the physical checks of :meth:`check`.
        """
        mapping = dict(mapping or {})
        hints = typing.get_type_hints(cls)
        names = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(mapping) - names)
        if unknown:
            raise ValueError(
                f"config {cls.SECTION}: unknown key(s) {', '.join(unknown)}; "
                f"known keys are: {', '.join(sorted(names))}"
            )
        kwargs = {k: _coerce(f"{cls.SECTION}.{k}", v, hints[k]) for k, v in mapping.items()}
        return cls(**kwargs)

    def __post_init__(self) -> None:
        self.check()
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if f.metadata and not _in_range(value, f.metadata):
                unit = f.metadata.get("unit") or ""
                raise ValueError(f"config {self.SECTION}.{f.name} = {value!r}: use a value "
                                 f"{_range_text(f.metadata)}{' ' + unit if unit not in ('', '1') else ''} "
                                 f"({f.metadata.get('doc', '')})")

    def check(self) -> None:
        """Checks that involve several fields; subclasses raise ValueError naming the key."""

    def _require(self, ok: bool, key: str, message: str) -> None:
        if not ok:
            raise ValueError(f"config {self.SECTION}.{key} = {getattr(self, key)!r}: {message}")

    def to_dict(self) -> dict[str, Any]:
        """Plain JSON-able dict (enums as their values, tuples as lists)."""
        return json.loads(json.dumps(dataclasses.asdict(self), default=str))

    def hashed_dict(self) -> dict[str, Any]:
        """:meth:`to_dict` without the ``runtime`` options: the parameters a result depends on."""
        runtime = {f.name for f in dataclasses.fields(self) if f.metadata.get("runtime")}
        return {k: v for k, v in self.to_dict().items() if k not in runtime}


def _json_type(tp: Any) -> dict[str, Any]:
    origin = typing.get_origin(tp)
    if origin in (typing.Union, types.UnionType):
        (inner,) = [a for a in typing.get_args(tp) if a is not type(None)]
        return _json_type(inner)
    if origin is tuple:
        return {"type": "array", "items": _json_type(typing.get_args(tp)[0])}
    if isinstance(tp, type) and issubclass(tp, StrEnum):
        return {"type": "string", "enum": [m.value for m in tp]}
    return {bool: {"type": "boolean"}, int: {"type": "integer"}, float: {"type": "number"},
            str: {"type": "string"}}[tp]


def _json_default(value: Any) -> Any:
    if isinstance(value, StrEnum):
        return value.value
    if isinstance(value, tuple):
        return [_json_default(v) for v in value]
    return value


def field_schema(cls: type[Options], f: dataclasses.Field) -> dict[str, Any]:
    """JSON-schema property of one option field (type, enum, bounds, default, description)."""
    hints = typing.get_type_hints(cls)
    meta = f.metadata
    prop = _json_type(hints[f.name])
    for key, name in (("minimum", "minimum"), ("maximum", "maximum"),
                      ("exclusive_minimum", "exclusiveMinimum"),
                      ("exclusive_maximum", "exclusiveMaximum")):
        if meta.get(key) is not None:
            prop[name] = meta[key]
    prop["default"] = _json_default(f.default)
    unit = meta.get("unit", "")
    prop["description"] = f"{meta.get('doc', '')} [{unit}]" if unit else f"{meta.get('doc', '')} (no unit)"
    if meta.get("odd"):
        prop["description"] += "; odd"
    return prop


def section_schema(cls: type[Options]) -> dict[str, Any]:
    """JSON-schema object of one option set (every field, no other key allowed)."""
    doc = (cls.__doc__ or "").strip().split("\n")[0]
    return {"type": "object", "description": doc, "additionalProperties": False,
            "properties": {f.name: field_schema(cls, f) for f in dataclasses.fields(cls)}}
