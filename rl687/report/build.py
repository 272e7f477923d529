"""Build the report: execute the notebooks of ``report.yml`` with papermill, then the book.

``report.yml`` at the repository root lists the executions that make up the
report. Each has a ``name`` (the stem of its output, ``book/_generated/<name>.ipynb``),
the source ``notebook`` and the ``parameters`` it is executed with; an optional
``after`` names executions that must finish first (so that one reuses their cached
results instead of computing the same runs at the same time)::

    executions:
      - name: sarsa_cartpole
        notebook: notebooks/sarsa.ipynb
        parameters: {env_id: CartPole-v1, alpha: 0.001}
      - name: comparison
        notebook: notebooks/comparison.ipynb
        after: [sarsa_cartpole]

A top-level ``settings`` mapping may hold YAML anchors shared by several entries;
it is not read otherwise.

Executions run in parallel. The notebooks run experiments themselves, so the
cores are shared: with P notebooks at a time out of W worker processes, each
notebook's engine gets ``W // P`` (at least 1), passed in the environment as
``RL687_WORKERS``; ``RL687_NO_CACHE=1`` turns the results cache off. Inside a
notebook, `rl687.report.pages.common.engine_options` turns both into keyword
arguments of `rl687.run`.

An execution is skipped when its output is up to date: newer than its notebook
and than every source file of the package, executed without error and with the
same parameters as now. Overrides (``--set``) and ``--no-cache`` execute
everything again.
"""

from __future__ import annotations

import ast
import json
import os
import re
import subprocess
import sys
import time
import zipfile
from collections.abc import Callable
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from dataclasses import dataclass, field
from multiprocessing import get_context
from pathlib import Path
from typing import Any

import yaml

from rl687.errors import ConfigError
from rl687.report.pages.common import BOOK_ENV, NO_CACHE_ENV, WORKERS_ENV

#: The file that lists the executions, at the repository root.
REPORT_FILE = "report.yml"

#: Where executed notebooks go, relative to the repository root.
OUTPUT_DIR = Path("book") / "_generated"

_NAME = re.compile(r"^[a-z][a-z0-9_]*$")
_KEY = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")
_ENTRY_KEYS = {"name", "notebook", "parameters", "after"}


@dataclass
class Execution:
    """One entry of ``report.yml``: a notebook executed with parameters into an output."""

    name: str
    notebook: Path
    parameters: dict[str, Any]
    after: list[str] = field(default_factory=list)

    def output(self, root: Path) -> Path:
        """Return the path of the executed notebook."""
        return output_dir(root) / f"{self.name}.ipynb"


def output_dir(root: Path) -> Path:
    """Where executed notebooks go: ``$RL687_GENERATED_DIR``, or ``book/_generated``."""
    return Path(os.environ.get("RL687_GENERATED_DIR") or root / OUTPUT_DIR)


def write_timing(
    root: Path, timings: dict[str, float], total: float, since: float, counted: dict[str, int]
) -> None:
    """Record how long the executions took, and the environment steps they computed.

    The steps are those of the results cached since ``since`` (a time stamp): the
    runs that were computed rather than read back. The performance page shows it.
    ``counted`` keeps the steps of each entry already read, so that calling this
    after every notebook reads each new entry once, not the whole cache each time.
    """
    import numpy as np

    from rl687.running.cache import cache_dir, entries

    for f in entries(cache_dir()):
        if f.name in counted:
            continue
        try:
            if f.stat().st_mtime >= since:
                with np.load(f, allow_pickle=False) as z:
                    counted[f.name] = int(z["lengths"].sum())
        except (OSError, ValueError, KeyError, zipfile.BadZipFile):
            continue  # removed or rewritten since it was listed: not a run of this build
    steps = sum(counted.values())
    record = {
        "notebook seconds": {k: round(v, 1) for k, v in timings.items()},
        "total seconds": round(total, 1),
        "environment steps computed": steps,
    }
    path = output_dir(root) / "report_timing.json"
    path.write_text(json.dumps(record, indent=1) + "\n", encoding="utf-8")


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
    parameters cell defines and ``after``, names of other entries.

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
        executions.append(Execution(name, Path(notebook), dict(params), list(after)))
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


def parse_overrides(overrides: list[str]) -> dict[str, Any]:
    """Parse ``KEY=VALUE`` strings; each value is read as YAML (``0.01``, ``[1, 2]``, ``true``).

    Raises
    ------
    ConfigError
        For a string without ``=``, a key that is not a Python name, or bad YAML.
    """
    out: dict[str, Any] = {}
    for text in overrides:
        key, sep, value = text.partition("=")
        key = key.strip()
        if not sep or not _KEY.match(key):
            raise ConfigError(f"--set must be KEY=VALUE with KEY a parameter name; got {text!r}")
        try:
            out[key] = yaml.safe_load(value)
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
        Execution(
            e.name,
            e.notebook,
            {**e.parameters, **{k: v for k, v in overrides.items() if k in known[e.name]}},
            e.after,
        )
        for e in executions
    ]


