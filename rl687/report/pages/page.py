"""The protocol every page of the report follows, from its notebook's parameters cell on.

A page notebook is its prose, its ``parameters`` cell and calls. The cell right
after the parameters opens the page, ``page = SomePage.open(globals(), ...)``:
`Page.open` sets up the plots (`setup_plots`), takes the values of the page's
parameters (`Page.parameter_names`) from the notebook, and makes the page, whose
``check`` raises a `ConfigError` naming the first bad parameter; so a bad value
fails in that cell, before anything runs. ``check`` is a class method, which makes
nothing and runs nothing: ``rl687 report`` calls it on every execution's values
before any notebook starts (`rl687.report.checks`). Each section of the page is then one
method call in a cell of its own.

The executed notebook shows one parameters cell, holding the values it ran with:
papermill adds the values it was given in a cell of its own after the notebook's
(tagged ``injected-parameters``); `fold_parameters` writes them into the
notebook's cell, each in place of its default and keeping its comment, and tags
papermill's cell ``remove-cell``, which the book does not render.
"""

from __future__ import annotations

import ast
from collections.abc import Mapping
from typing import Any

from rl687.errors import ConfigError

__all__ = ["Page", "fold_parameters", "setup_plots"]

#: The resolution of a figure in the notebook, and the format of its image: retina is
#: twice the pixels at the same size, so that figures stay sharp in print (the PDF).
DPI = 100
FIGURE_FORMATS = ["retina"]


def setup_plots() -> None:
    """The plot setup of every page: inline figures at `DPI`, drawn in `FIGURE_FORMATS`.

    In a notebook's IPython kernel, ``%matplotlib inline`` and the inline backend's
    formats; anywhere else (a test, a bare IPython shell), the resolution alone.
    """
    import matplotlib.pyplot as plt

    try:
        from IPython import get_ipython
    except ImportError:  # pragma: no cover - IPython comes with the report's requirements
        get_ipython = None
    shell = get_ipython() if get_ipython is not None else None
    kernel = getattr(shell, "kernel", None) is not None  # a notebook's, not a bare shell
    if kernel:
        shell.run_line_magic("matplotlib", "inline")
    plt.rcParams.update({"figure.dpi": DPI})
    if kernel:
        shell.run_line_magic("config", f"InlineBackend.figure_formats = {FIGURE_FORMATS!r}")


class Page:
    """A page of the report: its parameters, checked when it is made, and its sections.

    A subclass names its parameters (`PARAMETERS`, or `parameter_names` when they
    depend on the page's arguments), checks them in `check` (a class method, given
    the page's arguments after the parameters) and shows each section of its page in
    a method of its own.

    Parameters
    ----------
    params : mapping
        A value for each of `parameter_names`.

    Raises
    ------
    ConfigError
        Naming the parameter, for a missing or bad value, before anything runs.
    """

    #: The names of the page's parameters cell.
    PARAMETERS: tuple[str, ...] = ()

    def __init__(self, params: Mapping[str, Any], *args: Any) -> None:
        names = self.parameter_names(*args)
        missing = [k for k in names if k not in params]
        if missing:
            raise ConfigError(
                f"params must give every parameter of the page; missing: {', '.join(missing)}"
            )
        #: every parameter, checked (a page may fill in those left at None)
        self.params: dict[str, Any] = self.check({k: params[k] for k in names}, *args)

    @classmethod
    def parameter_names(cls, *args: Any) -> tuple[str, ...]:
        """The names of the page's parameters cell (`PARAMETERS`)."""
        return cls.PARAMETERS

    @classmethod
    def check(cls, params: dict[str, Any], *args: Any) -> dict[str, Any]:
        """Check every parameter; return them, any filled in. Raises `ConfigError`.

        It makes nothing and runs nothing, so that ``rl687 report`` can check every
        page before any notebook starts; a page's own check also makes every
        configuration it will run (`rl687.running.experiment.make_checked`) and checks
        that their results fit in memory (`rl687.running.budget.check_configs`).
        """
        return params

    @classmethod
    def planned(cls, params: dict[str, Any], *args: Any) -> list:
        """The configurations whose runs the page reads, from its checked ``params``.

        ``rl687 report`` asks every page to be executed for these before any notebook
        starts and computes them all in one batch (`rl687.report.runs`), so that the
        notebooks read them from the results cache; a page run alone computes whatever
        it lacks, so a page that plans nothing (here) is still right, only slower.
        """
        return []

    @classmethod
    def open(cls, namespace: Mapping[str, Any], *args: Any, **kwargs: Any):
        """Set up the plots and make the page from the values of its notebook's parameters.

        Parameters
        ----------
        namespace : mapping
            The notebook's variables (``globals()``), holding the parameters cell's.
        *args, **kwargs
            The page's other arguments, as its class takes them.
        """
        names = cls.parameter_names(*args)
        missing = [k for k in names if k not in namespace]
        if missing:
            raise ConfigError(f"the notebook's parameters cell lacks {', '.join(missing)}")
        check_injected(namespace)
        setup_plots()
        return cls(*args, {k: namespace[k] for k in names}, **kwargs)


