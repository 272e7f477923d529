"""The flags of ``rl687 run`` and ``sweep``, generated from the algorithms' configurations.

One flag a field of every registered configuration
(`rl687.learning.algorithms.ALGORITHMS`): ``--kebab-case`` of its name, typed by
its annotation, its help the field's docstring and its default. A field several
algorithms share is one flag. A new algorithm's fields are flags as soon as it
is registered. `params_of` reads the fields given back from the parsed
arguments; a value that cannot be parsed is a `UsageError`, naming the flag and
what it takes, and the configuration then checks the values parsed.

Generating the flags loads neither gymnasium nor numpy, pandas or numba: the
configurations import them only to check a value, and the docstrings are read
from their source.
"""

from __future__ import annotations

import argparse
import ast
import dataclasses
import functools
import math
import sys
import types
import typing
from dataclasses import dataclass
from typing import Any

from rl687.learning import algorithms as registry

#: Fields whose flag is not the kebab-case of their name.
OPTION_NAMES = {"env_id": "--env"}

#: Fields that must be given on the command line.
REQUIRED = ("env_id",)

#: Scalar field types, as the errors name them.
TYPE_NAMES = {float: "a number", int: "an integer", str: "a string"}

#: The kind of a field of (low, high) pairs, such as ``bounds``, given as ``LOW:HIGH,...``.
PAIRS = "pairs"


class UsageError(Exception):
    """A command-line value that cannot be parsed."""


@dataclass(frozen=True)
class Flag:
    """The command-line flag of one configuration field, across the algorithms that have it."""

    name: str
    """The field's name, and the flag's ``dest``."""
    option: str
    """The flag, ``--kebab-case`` of the name (`OPTION_NAMES` the exceptions)."""
    kind: Any
    """``float``, ``int``, ``str``, ``bool`` or `PAIRS` ((low, high) pairs)."""
    doc: str
    """The field's docstring."""
    defaults: dict[str, Any]
    """The field's default in each algorithm that has it, in registry order."""

    @property
    def takes_list(self) -> bool:
        """Whether ``sweep`` takes a comma-separated list of values for it."""
        return self.kind in TYPE_NAMES and self.name not in REQUIRED

    @property
    def metavar(self) -> str:
        """The flag's value as the help shows it."""
        return self.option.removeprefix("--").replace("-", "_").upper()


@functools.cache
def _module_tree(filename: str) -> ast.Module:
    with open(filename, encoding="utf-8") as f:
        return ast.parse(f.read(), filename)


def field_docs(cls: type) -> dict[str, str]:
    """The attribute docstrings of a dataclass' fields, its bases' included.

    A field's docstring is the string literal on the line after it, as Sphinx
    reads it; Python keeps none at run time, so they are read from the source
    of each class in the method resolution order.
    """
    docs: dict[str, str] = {}
    for klass in reversed(cls.__mro__):
        filename = getattr(sys.modules.get(klass.__module__), "__file__", None)
        if not dataclasses.is_dataclass(klass) or filename is None:
            continue
        for node in _module_tree(filename).body:
            if isinstance(node, ast.ClassDef) and node.name == klass.__name__:
                body = node.body
                for field, after in zip(body, body[1:], strict=False):
                    if (
                        isinstance(field, ast.AnnAssign)
                        and isinstance(field.target, ast.Name)
                        and isinstance(after, ast.Expr)
                        and isinstance(after.value, ast.Constant)
                        and isinstance(after.value.value, str)
                    ):
                        docs[field.target.id] = " ".join(after.value.value.split())
    return docs


def _kind(cls: type, name: str, hint: Any) -> Any:
    """The flag type of field ``name`` annotated ``hint`` (``X | None`` counts as X)."""
    args = typing.get_args(hint)
    if isinstance(hint, types.UnionType) or typing.get_origin(hint) is typing.Union:
        rest = [a for a in args if a is not type(None)]
        hint = rest[0] if len(rest) == 1 else hint
    if hint in (bool, *TYPE_NAMES):
        return hint
    if hint == tuple[tuple[float, float], ...]:
        return PAIRS
    raise TypeError(f"{cls.__name__}.{name}: the command line has no flag type for {hint!r}")


