"""The test manifest (``manifest.yaml``): JSON-schema validation, then physical checks.

Schema: ``vppdic/schemas/manifest.schema.yaml`` (every key described with its unit, unknown
keys rejected). Errors raise :class:`ManifestError` (a ValueError) as
``<file>: field <dotted.path>: found <value>; expected <what>``.
"""
from __future__ import annotations

import copy
import functools
import json
import os
from pathlib import Path
from typing import Any, Mapping

import jsonschema
import yaml

from vppdic.io.paths import PathError, check_pattern, confined, inside, inside_all
from vppdic.io.yamlsafe import YamlError, load_yaml_strict, non_finite_fields
from vppdic.resources import schema_path
from vppdic.units import ATMOSPHERE_KPA

SCHEMA_PATH = schema_path("manifest")
MANIFEST_NAME = "manifest.yaml"


class ManifestError(ValueError):
    """A manifest is missing, malformed or physically impossible."""


@functools.lru_cache(maxsize=1)
def manifest_schema() -> dict[str, Any]:
    """The manifest JSON schema (loaded once)."""
    if not SCHEMA_PATH.is_file():
        raise FileNotFoundError(f"manifest schema not found at {SCHEMA_PATH}; reinstall vppdic "
                                f"(the package ships vppdic/schemas/manifest.schema.yaml)")
    with open(SCHEMA_PATH, encoding="utf-8") as fh:
        return yaml.safe_load(fh)


def _dotted(path) -> str:
    return ".".join(str(p) for p in path) or "(top level)"


def _found(value: Any) -> str:
    text = json.dumps(value, default=str)
    return (text[:70] + "...") if len(text) > 70 else text


def _schema_message(err: jsonschema.ValidationError) -> str:
    where = list(err.absolute_path)
    v = err.validator
    if v == "required":
        missing = err.message.split("'")[1] if "'" in err.message else err.message
        return f"field {_dotted(where + [missing])}: missing; expected it to be given " \
               f"({err.schema.get('properties', {}).get(missing, {}).get('description', 'required key')})"
    if v == "additionalProperties":
        allowed = sorted(err.schema.get("properties", {}))
        extra = sorted(set(err.instance) - set(allowed))
        return (f"field {_dotted(where + [extra[0]])}: unknown key; expected one of "
                f"{', '.join(allowed)}")
    if v == "oneOf" and where and where[-1] == "camera":
        keys = sorted(k for k in ("frame_rate_Hz", "first_frame_time_s", "timestamps_file")
                      if k in err.instance)
        return (f"field camera: found timing keys {keys or 'none'}; expected either "
                f"frame_rate_Hz + first_frame_time_s, or timestamps_file (not both), or for "
                f"DaVis frames with stored times first_frame_time_s alone")
    if v == "oneOf" and where and where[-1] in ("images", "davis_vectors"):
        keys = sorted(k for k in ("folder", "pattern", "set") if k in err.instance)
        need = "folder + pattern" if where[-1] == "images" else "folder (+ pattern)"
        return (f"field {where[-1]}: found {keys or 'none'}; expected either {need}, or set "
                f"(a DaVis set), not both")
    if v == "type":
        want = {"object": "a mapping (its keys indented on the lines below, as in the manifest "
                          "example of docs/raw-data.md)", "array": "a list"}.get(err.validator_value,
                                                                      err.validator_value)
        return (f"field {_dotted(where)}: found {_found(err.instance)} "
                f"({type(err.instance).__name__}); expected {want}")
    if v == "enum":
        return (f"field {_dotted(where)}: found {_found(err.instance)}; expected one of "
                f"{', '.join(map(str, err.validator_value))}")
    if v == "pattern":
        return (f"field {_dotted(where)}: found {_found(err.instance)}; expected only letters, "
                f"digits, '_', '.' or '-'")
    if v in ("minLength", "minItems"):
        return f"field {_dotted(where)}: found {_found(err.instance)}; expected a non-empty value"
    if v in ("minimum", "exclusiveMinimum"):
        return f"field {_dotted(where)}: found {_found(err.instance)}; expected > {err.validator_value}"
    return f"field {_dotted(where)}: found {_found(err.instance)}; expected: {err.message}"


