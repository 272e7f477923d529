"""Both caches are keyed by the code that decides results, and by nothing else."""

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import rl687
from rl687 import provenance

PACKAGE = Path(rl687.__file__).parent


def _digest_of(package_root: Path) -> str:
    code = "import rl687.provenance as p; print(p.digest())"
    out = subprocess.run(
        [sys.executable, "-c", code],
        cwd=package_root,
        env={"PYTHONPATH": str(package_root), "PATH": "/usr/bin:/bin"},
        capture_output=True,
        text=True,
        check=True,
    )
    return out.stdout.strip()


@pytest.fixture
def package_copy(tmp_path):
    shutil.copytree(PACKAGE, tmp_path / "rl687", ignore=shutil.ignore_patterns("__pycache__"))
    return tmp_path


@pytest.mark.parametrize(
    "name",
    [
        "report/figures.py",
        "report/tables.py",
        "cli/commands.py",
        "report/build.py",
        "learning/algorithms/sarsa/page.py",
        "report/pages/common.py",
        "study/judging.py",
        "report/pages/audit.py",
    ],
)
def test_editing_what_only_shows_results_keeps_the_digest(package_copy, name):
    assert (package_copy / "rl687" / name).is_file()
    before = _digest_of(package_copy)
    with open(package_copy / "rl687" / name, "a") as f:
        f.write("\n# a comment\n")
    assert _digest_of(package_copy) == before


@pytest.mark.parametrize(
    "name",
    [
        "numerics/formulas.py",
        "numerics/jit.py",
        "numerics/simd.py",
        "learning/features.py",
        "learning/engine/lanes.py",
        "learning/algorithms/sarsa/lanes.py",
        "envs/batched/cartpole.py",
    ],
)
def test_editing_what_decides_results_changes_the_digest(package_copy, name):
    assert (package_copy / "rl687" / name).is_file()
    before = _digest_of(package_copy)
    with open(package_copy / "rl687" / name, "a") as f:
        f.write("\n# a comment\n")
    assert _digest_of(package_copy) != before


def test_every_algorithm_folder_decides_results():
    files = {f.relative_to(PACKAGE).as_posix() for f in provenance.result_files()}
    for algo in ("sarsa", "actor_critic"):
        assert {
            f"learning/algorithms/{algo}/lanes.py",
            f"learning/algorithms/{algo}/reference.py",
        } <= files


def test_the_compiled_code_cache_and_the_results_cache_share_the_digest():
    from rl687.numerics import jit
    from rl687.running import keys

    assert provenance.digest() in Path(jit.CACHE_DIR).name
    assert keys.code_digest() == provenance.digest()