def config_flags() -> list[Flag]:
    """One `Flag` per init field of every registered configuration, in order of appearance."""
    found: dict[str, dict] = {}
    for algo, entry in registry.algorithms().items():
        cls = entry.config
        hints = typing.get_type_hints(cls)
        docs = field_docs(cls)
        for f in dataclasses.fields(cls):
            if not f.init:
                continue
            kind = _kind(cls, f.name, hints[f.name])
            flag = found.setdefault(f.name, {"kind": kind, "docs": [], "defaults": {}})
            if flag["kind"] != kind:
                first, this = (getattr(k, "__name__", k) for k in (flag["kind"], kind))
                raise TypeError(
                    f"field {f.name} is {first} in {next(iter(flag['defaults']))} and {this} "
                    f"in {algo}; one flag cannot parse both"
                )
            doc = docs.get(f.name, "")
            if doc not in flag["docs"]:
                flag["docs"].append(doc)
            default = f.default
            if default is dataclasses.MISSING and f.default_factory is not dataclasses.MISSING:
                default = f.default_factory()
            flag["defaults"][algo] = default
    return [
        Flag(
            name=name,
            option=OPTION_NAMES.get(name, "--" + name.replace("_", "-")),
            kind=v["kind"],
            doc=" / ".join(d for d in v["docs"] if d),
            defaults=v["defaults"],
        )
        for name, v in found.items()
    ]


def _defaults_text(flag: Flag) -> str:
    """``default: X`` if every algorithm has the field with one default; else per algorithm."""
    if flag.name in REQUIRED:
        return "required"
    by_value: dict[str, list[str]] = {}
    for algo, value in flag.defaults.items():
        by_value.setdefault(str(value), []).append(algo)
    if len(by_value) == 1 and len(flag.defaults) == len(registry.ALGORITHMS):
        return f"default: {next(iter(by_value))}"
    return "; ".join(f"{', '.join(algos)}: {value}" for value, algos in by_value.items())


def help_text(flag: Flag) -> str:
    """A flag's help: its field's docstring, then its defaults.

    E.g. ``Step size α > 0. (sarsa: 0.001)``, or ``(default: 500)`` for a field every
    algorithm has with one default.
    """
    doc = flag.doc.replace("``", "")
    if flag.kind == PAIRS:
        doc += " Given as LOW:HIGH pairs separated by commas, one per dimension."
    return f"{doc} ({_defaults_text(flag)})".strip().replace("%", "%%")


def _parse(flag: str, text: str, typ, many: bool):
    parts = [p.strip() for p in text.split(",")] if many else [text.strip()]
    if not many and "," in text:
        raise UsageError(
            f"{flag} takes one value in 'rl687 run' (use 'rl687 sweep' for "
            f"comma-separated lists); got {text!r}"
        )
    values = []
    for p in parts:
        try:
            values.append(typ(p))
        except ValueError:
            raise UsageError(
                f"{flag} must be {TYPE_NAMES[typ]}"
                f"{' or a comma-separated list of them' if many else ''}; "
                f"got {text!r}"
            ) from None
    return values if many else values[0]


def _parse_pairs(flag: str, text: str) -> tuple[tuple[float, float], ...]:
    """``LOW:HIGH,LOW:HIGH,...`` as (low, high) pairs; the configuration checks their count."""
    try:
        pairs = [tuple(float(v) for v in pair.split(":")) for pair in text.split(",")]
    except ValueError:
        pairs = []
    if not pairs or any(len(p) != 2 for p in pairs):
        raise UsageError(
            f"{flag} must be LOW:HIGH pairs separated by commas, one per dimension of the "
            f"observation (e.g. -4.8:4.8,-4:4,-0.418:0.418,-2.5:2.5); got {text!r}"
        )
    return tuple(pairs)


def value_options(flags: list[Flag]) -> set[str]:
    """The options of ``flags`` that take a value (all but booleans), for `attach_dash_values`."""
    return {f.option for f in flags if f.kind is not bool}


def attach_dash_values(argv: list[str], options: set[str]) -> list[str]:
    """Write ``--alpha -1e-3`` as ``--alpha=-1e-3`` for each of ``options``.

    argparse takes a word that starts with ``-`` as a value only when it is a plain
    negative number (-1, -0.5); ``-inf``, ``-1e-3`` or ``-4.8:4.8,...`` it would read
    as an unknown option. Joined to their flag they are values, which the
    configuration then accepts or refuses with its own message.
    """
    out, i = [], 0
    while i < len(argv):
        word = argv[i]
        value = argv[i + 1] if i + 1 < len(argv) else ""
        if word in options and value[:1] == "-" and value[:2] != "--" and value not in ("-", "-h"):
            out.append(f"{word}={value}")
            i += 2
        else:
            out.append(word)
            i += 1
    return out


