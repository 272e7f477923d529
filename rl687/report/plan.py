"""The report's plan: the executions of ``report.yml``, and the ``--set`` overrides on them.

``report.yml`` at the repository root lists the executions that make up the
report. Each has a ``name`` (the stem of its output, ``book/_generated/<name>.ipynb``),
the source ``notebook`` and the ``parameters`` it is executed with; an optional
``after`` names executions that must finish first (so that one reuses their cached
results instead of computing the same runs at the same time), and an optional
``reads`` lists the data files its notebook reads (so that an edit to one makes
that page stale, `rl687.report.freshness`)::

    executions:
      - name: sarsa_cartpole
        notebook: notebooks/sarsa.ipynb
        parameters: {env_id: CartPole-v1, alpha: 0.001}
        reads: [rl687/study/cmpsci687/study.yml]
      - name: comparison
        notebook: notebooks/comparison.ipynb
        after: [sarsa_cartpole]

A top-level ``settings`` mapping may hold YAML anchors shared by several entries;
it is not read otherwise. ``rl687 report --set KEY=VALUE`` sets ``KEY`` in every
execution whose notebook's ``parameters`` cell has it (`apply_overrides`).
"""

from __future__ import annotations

import ast
import json
import os
import re
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import yaml

from rl687.errors import ConfigError

#: The file that lists the executions, at the repository root.
REPORT_FILE = "report.yml"

#: Where executed notebooks go, relative to the repository root.
OUTPUT_DIR = Path("book") / "_generated"

#: The folders of `output_dir` for executions running (`partial_path`) and failed
#: (`failed_path`); every build of the book leaves both out (``exclude_patterns`` of
#: ``_config.yml``).
PARTIAL_DIR, FAILED_DIR = ".partial", ".failed"

_NAME = re.compile(r"^[a-z][a-z0-9_]*$")
_KEY = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")
_ENTRY_KEYS = {"name", "notebook", "parameters", "after", "reads"}


@dataclass
class Execution:
    """One entry of ``report.yml``: a notebook executed with parameters into an output."""

    name: str
    notebook: Path
    parameters: dict[str, Any]
    after: list[str] = field(default_factory=list)
    #: The data files the notebook reads, relative to the repository root.
    reads: list[str] = field(default_factory=list)

    def output(self, root: Path) -> Path:
        """Return the path of the executed notebook."""
        return output_dir(root) / f"{self.name}.ipynb"


def partial_path(output: Path) -> Path:
    """Where an execution writes while it runs; it replaces ``output`` only once it succeeded."""
    return output.parent / PARTIAL_DIR / output.name


def failed_path(output: Path) -> Path:
    """Where a failed execution's notebook is kept, for reading its error."""
    return output.parent / FAILED_DIR / output.name


def output_dir(root: Path) -> Path:
    """Where executed notebooks go: ``$RL687_GENERATED_DIR``, or ``book/_generated``."""
    return Path(os.environ.get("RL687_GENERATED_DIR") or root / OUTPUT_DIR)


def generated_dir() -> Path:
    """Where a notebook running for the book writes its files (a figure's CSV, say).

    Its executed notebook's folder, which the executor names in ``$RL687_GENERATED_DIR``
    (`rl687.report.execution`); run by hand, the report's `output_dir`.
    """
    folder = os.environ.get("RL687_GENERATED_DIR")
    return Path(folder) if folder else output_dir(find_root())


def canonical(value: Any) -> str:
    """A value as canonical JSON (keys sorted), to compare parameters as they were recorded."""
    return json.dumps(value, sort_keys=True, default=str)


def find_root(start: Path | None = None) -> Path:
    """Return the nearest directory, from ``start`` (default: cwd) upwards, with report.yml.

    Raises
    ------
    ConfigError
        If there is none.
    """
    here = (start or Path.cwd()).resolve()
    for d in (here, *here.parents):
        if (d / REPORT_FILE).is_file():
            return d
    raise ConfigError(
        f"{REPORT_FILE} not found in {here} or any parent directory; run 'rl687 report' "
        f"from the repository"
    )