def _check_comparison(p: dict[str, Any]) -> None:
    from rl687.report.pages.comparison import comparison_configs

    keys = ("envs", "sarsa", "actor_critic", "runs", "seed", "episodes", "last", "smooth")
    comparison_configs(**{k: p.get(k) for k in keys})


def _check_audit(p: dict[str, Any]) -> None:
    from rl687.report.pages.audit import check_budget
    from rl687.study import settings as study

    runs = p.get("runs")
    check_budget(
        runs=study.runs(p.get("study")) if runs is None else runs,
        more_runs=p.get("more_runs"),
        seed=p.get("seed"),
        episodes=p.get("episodes"),
    )


def _check_algorithm(algo: str):
    def check(p: dict[str, Any]) -> None:
        from rl687.report.pages.common import check_page

        check_page(algo, p)

    return check


#: What checks the parameters of each notebook before it runs (by file name).
CHECKS: dict[str, Callable[[dict[str, Any]], None]] = {
    "sarsa.ipynb": _check_algorithm("sarsa"),
    "actor_critic.ipynb": _check_algorithm("actor-critic"),
    "audit.ipynb": _check_audit,
    "comparison.ipynb": _check_comparison,
}


def _same_kind(default: Any, value: Any) -> bool:
    """Whether an override may replace a default: the same kind of value (an int for a float)."""
    if default is None or value is None:
        return True
    if isinstance(default, bool) or isinstance(value, bool):
        return isinstance(default, bool) and isinstance(value, bool)
    if isinstance(default, float):
        return isinstance(value, int | float)
    return isinstance(value, type(default))


def check_executions(
    executions: list[Execution], root: Path, overrides: dict[str, Any] | None = None
) -> None:
    """Check every execution's parameters, as the notebook would, before any notebook runs.

    Each parameter must be of the kind of its default in the notebook, and the
    notebooks that run experiments check their settings through the library's
    configurations (`CHECKS`), so a bad value fails here, in a second, and not
    minutes later inside a kernel.

    Raises
    ------
    ConfigError
        One line: the ``--set`` key (or the execution) and what is allowed.
    """
    overrides = overrides or {}
    for e in executions:
        defaults = notebook_parameters(root / e.notebook)
        merged = {**defaults, **e.parameters}
        for key, value in e.parameters.items():
            if not _same_kind(defaults.get(key), value):
                where = f"--set {key}" if key in overrides else f"{e.name}: {key}"
                raise ConfigError(
                    f"{where} must be {type(defaults[key]).__name__} like the default "
                    f"{defaults[key]!r}; got {value!r}"
                )
        check = CHECKS.get(e.notebook.name)
        if check is None:
            continue
        try:
            check(merged)
        except ConfigError as err:
            named = [k for k in overrides if k in merged and str(err).startswith(k)]
            where = f"--set {named[0]}" if named else f"{REPORT_FILE}, execution {e.name}"
            raise ConfigError(f"{where}: {err}") from None


def _package_mtime() -> float:
    package = Path(__file__).resolve().parents[1]
    return max(p.stat().st_mtime for p in package.rglob("*.py"))


def _canonical(value: Any) -> str:
    return json.dumps(value, sort_keys=True, default=str)


def is_fresh(execution: Execution, root: Path) -> bool:
    """Whether the output of ``execution`` is up to date (see the module docstring)."""
    import nbformat

    out = execution.output(root)
    if not out.is_file():
        return False
    mtime = out.stat().st_mtime
    if mtime <= (root / execution.notebook).stat().st_mtime or mtime <= _package_mtime():
        return False
    try:
        meta = nbformat.read(out, as_version=4).metadata.get("papermill", {})
    except Exception:  # an unreadable output is simply stale
        return False
    if meta.get("exception"):
        return False
    return _canonical(meta.get("parameters", {})) == _canonical(execution.parameters)


#: Seconds between the lines that say which notebooks are still executing.
PROGRESS_SECONDS = 30.0

#: Attempts at starting a notebook's kernel: two kernels started at the same moment
#: can pick the same free TCP port, and the loser dies before it runs a cell.
KERNEL_STARTS = 3


def partial_path(output: Path) -> Path:
    """Where an execution writes while it runs; it replaces ``output`` only once it succeeded."""
    return output.parent / ".partial" / output.name


def failed_path(output: Path) -> Path:
    """Where a failed execution's notebook is kept, for reading its error."""
    return output.parent / ".failed" / output.name


def _fold_parameters(path: Path) -> None:
    """One parameters cell on the page, holding the values used (`rl687.report.pages.page`)."""
    import nbformat

    from rl687.report.pages.page import fold_parameters

    nb = nbformat.read(path, as_version=4)
    if fold_parameters(nb):
        nbformat.write(nb, path)


