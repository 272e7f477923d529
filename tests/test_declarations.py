"""No code above an algorithm's or an environment's folder knows it by name.

The source of the package is read as Python (its syntax tree, not its text): a
string that is an algorithm's name or a declared environment's id, or a comparison
with the GridWorld's id, is allowed only in that algorithm's folder and the
registry (``rl687/learning/algorithms/``), the environments' folder
(``rl687/envs/``), and the benchmark's one list of workloads
(``rl687/bench/workloads.py``), and the study's folder (``rl687/study/cmpsci687/``:
its data, and the facts of its environments its claims read).

`NOT_YET` lists, site by site, what is still known by name: each entry is a debt
with its reason, and the test fails as soon as a site is added or one is paid
without its entry going, so that the list stays the truth.
"""

from __future__ import annotations

import ast
from collections import Counter
from pathlib import Path

from checks import ROOT

from rl687.envs import specs
from rl687.learning import algorithms as registry

PACKAGE = ROOT / "rl687"

ALLOWED = (
    "rl687/learning/algorithms/",
    "rl687/envs/",
    "rl687/bench/workloads.py",
    "rl687/study/cmpsci687/",
)

#: What is still known by name, by module: how many sites. Each needs its declaration.
NOT_YET = {
    # the configuration's default environment, which the command line's help shows
    # without importing gymnasium (the declarations import it)
    "rl687/learning/config.py": 1,
}


def _names() -> set[str]:
    return set(registry.ALGORITHMS) | {spec.id for spec in specs.declared()}


def _sites(path: Path, names: set[str]) -> list[int]:
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    lines = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Constant) and isinstance(node.value, str) and node.value in names:
            lines.append(node.lineno)
        elif isinstance(node, ast.Compare):
            sides = [node.left, *node.comparators]
            for side in sides:
                name = side.id if isinstance(side, ast.Name) else getattr(side, "attr", None)
                if name == "GRIDWORLD_ID":
                    lines.append(node.lineno)
    return lines


def found() -> dict[str, int]:
    names, out = _names(), Counter()
    for path in sorted(PACKAGE.rglob("*.py")):
        rel = path.relative_to(ROOT).as_posix()
        if rel.startswith(ALLOWED):
            continue
        out[rel] += len(_sites(path, names))
    return {k: v for k, v in out.items() if v}


def test_no_module_above_the_declarations_knows_an_algorithm_or_environment_by_name() -> None:
    assert found() == NOT_YET


def test_the_scan_sees_a_name_a_literal_id_and_a_comparison(tmp_path) -> None:
    source = tmp_path / "m.py"
    source.write_text(
        'if config.algo == "sarsa":\n    pass\n'
        'x = {"Acrobot-v1": 1}\n'
        "ok = env_id != GRIDWORLD_ID\n"
        'not_one = "sarsa is an algorithm"\n',
        encoding="utf-8",
    )
    assert sorted(_sites(source, _names())) == [1, 3, 4]