def _physical_checks(m: dict[str, Any]) -> list[str]:
    """Cross-field and physical-sense checks that JSON schema cannot express."""
    out: list[str] = []

    def need(ok: bool, field: str, found: Any, expected: str) -> None:
        if not ok:
            out.append(f"field {field}: found {_found(found)}; expected {expected}")

    g = m["geometry"]
    for key in ("length_mm", "width_mm", "height_mm", "support_span_mm", "load_span_mm"):
        need(g[key] > 0, f"geometry.{key}", g[key], "a positive length in mm")
    if g["support_span_mm"] > 0 and g["load_span_mm"] > 0:
        need(g["load_span_mm"] < g["support_span_mm"], "geometry.load_span_mm", g["load_span_mm"],
             f"less than geometry.support_span_mm = {g['support_span_mm']} (four-point bending "
             f"has its load points inside the supports)")
        need(g["support_span_mm"] <= g["length_mm"], "geometry.support_span_mm",
             g["support_span_mm"], f"at most geometry.length_mm = {g['length_mm']} (the beam "
             f"must rest on both supports)")
    v = m["vacuum_kPa"]
    need(0 <= v <= ATMOSPHERE_KPA, "vacuum_kPa", v,
         f"a gauge vacuum between 0 and {ATMOSPHERE_KPA} kPa (below ambient)")
    skin = m["specimen"]["skin_thickness_mm"]
    need(skin < g["height_mm"] / 2, "specimen.skin_thickness_mm", skin,
         f"less than half of geometry.height_mm = {g['height_mm']}")
    cam = m["camera"]
    if "pixel_size_mm" in cam:
        need(cam["pixel_size_mm"] > 0, "camera.pixel_size_mm", cam["pixel_size_mm"],
             "a positive size in mm per pixel")
    if "frame_rate_Hz" in cam:
        need(cam["frame_rate_Hz"] > 0, "camera.frame_rate_Hz", cam["frame_rate_Hz"],
             "a positive frame rate in Hz")
    need(m["images"]["count"] >= 1, "images.count", m["images"]["count"], "at least 1 frame")
    need(not m["images"].get("allow_gaps") or "timestamps_file" in cam, "images.allow_gaps",
         m["images"].get("allow_gaps"), "camera.timestamps_file to be given as well (with gaps in "
         "the frame numbering, only per-frame timestamps say when each frame was taken)")
    r = m["roi"]
    for ax in ("x", "y"):
        lo, hi = r[f"{ax}_min_px"], r[f"{ax}_max_px"]
        need(lo >= 0, f"roi.{ax}_min_px", lo, "a pixel index >= 0")
        need(hi > lo, f"roi.{ax}_max_px", hi, f"greater than roi.{ax}_min_px = {lo}")
    vg = m.get("video_gauge")
    if vg:
        for i, line in enumerate(vg["lines"]):
            need(abs(line["y_mm"]) <= g["height_mm"] / 2, f"video_gauge.lines.{i}.y_mm",
                 line["y_mm"], f"within +-{g['height_mm'] / 2} mm (half the beam height)")
            need(line["x_to_mm"] > line["x_from_mm"], f"video_gauge.lines.{i}.x_to_mm",
                 line["x_to_mm"], f"greater than x_from_mm = {line['x_from_mm']}")
    return out


def validate_manifest(mapping: Any, *, source: str | Path = MANIFEST_NAME) -> dict[str, Any]:
    """Validate a manifest mapping (schema, then physics); return it unchanged.

    Raises ManifestError listing every problem found, one per line, each prefixed by ``source``.
    """
    if not isinstance(mapping, dict):
        raise ManifestError(f"{source}: found {type(mapping).__name__}; expected a YAML mapping "
                            f"of keys (test_id, specimen, geometry, ...)")
    validator = jsonschema.Draft202012Validator(manifest_schema())
    errors = sorted(validator.iter_errors(mapping), key=lambda e: (list(e.absolute_path), e.validator))
    msgs = [_schema_message(e) for e in errors]
    msgs += [f"field {f}: found {v}; expected a finite number" for f, v in non_finite_fields(mapping)]
    if not msgs:
        msgs = _physical_checks(mapping)
    if msgs:
        raise ManifestError("\n".join(f"{source}: {m}" for m in dict.fromkeys(msgs)))
    return mapping