def _execute(name: str, notebook: str, output: str, parameters: dict, env: dict, cwd: str):
    """Execute one notebook (in a worker process); return (name, ok, seconds, message).

    The notebook is written to `partial_path` as it runs, and moved over ``output``
    only when every cell ran: a failed or interrupted execution never replaces a
    good notebook (a failed one is kept at `failed_path`).
    """
    os.environ.update(env)
    import papermill
    from papermill.exceptions import PapermillExecutionError

    final = Path(output)
    partial = partial_path(final)
    partial.parent.mkdir(parents=True, exist_ok=True)

    def failed(message: str):
        kept = failed_path(final)
        kept.parent.mkdir(parents=True, exist_ok=True)
        if partial.exists():
            os.replace(partial, kept)
        return name, False, time.perf_counter() - start, f"{message} (notebook: {kept})"

    start = time.perf_counter()
    for attempt in range(1, KERNEL_STARTS + 1):
        try:
            papermill.execute_notebook(
                notebook,
                str(partial),
                parameters=parameters,
                kernel_name="python3",
                cwd=cwd,
                progress_bar=False,
                # every cell has run and its outputs are in hand: stop the kernel now. A
                # graceful stop waits for the kernel to exit by itself, and ipykernel at
                # times does not until jupyter_client's SIGTERM, 2.5 s later
                shutdown_kernel="immediate",
                # the kernel process's own log, errors only: ipykernel 7 warns at every
                # start that its local TCP sockets are not encrypted (as every papermill
                # and nbval kernel's are not), once per notebook. A cell's warnings are
                # its outputs, and are kept
                extra_arguments=["--IPKernelApp.log_level=ERROR"],
            )
        except PapermillExecutionError as err:
            return failed(f"{err.ename}: {err.evalue}")
        except RuntimeError as err:
            # no cell has run yet when the kernel dies at start-up: starting again is safe
            if "Kernel died before replying to kernel_info" in str(err) and attempt < KERNEL_STARTS:
                time.sleep(attempt)
                continue
            return failed(f"RuntimeError: {err}")
        except Exception as err:  # reported; the other notebooks go on
            return failed(f"{type(err).__name__}: {err}")
        _fold_parameters(partial)
        os.replace(partial, final)
        failed_path(final).unlink(missing_ok=True)
        return name, True, time.perf_counter() - start, ""
    raise AssertionError("unreachable")


def execute(
    executions: list[Execution],
    root: Path,
    *,
    workers: int,
    cache: bool,
    force: bool,
    on_done: Callable[[str, float], None] | None = None,
) -> list[tuple[str, str]]:
    """Execute the stale executions, up to ``workers`` processes in all.

    Returns
    -------
    list of (str, str)
        The executions that failed and papermill's message for each.
    """
    todo = [e for e in executions if force or not is_fresh(e, root)]
    for e in executions:
        if e not in todo:
            print(f"  {e.name}: up to date ({e.output(root).relative_to(root)})")
    if not todo:
        return []
    output_dir(root).mkdir(parents=True, exist_ok=True)
    # each notebook may use every core for its runs: when one runs alone (the last
    # and longest), it has them all; when two run, the OS shares the cores
    at_once = max(1, min(workers, len(todo)))
    env = {WORKERS_ENV: str(workers), BOOK_ENV: "1"}
    if not cache:
        env[NO_CACHE_ENV] = "1"
    print(
        f"executing {len(todo)} notebook(s), {at_once} at a time, "
        f"{env[WORKERS_ENV]} engine worker(s) each{'' if cache else ', cache off'}"
    )
    waiting = {e.name: e for e in todo}
    pending = {e.name for e in todo}
    failures: list[tuple[str, str]] = []
    running: dict[Future, Execution] = {}
    began: dict[str, float] = {}
    with ProcessPoolExecutor(at_once, mp_context=get_context("spawn")) as pool:
        while waiting or running:
            for name, e in list(waiting.items()):
                if len(running) >= at_once:
                    break
                if any(dep in pending for dep in e.after):
                    continue
                del waiting[name]
                print(f"  {name}: executing {e.notebook} ...", flush=True)
                future = pool.submit(
                    _execute,
                    e.name,
                    str(root / e.notebook),
                    str(e.output(root)),
                    e.parameters,
                    env,
                    str(root),
                )
                running[future] = e
                began[e.name] = time.perf_counter()
            done, _ = wait(running, timeout=PROGRESS_SECONDS, return_when=FIRST_COMPLETED)
            if not done:  # a long notebook: say that it is still going, and for how long
                now = time.perf_counter()
                print(
                    "  still executing: "
                    + ", ".join(
                        f"{e.name} ({now - began[e.name]:.0f} s)" for e in running.values()
                    ),
                    flush=True,
                )
                continue
            for future in done:
                e = running.pop(future)
                pending.discard(e.name)
                name, ok, seconds, message = future.result()
                if on_done is not None:
                    on_done(name, seconds)
                if ok:
                    print(f"  {name}: done in {seconds:.0f} s", flush=True)
                else:
                    print(f"  {name}: FAILED after {seconds:.0f} s: {message}", flush=True)
                    failures.append((name, message))
    return failures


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
            if _canonical(value) != _canonical(e.parameters.get(key, _MISSING)):
                found[key] = value
    return found