def notebook_parameters(path: Path) -> dict[str, Any]:
    """Return the names and default values of a notebook's ``parameters`` cell.

    A name is any variable the cell assigns at top level; its default is the
    assigned literal (None if it is not a literal).

    Raises
    ------
    ConfigError
        If the notebook has not exactly one cell tagged ``parameters``, or that cell
        is not valid Python.
    """
    import nbformat

    nb = nbformat.read(path, as_version=4)
    cells = [c for c in nb.cells if "parameters" in c.get("metadata", {}).get("tags", [])]
    if len(cells) != 1:
        raise ConfigError(
            f"{path} must have exactly one cell tagged 'parameters'; it has {len(cells)}"
        )
    try:
        tree = ast.parse(cells[0].source)
    except SyntaxError as err:
        raise ConfigError(f"the parameters cell of {path} is not valid Python: {err}") from None
    out: dict[str, Any] = {}
    for node in tree.body:
        targets = node.targets if isinstance(node, ast.Assign) else [getattr(node, "target", None)]
        for target in targets:
            if isinstance(target, ast.Name) and getattr(node, "value", None) is not None:
                try:
                    out[target.id] = ast.literal_eval(node.value)
                except ValueError:
                    out[target.id] = None
    return out


def load_report(root: Path) -> list[Execution]:
    """Read and check ``report.yml``.

    Every entry needs a unique ``name`` (lower case letters, digits and ``_``), an
    existing ``notebook`` and, optionally, ``parameters`` that the notebook's
    parameters cell defines, ``after``, names of other entries, and ``reads``,
    existing files relative to the repository root.

    Raises
    ------
    ConfigError
        Naming the entry and what is wrong with it.
    """
    path = root / REPORT_FILE
    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8"))
    except yaml.YAMLError as err:
        raise ConfigError(f"{path} is not valid YAML: {err}") from None
    if not isinstance(data, dict) or not isinstance(data.get("executions"), list):
        raise ConfigError(f"{path} must be a mapping with a list 'executions'")
    unknown = sorted(set(data) - {"executions", "settings"})
    if unknown:
        raise ConfigError(
            f"{path}: unknown top-level key(s) {', '.join(unknown)}; allowed: executions, settings"
        )
    executions: list[Execution] = []
    for i, entry in enumerate(data["executions"]):
        where = f"{path.name}, execution {i + 1}"
        if not isinstance(entry, dict):
            raise ConfigError(f"{where} must be a mapping with name, notebook and parameters")
        where = f"{path.name}, execution {i + 1} ({entry.get('name', 'no name')})"
        extra = sorted(set(entry) - _ENTRY_KEYS)
        if extra:
            raise ConfigError(
                f"{where}: unknown key(s) {', '.join(map(str, extra))}; "
                f"allowed: {', '.join(sorted(_ENTRY_KEYS))}"
            )
        name = entry.get("name")
        if not isinstance(name, str) or not _NAME.match(name):
            raise ConfigError(
                f"{where}: name must be lower case letters, digits and _; got {name!r}"
            )
        if any(e.name == name for e in executions):
            raise ConfigError(f"{where}: name {name!r} is used twice")
        notebook = entry.get("notebook")
        if not isinstance(notebook, str) or not notebook.endswith(".ipynb"):
            raise ConfigError(
                f"{where}: notebook must be a path to an .ipynb file; got {notebook!r}"
            )
        if not (root / notebook).is_file():
            raise ConfigError(f"{where}: notebook {notebook} does not exist")
        params = entry.get("parameters") or {}
        if not isinstance(params, dict) or not all(isinstance(k, str) for k in params):
            raise ConfigError(f"{where}: parameters must be a mapping of names to values")
        after = entry.get("after") or []
        if not isinstance(after, list) or not all(isinstance(a, str) for a in after):
            raise ConfigError(f"{where}: after must be a list of execution names")
        reads = entry.get("reads") or []
        if not isinstance(reads, list) or not all(isinstance(r, str) for r in reads):
            raise ConfigError(f"{where}: reads must be a list of paths to data files")
        missing = [r for r in reads if not (root / r).is_file()]
        if missing:
            raise ConfigError(f"{where}: reads names no file {', '.join(missing)}")
        executions.append(Execution(name, Path(notebook), dict(params), list(after), list(reads)))
    names = {e.name for e in executions}
    for e in executions:
        missing = [a for a in e.after if a not in names or a == e.name]
        if missing:
            raise ConfigError(
                f"{path.name}, execution {e.name}: after names unknown execution(s) "
                f"{', '.join(missing)}; known: {', '.join(sorted(names))}"
            )
        known = notebook_parameters(root / e.notebook)
        bad = sorted(set(e.parameters) - set(known))
        if bad:
            raise ConfigError(
                f"{path.name}, execution {e.name}: {e.notebook} has no parameter(s) "
                f"{', '.join(bad)}; its parameters: {', '.join(sorted(known))}"
            )
    _check_acyclic(executions)
    return executions


