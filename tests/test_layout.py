"""The tests mirror the package: ``tests/<folder>/test_<module>.py`` for ``rl687/<folder>/``.

pytest's default import mode imports each test file by its name, from its folder
put on ``sys.path`` (no folder of tests is a package), so no two test files may
share a name; ``checks.py`` and ``conftest.py`` at the top are shared by all.
"""

from __future__ import annotations

from pathlib import Path

import rl687

TESTS = Path(__file__).resolve().parent
PACKAGE = Path(rl687.__file__).parent


def test_each_folder_of_the_package_has_a_folder_of_tests_and_no_other():
    subpackages = {p.name for p in PACKAGE.iterdir() if (p / "__init__.py").is_file()}
    tested = {p.parent.name for p in TESTS.glob("*/test_*.py")}
    assert tested == subpackages
    assert not list(TESTS.glob("*/*/test_*.py"))  # one level, as the layers are


def test_no_two_test_files_share_a_name_and_no_test_folder_is_a_package():
    names = [p.name for p in TESTS.rglob("test_*.py")]
    assert len(names) == len(set(names)), sorted(n for n in names if names.count(n) > 1)
    folders = {p.parent for p in TESTS.rglob("test_*.py")}
    assert not [f for f in folders if (f / "__init__.py").exists()]