_MISSING = object()


def banner(overrides: dict[str, Any]) -> str:
    """The announcement shown on every page of a book built with overrides (HTML)."""
    from html import escape

    shown = ", ".join(
        f"<code>{escape(k)}={escape(_canonical(v))}</code>" for k, v in overrides.items()
    )
    return (
        f"Built with overrides of the study's parameters: {shown}. The numbers on these "
        "pages are not the report's own; <code>rl687 report</code> without <code>--set</code> "
        "rebuilds it."
    )


def build_book(root: Path, overrides: dict[str, Any] | None = None) -> int:
    """Run ``jupyter-book build`` on ``root``, warnings as errors; return its exit status.

    With ``overrides`` every page carries a `banner` that lists them (the theme's
    announcement bar), from a copy of ``_config.yml`` that adds it.
    """
    jupyter_book = Path(sys.executable).parent / "jupyter-book"
    command = [str(jupyter_book), "build", str(root), "--warningiserror", "--keep-going"]
    config = root / "_build" / "_config.overrides.yml"
    if overrides:
        data = yaml.safe_load((root / "_config.yml").read_text(encoding="utf-8"))
        data.setdefault("html", {})["announcement"] = banner(overrides)
        config.parent.mkdir(parents=True, exist_ok=True)
        config.write_text(yaml.safe_dump(data, allow_unicode=True), encoding="utf-8")
        command += ["--config", str(config)]
    return subprocess.run(command, cwd=root, check=False).returncode


def main(overrides: list[str], build: bool, cache: bool, workers: int | None) -> int:
    """Execute the report's notebooks and build the book (``rl687 report``).

    Parameters
    ----------
    overrides : list of str
        ``KEY=VALUE`` strings applied to every execution whose notebook has ``KEY``.
    build : bool
        Build the book after executing the notebooks.
    cache : bool
        Use the results cache (False sets ``RL687_NO_CACHE=1`` for the notebooks).
    workers : int, optional
        Notebooks executed at once, and engine workers per notebook; default all cores.

    Returns
    -------
    int
        0 on success, 1 if a notebook or the build failed.

    Raises
    ------
    ConfigError
        For a bad ``report.yml``, override or ``workers``, before any work.
    """
    from rl687.running.compute import default_workers

    if workers is not None and (not isinstance(workers, int) or workers < 1):
        raise ConfigError(f"--workers must be an integer >= 1; got {workers!r}")
    root = find_root()
    planned = load_report(root)
    parsed = parse_overrides(overrides)
    executions = apply_overrides(planned, parsed, root)
    check_executions(executions, root, parsed)
    if parsed:
        print("overrides: " + ", ".join(f"{k}={v!r}" for k, v in parsed.items()))
    start, since = time.perf_counter(), time.time()
    timings: dict[str, float] = {}
    counted: dict[str, int] = {}

    def done(name: str, seconds: float) -> None:
        # written as each notebook ends, so the performance page (last) sees the others
        timings[name] = seconds
        write_timing(root, timings, time.perf_counter() - start, since, counted)

    failures = execute(
        executions,
        root,
        workers=workers or default_workers(),
        cache=cache,
        force=bool(parsed) or not cache,
        on_done=done,
    )
    executed = time.perf_counter() - start
    print(f"notebooks: {executed:.0f} s")
    if failures:
        for name, message in failures:
            print(
                f"{name} failed ({output_dir(root) / (name + '.ipynb')}): {message}",
                file=sys.stderr,
            )
        print(f"{len(failures)} notebook(s) failed; the book was not built", file=sys.stderr)
        return 1
    if not build:
        return 0
    start = time.perf_counter()
    shown = built_overrides(planned, root)
    if shown:
        print("the book says on every page that it was built with " + ", ".join(shown))
    status = build_book(root, shown)
    built = time.perf_counter() - start
    print(f"book: {built:.0f} s")
    if status != 0:
        print(f"jupyter-book build failed with exit status {status}", file=sys.stderr)
        return 1
    print(f"the report is at {root / '_build' / 'html' / 'index.html'}")
    print(f"total: {executed + built:.0f} s (notebooks {executed:.0f} s, book {built:.0f} s)")
    return 0