#: The first line of the cell papermill injects after a notebook's parameters cell.
INJECTED_HEADER = "# Parameters"


def check_injected(namespace: Mapping[str, Any]) -> None:
    """Refuse a value papermill was given for a name the notebook's parameters cell lacks.

    papermill (``-p alhpa 0.01``) only warns of such a name, and the notebook runs
    on with the default; so, in a kernel, the cells run so far (IPython's ``In``)
    are read: papermill's injected cell (its first line `INJECTED_HEADER`) follows
    the notebook's parameters cell, and every name it assigns must be one that cell
    assigns. Outside IPython, or where nothing was injected, this checks nothing.

    Raises
    ------
    ConfigError
        Naming the unknown names, the likeliest meant, and the notebook's parameters.
    """
    import difflib

    inputs = namespace.get("In")
    if not isinstance(inputs, list):
        return
    for k, source in enumerate(inputs):
        if k == 0 or not isinstance(source, str):
            continue
        if source.lstrip().split("\n", 1)[0].strip() != INJECTED_HEADER:
            continue
        try:
            given, known = _assignments(source), _assignments(inputs[k - 1])
        except SyntaxError:
            return
        unknown = sorted(set(given) - set(known))
        if not known or not unknown:
            return
        meant = [m for u in unknown for m in difflib.get_close_matches(u, known, n=1)]
        raise ConfigError(
            f"the notebook has no parameter {', '.join(unknown)}"
            + (f" (did you mean {', '.join(meant)}?)" if meant else "")
            + f"; its parameters: {', '.join(known)}"
        )


def _tags(cell) -> list[str]:
    return cell.get("metadata", {}).get("tags", [])


def _assignments(source: str) -> dict[str, tuple[int, int, str]]:
    """Each name assigned at top level: its first and last line (from 0) and its code."""
    out = {}
    for node in ast.parse(source).body:
        if isinstance(node, ast.Assign) and len(node.targets) == 1:
            target = node.targets[0]
            if isinstance(target, ast.Name):
                code = ast.get_source_segment(source, node)
                out[target.id] = (node.lineno - 1, node.end_lineno - 1, code)
    return out


def fold_parameters(nb) -> bool:
    """Write papermill's injected values into the notebook's parameters cell; hide its cell.

    Each injected ``name = value`` replaces the assignment of ``name`` in the cell
    tagged ``parameters``, keeping the comment at the end of its line; a name the
    cell does not assign is added at its end. The injected cell stays (so papermill
    can run the notebook again), tagged ``remove-cell``.

    Parameters
    ----------
    nb : nbformat.NotebookNode
        An executed notebook, changed in place.

    Returns
    -------
    bool
        Whether the notebook had injected parameters.
    """
    cells = nb["cells"]
    injected = [c for c in cells if "injected-parameters" in _tags(c)]
    own = [c for c in cells if "parameters" in _tags(c)]
    if not injected or len(own) != 1:
        return False
    cell = own[0]
    lines = cell["source"].split("\n")
    given = _assignments(injected[0]["source"])
    mine = _assignments(cell["source"])
    added = []
    for name, (_, _, code) in given.items():
        if name not in mine:
            added.append(code)
            continue
        first, last, old = mine[name]
        line = lines[first]
        if first == last and "#" in line[len(old) :]:
            comment = line[len(old) :]
            lines[first] = code + comment
        else:
            lines[first] = code
            for k in range(first + 1, last + 1):
                lines[k] = None
    cell["source"] = "\n".join([line for line in lines if line is not None] + added)
    for c in injected:
        tags = c.setdefault("metadata", {}).setdefault("tags", [])
        if "remove-cell" not in tags:
            tags.append("remove-cell")
    return True
