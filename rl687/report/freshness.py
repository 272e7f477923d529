"""Whether a generated page is up to date: the fingerprint of what its execution read.

An execution's output (``book/_generated/<name>.ipynb``) is stale exactly when one
of its inputs differs from when it ran:

- its notebook (the bytes of the file ``report.yml`` names);
- its parameters, after the ``--set`` overrides;
- the result-code digest, `rl687.provenance.digest`, which decides every number;
- the report code it runs: the Python files of the package outside
  `rl687.provenance.RESULT_CODE` that its notebook imports, directly or through
  each other (`report_code`);
- the data files it reads, its ``reads`` in ``report.yml`` (the study's claims and
  settings, `rl687.report.plan`).

Each input is a hash of its contents (`fingerprint`), recorded in the executed
notebook's metadata (``metadata.rl687.fingerprint``) when the execution succeeds,
and compared with the inputs as they are now (`stale_reasons`). What the
execution wrote besides its notebook is recorded too: the data files its outputs
link (a figure's CSV, ``data/<label>.csv`` beside the notebook), each with the hash
of its bytes (``metadata.rl687.written``, `written_files`); a page one of whose
files is gone or differs (a truncated download) is stale, and executed again. Times of files do
not enter: a comment added to the command line, which no notebook imports,
re-executes nothing, and an edited claim re-executes the pages that read the
claims, however old their outputs. An output whose last execution failed (a
notebook kept at `rl687.report.plan.failed_path`) is stale too, so that the next
``rl687 report`` executes it again.

Why the imports and not a list of folders: the folders the report runs (the
report, the study, analysis, running) are not all a page's code (the performance
page runs ``rl687.bench``, every page ``rl687.errors``), and most of their files are
not every page's (the audit's judge is no code of an algorithm page). Following the
imports names each page's files, and only those. The imports are read from the
source, not traced: every ``import`` and ``from ... import`` anywhere in a module
(those inside functions too, whether or not the page calls them) and every string
that is the full name of a module of the package (the names ``rl687/__init__.py``
loads on first use). So the list may hold a file the page does not run, and so
re-execute it needlessly, but it misses none that it imports by name.
"""

from __future__ import annotations

import ast
import functools
import hashlib
import json
import re
from pathlib import Path
from typing import Any

from rl687 import provenance
from rl687.report.plan import Execution, canonical, failed_path

#: The key of the executed notebook's metadata that holds the report's own record.
METADATA_KEY = "rl687"

#: The name of the package whose imports `report_code` follows.
PACKAGE = "rl687"


