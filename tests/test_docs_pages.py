"""The documentation pages ship with the package (``vppdic docs``), and every page that the code,
the workflow or the README cites exists."""
from __future__ import annotations

import re
from pathlib import Path

import pytest

from vppdic.cli import main
from vppdic.resources import doc_path, doc_topics

REPO = Path(__file__).resolve().parents[1]
#: a citation of a page: docs/NAME.md
CITATION = re.compile(r"docs/([a-z0-9_-]+)\.md")


def _repo_pages() -> list[str]:
    return sorted(p.stem for p in (REPO / "docs").glob("*.md"))


def test_the_package_ships_every_page_of_the_docs_folder():
    assert _repo_pages(), "no docs/*.md found beside the tests"
    assert doc_topics() == _repo_pages()
    for name in doc_topics():
        assert doc_path(name).read_bytes() == (REPO / "docs" / f"{name}.md").read_bytes()


def test_listing_names_each_page_with_its_title(capsys):
    assert main(["docs"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert [line.split()[0] for line in lines] == _repo_pages()
    raw = next(line for line in lines if line.split()[0] == "raw-data")
    title = (REPO / "docs" / "raw-data.md").read_text(encoding="utf-8").splitlines()[0]
    assert raw.split(None, 1)[1] == title.lstrip("#").strip()


@pytest.mark.parametrize("spelling", ["raw-data-validation", "raw-data-validation.md",
                                      "docs/raw-data-validation.md"])
def test_a_page_prints_as_it_is_written_under_each_spelling_of_its_name(spelling, capsys):
    assert main(["docs", spelling]) == 0
    assert capsys.readouterr().out == (REPO / "docs" / "raw-data-validation.md").read_text(
        encoding="utf-8")


def test_path_option_prints_the_shipped_file(capsys):
    assert main(["docs", "jcp", "--path"]) == 0
    path = Path(capsys.readouterr().out.strip())
    assert path.name == "jcp.md"
    assert path.read_bytes() == (REPO / "docs" / "jcp.md").read_bytes()


def test_an_unknown_page_is_refused_with_the_list_of_pages(capsys):
    assert main(["docs", "raw_data"]) == 2
    err = capsys.readouterr().err
    assert "documentation page 'raw_data'" in err
    assert "raw-data, raw-data-validation" in err


def _citations() -> dict[str, set[str]]:
    """Page name -> the files (relative to the repository) that cite docs/<name>.md."""
    sources = REPO / "vppdic"
    files = [p for p in list(sources.rglob("*.py")) + list(sources.rglob("*.yaml"))
             if p.relative_to(sources).parts[0] != "docs"]  # vppdic/docs is the docs/ folder
    files += [REPO / "README.md", REPO / "Snakefile"] + list((REPO / "workflow").rglob("*"))
    files += list((REPO / "docs").glob("*.md"))
    found: dict[str, set[str]] = {}
    for path in files:
        if not path.is_file():
            continue
        for name in CITATION.findall(path.read_text(encoding="utf-8", errors="replace")):
            found.setdefault(name, set()).add(str(path.relative_to(REPO)))
    return found


def test_every_cited_page_exists():
    cited = _citations()
    assert "raw-data" in cited and "design" in cited  # the scan reads the sources
    missing = {name: sorted(where) for name, where in cited.items() if name not in doc_topics()}
    assert not missing, f"pages cited but not in docs/: {missing}"
