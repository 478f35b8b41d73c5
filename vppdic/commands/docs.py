"""``vppdic docs``: the documentation pages the package ships, so that an installed wheel can
show the ``docs/NAME.md`` an error message or an option's help cites."""
from __future__ import annotations

import sys

from vppdic.resources import doc_path, doc_topics, docs_dir


def _title(path) -> str:
    """The page's first Markdown heading, without the hashes ('' if it has none)."""
    with open(path, encoding="utf-8") as f:
        for line in f:
            if line.startswith("#"):
                return line.lstrip("#").strip()
    return ""


def _run(args) -> int:
    if args.topic is None:
        topics, folder = doc_topics(), docs_dir()
        width = max(map(len, topics), default=0)
        for name in topics:
            print(f"{name:<{width}}  {_title(folder / f'{name}.md')}")
        return 0
    path = doc_path(args.topic)
    if args.path:
        print(path)
        return 0
    sys.stdout.write(path.read_text(encoding="utf-8"))
    return 0


def register(sub) -> None:
    p = sub.add_parser("docs", help="list the documentation pages, or print one (the docs/NAME.md "
                                    "that messages cite)")
    p.add_argument("topic", nargs="?", default=None,
                   help="page to print: raw-data, docs/raw-data.md or raw-data.md (none: list "
                        "the pages with their titles)")
    p.add_argument("--path", action="store_true", help="print the page's file path instead")
    p.set_defaults(func=_run)
