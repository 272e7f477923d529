"""The checks of every execution's parameters, before any notebook runs (``rl687 report``).

A bad value (``--set runs=0``, a float where the notebook has a list, an episode count
whose results could never fit in memory) fails here in a second, with the library's
message, and not minutes later inside a kernel.

Each page checks its own parameters: a page notebook opens its page,
``page = SomePage.open(globals(), ...)`` (`rl687.report.pages.page`), and `page_of`
reads which page and with which arguments from the notebook itself; the page's
``check`` then runs here, on the values the execution gives, as it will run in the
kernel. So every page is checked, and a new page is checked as soon as its notebook
opens it: there is no list of pages to forget one in. (A notebook that opens no
page, which no notebook of the report is, has its parameters' kinds checked alone.)
"""

from __future__ import annotations

import ast
import importlib
import inspect
from pathlib import Path
from typing import Any

from rl687.errors import ConfigError
from rl687.report.plan import REPORT_FILE, Execution, notebook_parameters


def _code(path: Path) -> list[ast.Module]:
    import nbformat

    nb = nbformat.read(path, as_version=4)
    out = []
    for cell in nb.cells:
        if cell.cell_type != "code":
            continue
        try:
            out.append(ast.parse(cell.source))
        except SyntaxError:  # a cell of IPython magics: it opens no page
            continue
    return out


def _imports(trees: list[ast.Module]) -> dict[str, tuple[str, str | None]]:
    """The names a notebook imports: ``name -> (module, attribute or None)``."""
    out: dict[str, tuple[str, str | None]] = {}
    for tree in trees:
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom) and node.module and not node.level:
                for alias in node.names:
                    out[alias.asname or alias.name] = (node.module, alias.name)
            elif isinstance(node, ast.Import):
                for alias in node.names:
                    if alias.asname:
                        out[alias.asname] = (alias.name, None)
                    else:
                        top = alias.name.split(".")[0]
                        out[top] = (top, None)
    return out


def _value(node: ast.expr, imported: dict) -> Any:
    """A literal, or a name the notebook imports and its attributes (``toy.NAME``)."""
    try:
        return ast.literal_eval(node)
    except ValueError:
        pass
    chain: list[str] = []
    while isinstance(node, ast.Attribute):
        chain.insert(0, node.attr)
        node = node.value
    if not isinstance(node, ast.Name) or node.id not in imported:
        raise ValueError(ast.unparse(node))
    module, attribute = imported[node.id]
    value = importlib.import_module(module)
    if attribute is not None:
        value = getattr(value, attribute)
    for name in chain:
        value = getattr(value, name)
    return value


def page_of(path: Path) -> tuple[type, tuple, dict] | None:
    """The page class a notebook opens, and the arguments it opens it with; None if none.

    The notebook's call ``Name.open(globals(), *args, **kwargs)``, with ``Name``
    imported in the notebook (``from module import Name``) and each argument a
    literal or a name the notebook imports (``toy_algorithm.NAME``).

    Raises
    ------
    ConfigError
        If the notebook opens a page with an argument that cannot be read so.
    """
    from rl687.report.pages.page import Page

    trees = _code(path)
    imported = _imports(trees)
    for tree in trees:
        for node in ast.walk(tree):
            if not (
                isinstance(node, ast.Call)
                and isinstance(node.func, ast.Attribute)
                and node.func.attr == "open"
                and isinstance(node.func.value, ast.Name)
                and node.func.value.id in imported
                and node.args
                and ast.unparse(node.args[0]) == "globals()"
            ):
                continue
            cls = _value(node.func.value, imported)
            if not (isinstance(cls, type) and issubclass(cls, Page)):
                continue
            try:
                args = tuple(_value(a, imported) for a in node.args[1:])
                kwargs = {k.arg: _value(k.value, imported) for k in node.keywords if k.arg}
            except (ValueError, ImportError, AttributeError):
                raise ConfigError(
                    f"{path.name} opens {cls.__name__} with arguments that are neither literals "
                    f"nor names it imports, so its parameters cannot be checked before it "
                    f"runs: {ast.unparse(node)}"
                ) from None
            return cls, args, kwargs
    return None


def _same_kind(default: Any, value: Any) -> bool:
    """Whether an override may replace a default: the same kind of value (an int for a float).

    None replaces only a default of None; any value replaces None (the page then checks it).
    """
    if default is None:
        return True
    if value is None:
        return False
    if isinstance(default, bool) or isinstance(value, bool):
        return isinstance(default, bool) and isinstance(value, bool)
    if isinstance(default, float):
        return isinstance(value, int | float)
    return isinstance(value, type(default))


def _named(err: ConfigError, keys: list[str]) -> str | None:
    """The override an error is about: the key its message starts with (``lam`` for ``lams``)."""
    word = str(err).split(" ", 1)[0]
    for key in keys:
        if str(err).startswith(key) or key.startswith(word):
            return key
    return keys[0] if len(keys) == 1 else None


def check_executions(
    executions: list[Execution], root: Path, overrides: dict[str, Any] | None = None
) -> dict[str, tuple[type, tuple, dict[str, Any]]]:
    """Check every execution's parameters, as the notebook would, before any notebook runs.

    Each parameter must be of the kind of its default in the notebook, and the page
    the notebook opens checks them all (`page_of`; its ``check``, which fills in the
    study's values for those left at None, makes every configuration the page runs,
    in the range compiled code takes, and checks that their results fit in memory),
    so a bad value fails here, in a second, and not minutes later inside a kernel.

    Returns
    -------
    dict
        By execution, the page its notebook opens, the arguments it opens it with, and
        its parameters as the page's check returns them (the study's values filled in):
        what `rl687.report.runs.planned` asks each page for its runs. An execution
        whose notebook opens no page is not in it.

    Raises
    ------
    ConfigError
        One line: the ``--set`` key (or the execution) and what is allowed.
    """
    overrides = overrides or {}
    checked: dict[str, tuple[type, tuple, dict[str, Any]]] = {}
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
        try:
            opened = page_of(root / e.notebook)
        except ConfigError as err:
            raise ConfigError(f"{REPORT_FILE}, execution {e.name}: {err}") from None
        if opened is None:  # not a page of the report: its parameters' kinds are all to check
            continue
        page, args, kwargs = opened
        accepted = inspect.signature(page.check).parameters
        options = {k: v for k, v in kwargs.items() if k in accepted}
        names = page.parameter_names(*args)
        missing = [k for k in names if k not in merged]
        if missing:
            raise ConfigError(
                f"{REPORT_FILE}, execution {e.name}: the parameters cell of {e.notebook} "
                f"lacks {', '.join(missing)}"
            )
        given = {k: merged[k] for k in names}
        try:
            filled = page.check(given, *args, **options)
        except ConfigError as err:
            named = _named(err, [k for k in overrides if k in names])
            where = f"--set {named}" if named else f"{REPORT_FILE}, execution {e.name}"
            raise ConfigError(f"{where}: {err}") from None
        checked[e.name] = (page, args, dict(filled) if filled is not None else given)
    return checked
