"""Shared fixtures: a results cache of each test's own, and the report site, built once."""

from __future__ import annotations

import dataclasses
import re
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]

# The toy algorithm is a folder its page's test imports, which registers it; were
# --doctest-modules to import its modules as well, every test would see it.
collect_ignore = ["report/toy_algorithm"]
# The console scripts of the interpreter running pytest (normally .venv/bin).
BIN = Path(sys.executable).parent
HTML = ROOT / "_build" / "html"
# Everything the executed notebooks and the site are made from.
SOURCES = ("book", "notebooks", "report.yml", "_toc.yml", "_config.yml")
ANSI_ESCAPE = re.compile(r"\x1b\[[0-9;]*m")
BUILD_COMMAND = (
    str(BIN / "jupyter-book"),
    "build",
    str(ROOT),
    "--warningiserror",
    "--keep-going",
    "--all",
)


def _toc_files(node: dict) -> Iterator[str]:
    for key in ("parts", "chapters", "sections"):
        for child in node.get(key) or ():
            if "file" in child:
                yield child["file"]
            yield from _toc_files(child)


def toc_pages(root: Path = ROOT) -> list[str]:
    """Every document named in ``_toc.yml``, the root first, without suffix."""
    toc = yaml.safe_load((root / "_toc.yml").read_text(encoding="utf-8"))
    return [toc["root"], *_toc_files(toc)]


def _source_of(page: str, root: Path = ROOT) -> Path | None:
    for suffix in (".md", ".ipynb"):
        path = root / f"{page}{suffix}"
        if path.is_file():
            return path
    return None


def _newest_source_mtime(root: Path = ROOT) -> float:
    newest = 0.0
    for name in SOURCES:
        path = root / name
        files = [path] if path.is_file() else path.rglob("*") if path.is_dir() else []
        for f in files:
            if f.is_file() and "__pycache__" not in f.parts and ".ipynb_checkpoints" not in f.parts:
                newest = max(newest, f.stat().st_mtime)
    return newest


def site_is_fresh(root: Path = ROOT) -> bool:
    """Whether the executed notebooks and the site are newer than all their sources."""
    index = root / "_build" / "html" / "index.html"
    if not index.is_file():
        return False
    if any(_source_of(page, root) is None for page in toc_pages(root)):
        return False
    return index.stat().st_mtime > _newest_source_mtime(root)


@dataclasses.dataclass(frozen=True)
class BuiltSite:
    """The result of building the report.

    ``returncode`` and ``output`` are those of a full ``jupyter-book build``
    (every page re-read, so every warning is reported again).
    """

    root: Path
    html: Path
    command: tuple[str, ...]
    returncode: int
    output: str
    pages: tuple[str, ...]

    def html_file(self, page: str) -> Path:
        """The html file of a document named in the table of contents."""
        return self.html / f"{page}.html"


def _run(command: list[str] | tuple[str, ...]) -> subprocess.CompletedProcess[str]:
    """Run a command in the repository root; stdout and stderr together, colours removed."""
    result = subprocess.run(
        command,
        cwd=ROOT,
        stdin=subprocess.DEVNULL,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        check=False,
    )
    result.stdout = ANSI_ESCAPE.sub("", result.stdout)
    return result


@pytest.fixture(scope="session")
def built_site() -> BuiltSite:
    """Execute the notebooks if anything changed, then build the site from scratch.

    The notebooks are executed by ``rl687 report`` (papermill into
    ``book/_generated/``, then a build) only when ``_build/html/index.html`` is
    older than some file in :data:`SOURCES` or a page of the table of contents has
    no source yet. The site is then always rebuilt in full, so that the warnings
    of every page appear in the captured output.
    """
    if not site_is_fresh():
        report = _run([str(BIN / "rl687"), "report"])
        if report.returncode != 0:
            pytest.fail(
                f"`rl687 report` failed with exit code {report.returncode}:\n"
                f"{report.stdout[-20000:]}",
                pytrace=False,
            )
    build = _run(BUILD_COMMAND)
    return BuiltSite(
        root=ROOT,
        html=HTML,
        command=BUILD_COMMAND,
        returncode=build.returncode,
        output=build.stdout,
        pages=tuple(toc_pages()),
    )


@pytest.fixture
def cache_path(tmp_path, monkeypatch):
    """A results cache of the test's own (``RL687_CACHE_DIR``), empty at the start."""
    monkeypatch.setenv("RL687_CACHE_DIR", str(tmp_path / "cache"))
    return tmp_path / "cache"


def pytest_generate_tests(metafunc: pytest.Metafunc) -> None:
    """Parametrize ``toc_page`` over the documents of the table of contents."""
    if "toc_page" in metafunc.fixturenames:
        metafunc.parametrize("toc_page", toc_pages())