#: manifest fields that name a file or folder inside the test folder
PATH_FIELDS = (("load_log", "file"), ("pressure_log", "file"), ("video_gauge", "file"),
               ("camera", "timestamps_file"), ("images", "folder"), ("images", "set"),
               ("davis_vectors", "set"), ("davis_vectors", "folder"))


def check_paths(manifest: dict[str, Any], test_dir: str | Path, *, source: str | Path) -> None:
    """Every path field must stay inside ``test_dir`` after symlinks (:mod:`vppdic.io.paths`);
    ``images.pattern`` must be a plain file-name pattern. Raises ManifestError naming the field."""
    problems = []
    for section, key in PATH_FIELDS:
        sec = manifest.get(section)
        if isinstance(sec, dict) and key in sec:
            try:
                confined(test_dir, sec[key], f"{section}.{key}", source=source)
            except PathError as exc:
                problems.append(str(exc))
    for section in ("images", "davis_vectors"):
        sec = manifest.get(section)
        if isinstance(sec, dict) and "pattern" in sec:
            try:
                check_pattern(sec["pattern"], f"{section}.pattern", source=source)
            except PathError as exc:
                problems.append(str(exc))
    if problems:
        raise ManifestError("\n".join(problems))


@functools.lru_cache(maxsize=4096)
def _parsed(key: tuple) -> Any:
    """Parse once per (file, size, mtime, ctime, inode): the workflow reads each manifest in
    several input functions while it builds the job graph."""
    return load_yaml_strict(key[0])


def read_manifest_mapping(path: str | Path) -> Any:
    """The parsed YAML of a manifest file (bounded, strict: :mod:`vppdic.io.yamlsafe`).

    Raises ManifestError on any problem (missing, unreadable, not UTF-8, YAML error, alias,
    duplicate key, non-finite number)."""
    path = Path(path)
    try:
        st = os.stat(path)
        key = (str(path), os.path.realpath(path), st.st_size, st.st_mtime_ns, st.st_ctime_ns, st.st_ino)
        return copy.deepcopy(_parsed(key))
    except YamlError as exc:
        raise ManifestError(str(exc)) from None
    except OSError as exc:
        raise ManifestError(f"{path}: cannot be read ({exc.strerror or exc}); expected a "
                            f"readable manifest.yaml") from None


def load_manifest(test_dir: str | Path, *, folder_name: str | None = None) -> dict[str, Any]:
    """Read and validate ``<test_dir>/manifest.yaml`` (schema, physics, path confinement).

    ``folder_name``: when given, ``test_id`` must equal it (the workflow keys every result
    by the folder name, so a differing id would put the test under another name).
    """
    path = Path(test_dir) / MANIFEST_NAME
    if not path.is_file():
        raise ManifestError(f"{path}: missing; expected a manifest.yaml in the test folder "
                            f"(see docs/raw-data.md)")
    if not inside(Path(test_dir), path):  # checked before a byte of it is read or quoted
        raise ManifestError(f"{path}: a symbolic link leading outside the test folder "
                            f"{test_dir}; expected the test's own manifest inside the folder "
                            f"(copy it in)")
    mapping = validate_manifest(read_manifest_mapping(path), source=path)
    check_paths(mapping, test_dir, source=path)
    if folder_name is not None and mapping["test_id"] != folder_name:
        raise ManifestError(f"{path}: field test_id: found {mapping['test_id']!r}; expected the "
                            f"test folder's name {folder_name!r} (results are named after the "
                            f"folder: rename the folder or correct test_id)")
    return mapping


def check_roi_in_image(manifest: dict[str, Any], shape: tuple[int, int], *,
                       source: str | Path = MANIFEST_NAME) -> None:
    """ROI and specimen origin must lie inside a ``(rows, cols)`` image."""
    rows, cols = shape
    r, o = manifest["roi"], manifest["specimen_origin_px"]
    problems = []
    for key, limit in (("x_max_px", cols), ("y_max_px", rows)):
        if r[key] > limit - 1:
            problems.append(f"field roi.{key}: found {r[key]}; expected at most {limit - 1} "
                            f"(the images are {rows} rows x {cols} columns)")
    for key, limit in (("x_px", cols), ("y_px", rows)):
        if not 0 <= o[key] <= limit - 1:
            problems.append(f"field specimen_origin_px.{key}: found {o[key]}; expected within "
                            f"0..{limit - 1} (the images are {rows} rows x {cols} columns)")
    if problems:
        raise ManifestError("\n".join(f"{source}: {p}" for p in problems))