def _check_acyclic(executions: list[Execution]) -> None:
    after = {e.name: e.after for e in executions}
    state: dict[str, int] = {}

    def visit(name: str, chain: list[str]) -> None:
        if state.get(name) == 2:
            return
        if state.get(name) == 1:
            raise ConfigError(f"{REPORT_FILE}: 'after' makes a cycle: {' -> '.join(chain)}")
        state[name] = 1
        for dep in after[name]:
            visit(dep, [*chain, dep])
        state[name] = 2

    for name in after:
        visit(name, [name])


class _Loader(yaml.SafeLoader):
    """YAML's safe loader, with the numbers a user writes that YAML 1.1 reads as strings.

    YAML 1.1 wants a dot and a signed exponent in a float (``1.0e-3``): ``1e-3``,
    ``1E-3``, ``2e3`` and ``1.e3`` are read here as the floats they are.
    """


_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*(?:\.[0-9_]*)?|\.[0-9][0-9_]*)[eE][-+]?[0-9]+$"),
    list("-+0123456789."),
)


def parse_overrides(overrides: list[str]) -> dict[str, Any]:
    """Parse ``KEY=VALUE`` strings; each value is read as YAML (``0.01``, ``[1, 2]``, ``true``).

    Numbers are read as a user writes them: ``1e-3``, ``1E-3``, ``.5`` and ``-2e+3``
    are floats, in a list too (``[1e-3, 1e-2]``), though YAML 1.1 reads the first
    two and the last as strings.

    An empty value (``--set runs=``) is refused: YAML reads it as null, which would
    quietly leave every notebook at its default.

    Raises
    ------
    ConfigError
        For a string without ``=``, a key that is not a Python name, an empty value,
        or bad YAML.
    """
    out: dict[str, Any] = {}
    for text in overrides:
        key, sep, value = text.partition("=")
        key = key.strip()
        if not sep or not _KEY.match(key):
            raise ConfigError(f"--set must be KEY=VALUE with KEY a parameter name; got {text!r}")
        if not value.strip():
            raise ConfigError(
                f"--set {key}: the value is empty; give one, e.g. --set {key}=10 "
                f"(null sets None, where the notebook's default is None)"
            )
        try:
            out[key] = yaml.load(value, Loader=_Loader)  # a safe loader
        except yaml.YAMLError as err:
            raise ConfigError(f"--set {key}: the value is not valid YAML ({err})") from None
    return out


def apply_overrides(
    executions: list[Execution], overrides: dict[str, Any], root: Path
) -> list[Execution]:
    """Set each override in every execution whose notebook has that parameter.

    Raises
    ------
    ConfigError
        If a key is a parameter of none of the notebooks; the message lists them all.
    """
    known = {e.name: notebook_parameters(root / e.notebook) for e in executions}
    every = sorted(set().union(*known.values())) if known else []
    for key in overrides:
        if key not in every:
            raise ConfigError(
                f"--set {key}: no notebook of {REPORT_FILE} has a parameter {key!r}; "
                f"known parameters: {', '.join(every)}"
            )
    return [
        replace(e, parameters={**e.parameters, **{k: v for k, v in overrides.items() if k in mine}})
        for e in executions
        for mine in [known[e.name]]
    ]