def _group_title(algos: tuple[str, ...]) -> str:
    if len(algos) == len(registry.ALGORITHMS):
        return "every algorithm"
    titles = " and ".join(registry.ALGORITHMS[a].title for a in algos)
    return f"{titles} (--algo {', '.join(algos)})"


def add_config_flags(p: argparse.ArgumentParser, flags: list[Flag], many: bool) -> None:
    """``--algo`` and ``flags`` on ``p``: one value each (``run``), or lists where marked.

    ``many`` (``sweep``) lets the flags that `Flag.takes_list` take comma-separated
    lists. The required flags go in one group with ``--algo``; the others in a group per
    set of algorithms that have the field, titled by them.
    """
    known = ", ".join(f"{name} ({a.title})" for name, a in registry.ALGORITHMS.items())
    what = p.add_argument_group("algorithm and environment")
    what.add_argument("--algo", required=True, help=f"one of: {known}")
    groups = {}  # the algorithms that have a field -> the help's group of their flags
    for flag in flags:
        if flag.name in REQUIRED:
            what.add_argument(
                flag.option,
                required=True,
                dest=flag.name,
                metavar=flag.metavar,
                help=help_text(flag),
            )
            continue
        algos = tuple(flag.defaults)
        if algos not in groups:
            groups[algos] = p.add_argument_group(_group_title(algos))
        group = groups[algos]
        if flag.kind is bool:
            group.add_argument(
                flag.option,
                dest=flag.name,
                action=argparse.BooleanOptionalAction,
                default=None,
                help=help_text(flag),
            )
        else:
            metavar = f"{flag.metavar},..." if many and flag.takes_list else flag.metavar
            group.add_argument(flag.option, dest=flag.name, metavar=metavar, help=help_text(flag))


#: The most settings ``rl687 sweep`` runs unless ``--max-settings`` allows more: each
#: costs milliseconds of checks, frames and summary, besides its runs, so a sweep of a
#: million settings spends minutes before its first run.
MAX_SETTINGS = 10_000

#: From this many settings on, ``rl687 sweep`` says how many before checking them.
STATE_SETTINGS = 1_000


def sweep_size(params: dict) -> tuple[int, str]:
    """The number of settings of a sweep's ``params`` (`params_of`), and its shape in words.

    >>> sweep_size({"alpha": [0.1, 0.2, 0.3], "n": [1, 2], "gamma": [1.0]})
    (6, '3 alpha × 2 n')
    """
    counts = {k: len(v) for k, v in params.items() if isinstance(v, list)}
    shape = " × ".join(f"{c} {k}" for k, c in counts.items() if c > 1)
    return math.prod(counts.values()), shape or "one setting"


def check_sweep_size(params: dict, limit: int) -> tuple[int, str]:
    """Refuse a sweep of more than ``limit`` settings, in no time; return `sweep_size`.

    Raises
    ------
    UsageError
        With the count, its shape, and how to go past the limit.
    """
    if not isinstance(limit, int) or limit < 1:
        raise UsageError(f"--max-settings must be an integer >= 1; got {limit!r}")
    n, shape = sweep_size(params)
    if n > limit:
        raise UsageError(
            f"the sweep has {n:,} settings ({shape}), more than --max-settings {limit:,}; "
            f"give fewer values, or --max-settings {n} to run them all"
        )
    return n, shape


def params_of(args: argparse.Namespace, flags: list[Flag], many: bool) -> dict:
    """The configuration fields given on the command line, parsed (not yet checked)."""
    params = {}
    for flag in flags:
        value = getattr(args, flag.name)
        if value is None or flag.name in REQUIRED:
            continue
        if flag.kind is bool:
            params[flag.name] = value
        elif flag.kind == PAIRS:
            params[flag.name] = _parse_pairs(flag.option, value)
        else:
            params[flag.name] = _parse(flag.option, value, flag.kind, many and flag.takes_list)
    return params