def _hash(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()[:16]


def package_dir(root: Path) -> Path:
    """The package a notebook executed in ``root`` imports.

    Its kernel starts in ``root``, whose folder comes first on its ``sys.path``: the
    package of the repository when there is one, else the installed package.
    """
    local = root / PACKAGE
    if (local / "__init__.py").is_file():
        return local
    return Path(provenance.__file__).parent


def _code_cells(notebook: Path) -> list[str]:
    """The Python of a notebook's code cells, without IPython's magics and shell lines."""
    import nbformat

    nb = nbformat.read(notebook, as_version=4)
    out = []
    for cell in nb.cells:
        if cell.cell_type != "code" or cell.source.lstrip().startswith("%%"):
            continue
        lines = [
            "" if line.lstrip().startswith(("%", "!")) else line
            for line in cell.source.splitlines()
        ]
        out.append("\n".join(lines))
    return out


def _module_file(package: Path, name: str) -> Path | None:
    """The file of module ``name`` (``rl687.x.y``) in ``package``, or None if it is none."""
    parts = name.split(".")
    if parts[0] != PACKAGE:
        return None
    base = package.joinpath(*parts[1:])
    for candidate in (base / "__init__.py", base.with_suffix(".py")):
        if candidate.is_file():
            return candidate
    return None


def _named_modules(tree: ast.AST, package: Path) -> set[str]:
    """The modules of the package that ``tree`` imports or names in full."""
    names: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names.add(node.module)
            # ``from rl687.report import tables`` imports the module rl687.report.tables
            names.update(f"{node.module}.{alias.name}" for alias in node.names)
        elif isinstance(node, ast.Constant) and isinstance(node.value, str):
            if node.value.startswith(f"{PACKAGE}.") and node.value.isascii():
                names.add(node.value)
    found = set()
    for name in names:
        parts = name.split(".")
        # importing a.b.c runs the packages a and a.b first
        for k in range(1, len(parts) + 1):
            if _module_file(package, ".".join(parts[:k])) is not None:
                found.add(".".join(parts[:k]))
    return found


@functools.lru_cache(maxsize=4096)
def _imports_of(path: Path, stamp: tuple[int, int], package: Path) -> frozenset[str]:
    """The modules one file imports (cached by its size and time, for one build's calls)."""
    del stamp  # a key of the cache only
    try:
        tree = ast.parse(path.read_bytes(), filename=str(path))
    except SyntaxError:
        return frozenset()  # such a module fails when imported, and is read again when fixed
    return frozenset(_named_modules(tree, package))


def report_code(notebook: Path, package: Path) -> list[Path]:
    """The Python files of ``package`` outside the result code that ``notebook`` runs.

    The modules its code cells import, and theirs in turn (see the module's
    docstring), less the files of `rl687.provenance.RESULT_CODE`, whose digest is an
    input of its own; in path order.
    """
    start: set[str] = set()
    for source in _code_cells(notebook):
        try:
            start |= _named_modules(ast.parse(source), package)
        except SyntaxError:
            continue  # such a cell fails when executed
    seen: set[str] = set()
    todo = list(start)
    while todo:
        name = todo.pop()
        if name in seen:
            continue
        seen.add(name)
        path = _module_file(package, name)
        stat = path.stat()
        todo.extend(_imports_of(path, (stat.st_mtime_ns, stat.st_size), package) - seen)
    result = {package / folder for folder in provenance.RESULT_CODE}
    files = {_module_file(package, name) for name in seen}
    return sorted(f for f in files if f is not None and not any(d in f.parents for d in result))


def fingerprint(execution: Execution, root: Path) -> dict[str, Any]:
    """The hashes of every input of ``execution`` as they are now (see the module docstring).

    Returns
    -------
    dict
        ``notebook``, ``parameters`` (canonical JSON), ``result code`` (the digest),
        ``report code`` and ``data`` (each a mapping of a path relative to ``root``
        or to the package's parent to the hash of its bytes).
    """
    package = package_dir(root)
    notebook = root / execution.notebook
    return {
        "notebook": _hash(notebook.read_bytes()),
        "parameters": canonical(execution.parameters),
        "result code": provenance.digest(),
        "report code": {
            f.relative_to(package.parent).as_posix(): _hash(f.read_bytes())
            for f in report_code(notebook, package)
        },
        "data": {path: _hash((root / path).read_bytes()) for path in sorted(execution.reads)},
    }


#: A link of an output to a data file beside the notebook: ``<data/<label>.csv>`` (MyST's
#: ``{download}`` role, `rl687.report.interactive.csv_link`).
_LINKED = re.compile(r"<(data/[A-Za-z0-9_.-]+\.csv)>")


def written_files(nb, folder: Path) -> dict[str, str]:
    """The data files an executed notebook's outputs link, each with the hash of its bytes.

    Paths are relative to ``folder``, the notebook's own; a linked file that is not
    there is left out (and its page is not complete: its link leads nowhere).
    """
    text = json.dumps([cell.get("outputs", []) for cell in nb.cells])
    out = {}
    for name in sorted(set(_LINKED.findall(text))):
        try:
            out[name] = _hash((folder / name).read_bytes())
        except OSError:
            continue
    return out


def set_written(nb, folder: Path) -> None:
    """Record in ``nb``'s metadata the data files its outputs link (`written_files`)."""
    nb.metadata.setdefault(METADATA_KEY, {})["written"] = written_files(nb, folder)


def _written_reasons(output: Path) -> list[str]:
    """Why the data files an executed notebook recorded are not as it wrote them."""
    import nbformat

    try:
        recorded = nbformat.read(output, as_version=4).metadata.get(METADATA_KEY, {})
    except Exception:  # an unreadable output is stale for its fingerprint already
        return []
    reasons = []
    for name, digest in sorted((recorded.get("written") or {}).items()):
        path = output.parent / name
        if not path.is_file():
            reasons.append(f"its data file {name} is gone")
        elif _hash(path.read_bytes()) != digest:
            reasons.append(f"its data file {name} is not as it wrote it")
    return reasons


def recorded_fingerprint(output: Path) -> dict[str, Any] | None:
    """The fingerprint recorded in an executed notebook, or None if it has none."""
    import nbformat

    try:
        meta = nbformat.read(output, as_version=4).metadata
    except Exception:  # an unreadable output has none
        return None
    if meta.get("papermill", {}).get("exception"):
        return None
    recorded = meta.get(METADATA_KEY, {}).get("fingerprint")
    return recorded if isinstance(recorded, dict) else None


def set_fingerprint(nb, recorded: dict[str, Any]) -> None:
    """Put ``recorded`` into the metadata of an executed notebook ``nb`` (in memory)."""
    nb.metadata.setdefault(METADATA_KEY, {})["fingerprint"] = recorded


def record_fingerprint(output: Path, recorded: dict[str, Any]) -> None:
    """Write ``recorded`` into the metadata of the executed notebook ``output``."""
    import nbformat

    nb = nbformat.read(output, as_version=4)
    set_fingerprint(nb, recorded)
    nbformat.write(nb, output)


def _changed(kind: str, then: dict[str, str], now: dict[str, str]) -> list[str]:
    paths = sorted(set(then) | set(now))
    changed = [p for p in paths if then.get(p) != now.get(p)]
    return [
        f"{kind} {p} {'changed' if p in then and p in now else 'added' if p in now else 'gone'}"
        for p in changed
    ]


def stale_reasons(execution: Execution, root: Path) -> list[str]:
    """Why the output of ``execution`` is stale: one line per input that changed; [] if fresh."""
    out = execution.output(root)
    if not out.is_file():
        return ["not executed yet"]
    if failed_path(out).is_file():
        return ["its last execution failed"]
    then = recorded_fingerprint(out)
    if then is None:
        return ["no record of its inputs"]
    now = fingerprint(execution, root)
    reasons = []
    if then.get("notebook") != now["notebook"]:
        reasons.append(f"{execution.notebook} changed")
    if then.get("parameters") != now["parameters"]:
        reasons.append(f"parameters changed: {then.get('parameters')} -> {now['parameters']}")
    if then.get("result code") != now["result code"]:
        reasons.append("the result code changed")
    reasons += _changed("report code", then.get("report code", {}), now["report code"])
    reasons += _changed("data file", then.get("data", {}), now["data"])
    reasons += _written_reasons(out)
    return reasons


def is_fresh(execution: Execution, root: Path) -> bool:
    """Whether the output of ``execution`` is up to date: no input changed since it ran."""
    return not stale_reasons(execution, root)
