"""Build the book from the executed notebooks: ``jupyter-book build``, warnings as errors.

Every builder (the html site here, the single page that `rl687.report.pdf` prints)
runs through `build_book`, and reads the one list of what is not a page, the
``exclude_patterns`` of ``_config.yml``: the kept failed and the running executions
(``book/_generated/.failed/``, ``.partial/``) among them, so that a failed
execution never stops a build.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path
from typing import Any

import yaml

from rl687.report.plan import FAILED_DIR, PARTIAL_DIR, Execution, canonical

#: Where a build of the site records what it read (`book_inputs`), beside the site.
INPUTS_RECORD = Path("_build") / ".rl687-book-inputs.json"

#: What the book reads: its table of contents and configuration, its pages and their
#: files, its static files, and the package, whose docstrings the API page renders.
_READ = (
    "_toc.yml",
    "_config.yml",
    "requirements.txt",
    "book/**/*",
    "_static/**/*",
    "rl687/**/*.py",
)

#: Files of ``book/`` that no page reads: the build's own record of its time.
_NOT_READ = ("report_timing.json",)


def built_overrides(executions: list[Execution], root: Path) -> dict[str, Any]:
    """The parameters the generated notebooks ran with that ``report.yml`` does not give.

    Read from each executed notebook's papermill record, so that it describes the
    notebooks the book is built from, whichever command executed them.
    """
    import nbformat

    found: dict[str, Any] = {}
    for e in executions:
        out = e.output(root)
        if not out.is_file():
            continue
        ran = nbformat.read(out, as_version=4).metadata.get("papermill", {}).get("parameters", {})
        for key, value in ran.items():
            if canonical(value) != canonical(e.parameters.get(key, _MISSING)):
                found[key] = value
    return found


_MISSING = object()


def banner(overrides: dict[str, Any]) -> str:
    """The announcement shown on every page of a book built with overrides (HTML)."""
    from html import escape

    shown = ", ".join(
        f"<code>{escape(k)}={escape(canonical(v))}</code>" for k, v in overrides.items()
    )
    return (
        f"Built with overrides of the study's parameters: {shown}. The numbers on these "
        "pages are not the report's own; <code>rl687 report</code> without <code>--set</code> "
        "rebuilds it."
    )


def book_inputs(root: Path, overrides: dict[str, Any] | None = None) -> dict:
    """What a build of the site reads: each file's size and modification time, and the banner.

    The files of `_READ`, but a running or failed execution's (``.partial``, ``.failed``)
    and `_NOT_READ`; a build with the same inputs as the last one builds the same site.
    """
    files = {}
    for pattern in _READ:
        for f in sorted(root.glob(pattern)):
            rel = f.relative_to(root)
            if not f.is_file() or {PARTIAL_DIR, FAILED_DIR} & set(rel.parts):
                continue
            if f.name in _NOT_READ or "__pycache__" in rel.parts:
                continue
            st = f.stat()
            files[rel.as_posix()] = [st.st_size, st.st_mtime_ns]
    return {"overrides": canonical(overrides or {}), "files": files}


def site_is_current(root: Path, overrides: dict[str, Any] | None = None) -> bool:
    """Whether the site was built from exactly the inputs the book has now (`book_inputs`)."""
    record = root / INPUTS_RECORD
    if not (root / "_build" / "html" / "index.html").is_file() or not record.is_file():
        return False
    try:
        return json.loads(record.read_text(encoding="utf-8")) == book_inputs(root, overrides)
    except (OSError, ValueError):
        return False


def record_inputs(root: Path, overrides: dict[str, Any] | None = None) -> None:
    """Record what the site just built read, so that a build with nothing new is skipped."""
    path = root / INPUTS_RECORD
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(book_inputs(root, overrides)), encoding="utf-8")


def build_command(root: Path, builder: str = "html") -> list[str]:
    """The command that builds the book at ``root`` with ``builder``, warnings as errors."""
    jupyter_book = Path(sys.executable).parent / "jupyter-book"
    command = [str(jupyter_book), "build", str(root), "--warningiserror", "--keep-going"]
    return command if builder == "html" else [*command, "--builder", builder]


def build_book(root: Path, overrides: dict[str, Any] | None = None, builder: str = "html") -> int:
    """Run ``jupyter-book build`` on ``root``, warnings as errors; return its exit status.

    With ``overrides`` every page carries a `banner` that lists them (the theme's
    announcement bar), from a copy of ``_config.yml`` that adds it. ``builder`` is
    Jupyter Book's (``html``, ``singlehtml``).
    """
    command = build_command(root, builder)
    config = root / "_build" / "_config.overrides.yml"
    if overrides:
        data = yaml.safe_load((root / "_config.yml").read_text(encoding="utf-8"))
        data.setdefault("html", {})["announcement"] = banner(overrides)
        config.parent.mkdir(parents=True, exist_ok=True)
        config.write_text(yaml.safe_dump(data, allow_unicode=True), encoding="utf-8")
        command += ["--config", str(config)]
    return subprocess.run(command, cwd=root, check=False).returncode
