"""The package's layers: imports point one way; the top level and the help load nothing heavy.

And ``import rl687`` registers the 687-GridWorld with gymnasium whenever gymnasium is imported.
"""

from __future__ import annotations

import importlib
import json
import pkgutil
import re
import subprocess
import sys
import tomllib
from pathlib import Path

import grimp
import numpy as np
import pytest

import rl687
from rl687.learning.features import FourierBasis, TabularFeatures, make_features, step_sizes

ROOT = Path(__file__).resolve().parents[1]
BIN = Path(sys.executable).parent  # the console scripts beside the interpreter (.venv/bin)

#: Libraries that take a noticeable time to import.
HEAVY = ("gymnasium", "numpy", "numba", "pandas", "scipy", "matplotlib")


def _loaded_after(code: str) -> set[str]:
    """The top-level packages in ``sys.modules`` after ``code`` runs in a fresh interpreter."""
    script = f"{code}\nimport json, sys\nprint(json.dumps(sorted(sys.modules)))"
    proc = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, timeout=120, cwd=ROOT
    )
    assert proc.returncode == 0, proc.stderr
    return {m.split(".")[0] for m in json.loads(proc.stdout.splitlines()[-1])}


def test_import_rl687_loads_nothing_heavy():
    assert not _loaded_after("import rl687") & set(HEAVY)


@pytest.mark.parametrize(
    "code",
    [
        "import rl687.envs.gridworld",
        "import gymnasium as gym, rl687; gym.make(rl687.GRIDWORLD_ID).reset(seed=0)",
    ],
)
def test_the_gridworld_loads_neither_numba_nor_pandas(code):
    loaded = _loaded_after(code)
    assert "gymnasium" in loaded  # the check below is not vacuous
    assert not loaded & {"numba", "pandas"}


@pytest.mark.parametrize(
    "argv", [["--help"], ["run", "--help"], ["sweep", "--help"], ["--version"], []]
)
def test_the_help_loads_nothing_heavy(argv):
    code = (
        "import contextlib, io, rl687.cli.commands\n"
        "rl687.cli.commands.build_parser()\n"
        "with contextlib.suppress(SystemExit), contextlib.redirect_stdout(io.StringIO()), "
        "contextlib.redirect_stderr(io.StringIO()):\n"
        f"    rl687.cli.commands.main({argv!r})"
    )
    loaded = _loaded_after(code)
    assert "rl687" in loaded
    assert not loaded & set(HEAVY)


def test_the_public_names_are_there_and_listed():
    for name in rl687.__all__:
        assert getattr(rl687, name) is not None
        assert name in dir(rl687)
    assert rl687.make_config("sarsa").algo == "sarsa"
    assert rl687.SarsaConfig is rl687.make_config("sarsa").__class__
    assert rl687.provenance is sys.modules["rl687.provenance"]  # a submodule, on first use
    with pytest.raises(AttributeError, match="no attribute 'no_such_name'"):
        rl687.no_such_name  # noqa: B018


@pytest.mark.parametrize(
    "imports",
    [
        "import rl687, gymnasium",  # gymnasium imported after the package: the hook registers
        "import gymnasium, rl687",  # gymnasium there already: the package registers at once
        "import rl687.envs.gridworld, gymnasium",
        "import rl687.cli.commands, gymnasium.envs.registration",
    ],
)
def test_importing_rl687_makes_the_gridworld_known_to_gymnasium(imports):
    code = (
        f"{imports}\n"
        "import sys, gymnasium\n"
        "env = gymnasium.make('rl687/GridWorld687-v0')\n"
        "assert env.reset(seed=0)[0] == 0\n"
        "assert type(gymnasium.__spec__.loader).__module__.startswith('_frozen_importlib')\n"
        "print(sorted(type(f).__name__ for f in sys.meta_path if 'Gymnasium' in type(f).__name__))"
    )
    proc = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=120, cwd=ROOT
    )
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == "[]"  # the hook took itself off the import path


def test_without_rl687_gymnasium_knows_no_rl687_namespace():
    """The registering above is the package's doing: gymnasium alone does not know the id."""
    code = (
        "import gymnasium\n"
        "try:\n"
        "    gymnasium.make('rl687/GridWorld687-v0')\n"
        "except gymnasium.error.NamespaceNotFound:\n"
        "    print('not found')"
    )
    proc = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=120, cwd=ROOT
    )
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == "not found"