def _walk_files(test_dir: Path) -> list[Path]:
    """Non-hidden regular files under ``test_dir`` that resolve inside it (no symlinked dirs)."""
    out = []
    for dirpath, dirnames, filenames in os.walk(test_dir, followlinks=False):
        dirnames[:] = sorted(d for d in dirnames if not d.startswith("."))
        out += [Path(dirpath) / n for n in sorted(filenames) if not n.startswith(".")]
    return out


def declared_files(test_dir: str | Path) -> list[str]:
    """Existing raw files a test folder's ingest reads, for workflow dependencies.

    Uses the manifest's file names and image pattern when the manifest parses and its paths
    stay inside the folder; otherwise (a broken manifest must fail its own job, not the
    workflow's job graph) every non-hidden file of the folder. Never raises, never lists a
    file outside the folder. Only existing files are returned, so a missing one is reported
    by the ingest job itself.
    """
    from vppdic.io.images import natural_key

    test_dir = Path(test_dir)
    files: list[Path] = [test_dir / MANIFEST_NAME]
    try:
        m = read_manifest_mapping(files[0])
        check_paths(m, test_dir, source=files[0])
        named = [m["load_log"]["file"], m["pressure_log"]["file"]]
        named += [m[s][k] for s, k in (("camera", "timestamps_file"), ("video_gauge", "file"))
                  if isinstance(m.get(s), dict) and k in m[s]]
        files += [test_dir / str(n) for n in named]
        if "set" in m["images"]:
            files += _davis_set_declared(test_dir, str(m["images"]["set"]))
        else:
            img_dir = test_dir / str(m["images"]["folder"])
            files += sorted((p for p in img_dir.glob(str(m["images"]["pattern"]))
                             if not p.name.startswith(".")), key=lambda p: natural_key(p.name))
    except Exception:  # noqa: BLE001 - any damage: depend on the whole folder instead
        files += _walk_files(test_dir)
    try:
        files = [p for p in dict.fromkeys(files) if p.is_file()]
        return [str(p) for p, ok in zip(files, inside_all(test_dir, files)) if ok]
    except OSError:
        return []


def declared_video_gauge(test_dir: str | Path) -> list[str]:
    """The video-gauge export a manifest names, when it parses, stays inside the folder and
    exists; else ``[]``. Never raises (a broken manifest fails its own ingest job)."""
    test_dir = Path(test_dir)
    try:
        m = read_manifest_mapping(test_dir / MANIFEST_NAME)
        vg = m.get("video_gauge") if isinstance(m, dict) else None
        if not isinstance(vg, dict) or not isinstance(vg.get("file"), str):
            return []
        path = confined(test_dir, vg["file"], "video_gauge.file", source=test_dir / MANIFEST_NAME)
        return [str(path)] if path.is_file() else []
    except Exception:  # noqa: BLE001 - see docstring
        return []


def _davis_set_declared(test_dir: Path, name: str) -> list[Path]:
    """Files of a DaVis image set: its .set file and its frames."""
    from vppdic.io import davis

    folder = davis.set_folder(test_dir, name)
    return [folder.with_suffix(".set"), *davis.set_files(folder)]


def ingest_inputs_for(tests: Mapping[str, Any], wildcards: Any) -> list[str]:
    """Snakemake input function body of the ingest rule (bind ``tests`` with functools.partial).

    Synthetic tests depend on their synth outputs (manifest.yaml, load.csv, pressure.csv and
    the images/ directory), lab tests on :func:`declared_files` of their raw folder.
    """
    src = tests[wildcards.test]
    if src.synthetic:
        return [f"{src.folder}/{name}" for name in ("manifest.yaml", "load.csv", "pressure.csv", "images")]
    return declared_files(src.folder)
