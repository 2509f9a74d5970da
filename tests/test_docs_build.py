"""The reference pages build with `mkdocs build --strict`, and what they name exists.

CI runs the suite through scripts/test.sh, so this test is what makes the docs strict in CI: a broken
link or anchor, or a page missing from mkdocs.yml's nav, fails it. The strict build is also shown to
refuse each of those defects (on a copy), so the check cannot pass by being lax. The pages and the
README name code by path (`tests/test_fleet.py`, `auv_bringup/fleet.py`, `schemas/...`): each such
path must exist, and the generated field tables of docs/file-formats.md must be current.
"""

from __future__ import annotations

import importlib.util
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

pytestmark = pytest.mark.unit

REPO = Path(__file__).resolve().parents[1]
DOCS = REPO / "docs"
SRC = REPO / "ros_ws" / "src"
BUILD_TIMEOUT = 300.0  # s, a busy machine


def _build(config: Path, site: Path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "-f", str(config), "-d", str(site)],
                          capture_output=True, text=True, timeout=BUILD_TIMEOUT, cwd=config.parent)


def _copy(tmp_path: Path) -> Path:
    """A copy of mkdocs.yml and docs/ to break; the path of its mkdocs.yml."""
    shutil.copy(REPO / "mkdocs.yml", tmp_path / "mkdocs.yml")
    shutil.copytree(DOCS, tmp_path / "docs")
    return tmp_path / "mkdocs.yml"


def test_docs_build_strict(tmp_path):
    proc = _build(REPO / "mkdocs.yml", tmp_path / "site")
    assert proc.returncode == 0, proc.stdout + proc.stderr
    for page in DOCS.glob("*.md"):
        assert (tmp_path / "site" / f"{page.stem}.html").is_file(), f"{page.name} was not built"


@pytest.mark.parametrize("defect", ["broken link", "broken anchor", "page not in nav"])
def test_strict_build_refuses(defect, tmp_path):
    config = _copy(tmp_path)
    index = tmp_path / "docs" / "index.md"
    if defect == "broken link":
        index.write_text(index.read_text() + "\nSee [nowhere](no-such-page.md).\n")
    elif defect == "broken anchor":
        index.write_text(index.read_text() + "\nSee [the estimator](estimator.md#no-such-section).\n")
    else:
        (tmp_path / "docs" / "orphan.md").write_text("# An orphan page\n")
    proc = _build(config, tmp_path / "site")
    assert proc.returncode != 0, f"mkdocs --strict accepted a {defect}:\n{proc.stdout}{proc.stderr}"


def test_nav_lists_every_page_once():
    nav = re.findall(r":\s*([\w-]+\.md)\s*$", (REPO / "mkdocs.yml").read_text(), re.M)
    assert sorted(nav) == sorted(p.name for p in DOCS.glob("*.md")), "mkdocs.yml nav and docs/*.md differ"
    assert len(set(nav)) == len(nav)


def _texts() -> dict[str, str]:
    pages = {f"docs/{p.name}": p.read_text() for p in sorted(DOCS.glob("*.md"))}
    return {"README.md": (REPO / "README.md").read_text(), **pages}


REPO_PATH = re.compile(r"`((?:ros_ws|tests|scripts|schemas|docs)/[\w./-]*[\w])`")
PACKAGE_PATH = re.compile(r"`(auv_[a-z]+/[\w/]*\w\.(?:py|json|yaml))`")  # auv_bringup/fleet.py, inside a package


def test_paths_the_pages_name_exist():
    missing = []
    for where, text in _texts().items():
        for path in REPO_PATH.findall(text):
            if "<" not in path and not (REPO / path).exists():
                missing.append(f"{where}: {path}")
        for path in PACKAGE_PATH.findall(text):
            package = path.split("/")[0]
            if not ((SRC / package / path).exists() or (SRC / package / path.split("/", 1)[1]).exists()):
                missing.append(f"{where}: {path}")
    assert not missing, "paths named in the docs that do not exist:\n" + "\n".join(missing)


def test_readme_links_to_docs_resolve():
    links = re.findall(r"\]\((docs/[\w-]+\.md)(?:#[\w-]+)?\)", (REPO / "README.md").read_text())
    assert links, "the README links no docs/ page"
    assert [link for link in links if not (REPO / link).is_file()] == []


def test_schema_tables_are_current():
    spec = importlib.util.spec_from_file_location("docs_schema_tables", REPO / "scripts" / "docs_schema_tables.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    text = module.PAGE.read_text()
    names = module.names_in(text)
    assert sorted(names) == sorted(p.name.removesuffix(".schema.json") for p in (REPO / "schemas").glob("*.json"))
    assert module.updated(text) == text, "docs/file-formats.md is stale: run scripts/docs_schema_tables.py"