def test_import_rl687_waits_for_gymnasium_with_one_hook():
    loaded = _loaded_after(
        "import rl687, importlib, sys\n"
        "importlib.reload(rl687)\n"
        "hooks = [f for f in sys.meta_path if type(f).__name__ == '_AfterGymnasium']\n"
        "assert hooks == [sys.meta_path[0]], sys.meta_path"
    )
    assert not loaded & set(HEAVY)  # waiting costs no import


def test_the_import_contracts_are_kept():
    """The layers and acyclicity contracts of pyproject.toml, checked by import-linter."""
    proc = subprocess.run(
        [str(BIN / "lint-imports"), "--no-cache"],
        capture_output=True,
        text=True,
        timeout=300,
        cwd=ROOT,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert re.search(r"Contracts: [1-9]\d* kept, 0 broken", proc.stdout), proc.stdout


def _contracts() -> list[dict]:
    with open(ROOT / "pyproject.toml", "rb") as f:
        return tomllib.load(f)["tool"]["importlinter"]["contracts"]


def test_no_import_is_ignored_and_every_folder_has_its_layers():
    """Each package of rl687 lists every module of its own in a layers contract, so a new
    module cannot sit outside the layers; an algorithm's folder is one module of them."""
    contracts = _contracts()
    assert not any(c.get("ignore_imports") for c in contracts)
    layered = {
        name.strip()
        for c in contracts
        if c["type"] == "layers"
        for line in c["layers"]
        for name in re.split(r"[|:]", line)
    }
    graph = grimp.build_graph("rl687")
    packages = [
        m
        for m in graph.modules
        if graph.find_children(m) and not m.startswith("rl687.learning.algorithms.")
    ]
    assert "rl687.report.pages" in packages  # the check below is not vacuous
    # a folder whose children a wildcard contract covers (every algorithm's folder) needs
    # no list of them
    covered = {
        m.removesuffix(".*") for c in contracts for m in c.get("modules", ()) if m.endswith(".*")
    }
    assert "rl687.learning.algorithms" in covered
    for package in packages:
        if package not in covered:
            assert graph.find_children(package) <= layered, package


def test_configurations_and_errors_never_import_the_package_root():
    graph = grimp.build_graph("rl687")
    lower = [
        "rl687.errors",
        "rl687.learning.config",
        "rl687.learning.algorithms",
        "rl687.learning.features",
        "rl687.envs",
    ]
    for module in lower:
        for m in {module, *graph.find_descendants(module)}:
            assert not graph.direct_import_exists(importer=m, imported="rl687"), m
    # and the configurations import nothing of the package but the checks and the errors
    for algo in ("sarsa", "actor_critic"):
        config = f"rl687.learning.algorithms.{algo}.config"
        assert graph.find_modules_directly_imported_by(config) <= {"rl687.learning.config"}
    assert graph.find_modules_directly_imported_by("rl687.learning.config") <= {
        "rl687.errors",
        "rl687.envs",
        "rl687.envs.specs",  # the environments' declarations, asked when a value is checked
    }


def test_tabular_features_keep_the_basis_they_were_computed_from():
    import gymnasium as gym

    onehot = TabularFeatures(np.eye(3))
    assert onehot.basis is None
    np.testing.assert_array_equal(step_sizes(onehot, 0.5, scaled=True), np.full(3, 0.5))
    env = gym.make(rl687.GRIDWORLD_ID)
    config = rl687.make_config("sarsa", env_id=rl687.GRIDWORLD_ID, order=2)
    grid = make_features(config, env.observation_space)
    assert isinstance(grid, TabularFeatures) and isinstance(grid.basis, FourierBasis)
    np.testing.assert_array_equal(
        step_sizes(grid, 0.1, scaled=True), grid.basis.step_sizes(0.1, scaled=True)
    )
    assert step_sizes(grid, 0.1, scaled=True)[-1] == pytest.approx(0.1 / np.sqrt(8))


def test_pytest_runs_the_examples_in_the_packages_docstrings():
    options = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["pytest"]
    assert "rl687" in options["ini_options"]["testpaths"]
    assert "--doctest-modules" in options["ini_options"]["addopts"].split()


def test_every_module_of_the_package_imports_for_its_examples():
    """What ``--doctest-modules`` collects: every module but ``__main__`` (pytest skips it)."""
    names = [m.name for m in pkgutil.walk_packages(rl687.__path__, "rl687.")]
    assert len(names) > 50  # the walk found the package
    for name in names:
        if name != "rl687.__main__":
            importlib.import_module(name)
