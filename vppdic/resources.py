"""Files the package ships: parameter cards, JSON schemas, scenes (read at run time) and the
documentation pages that error messages and option help cite (``docs/NAME.md``).

They live inside the package (``vppdic/cards``, ``vppdic/schemas``, ``vppdic/scenes``;
``vppdic/docs`` is a link to the repository's ``docs/`` folder, whose pages the wheel holds as
files) and are found through :mod:`importlib.resources`, so an installed wheel needs no
repository checkout.
Every function returns a file-system path; callers that want other cards or scenes pass their
own folder instead (``cards_dir=``, ``campaign.scenes_dir``).
"""
from __future__ import annotations

from importlib import resources
from pathlib import Path

#: Names of the shipped parameter cards (``<name>.yaml`` in :func:`cards_dir`).
CARD_NAMES = ("vppb", "jcp", "beams")
#: Names of the shipped JSON schemas (``<name>.schema.yaml`` in :func:`schemas_dir`).
SCHEMA_NAMES = ("config", "manifest", "scene")


def _package_dir(name: str, pattern: str = "*.yaml") -> Path:
    path = Path(str(resources.files("vppdic") / name))
    if not path.is_dir():
        raise FileNotFoundError(f"package data folder {path} is missing: reinstall vppdic "
                                f"(the wheel ships vppdic/{name}/{pattern})")
    return path


def cards_dir() -> Path:
    """Folder of the shipped model parameter cards (vppb.yaml, jcp.yaml, beams.yaml)."""
    return _package_dir("cards")


def card_path(name: str) -> Path:
    """Path of the shipped card ``name`` (one of :data:`CARD_NAMES`)."""
    if name not in CARD_NAMES:
        raise ValueError(f"card {name!r}: expected one of {', '.join(CARD_NAMES)}")
    return cards_dir() / f"{name}.yaml"


def schemas_dir() -> Path:
    """Folder of the JSON schemas (YAML syntax) of the config, manifests and scenes."""
    return _package_dir("schemas")


def schema_path(name: str) -> Path:
    """Path of the schema ``name`` (one of :data:`SCHEMA_NAMES`)."""
    if name not in SCHEMA_NAMES:
        raise ValueError(f"schema {name!r}: expected one of {', '.join(SCHEMA_NAMES)}")
    return schemas_dir() / f"{name}.schema.yaml"


def scenes_dir() -> Path:
    """Folder of the shipped synthetic scenes (demo, full scale, validation)."""
    return _package_dir("scenes")


def scene_path(name: str, scenes: str | Path | None = None) -> Path:
    """Path of scene ``name`` (file stem) in ``scenes`` (default: the shipped scenes)."""
    return Path(scenes or scenes_dir()) / f"{name}.yaml"


def docs_dir() -> Path:
    """Folder of the documentation pages (``<topic>.md``), the ``docs/`` of the repository."""
    return _package_dir("docs", "*.md")


def doc_topics() -> list[str]:
    """Names of the shipped documentation pages (file stems, sorted)."""
    return sorted(p.stem for p in docs_dir().glob("*.md"))


def doc_path(topic: str) -> Path:
    """Path of the documentation page ``topic``; ``docs/raw-data.md``, ``raw-data.md`` and
    ``raw-data`` all name the same page. ValueError lists the pages if there is none."""
    name = Path(str(topic)).name
    name = name[:-3] if name.endswith(".md") else name
    topics = doc_topics()
    if name not in topics:
        raise ValueError(f"documentation page {topic!r}: expected one of {', '.join(topics)}")
    return docs_dir() / f"{name}.md"
