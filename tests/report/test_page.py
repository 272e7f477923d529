"""rl687.report.pages.page: the protocol every report page follows."""

from __future__ import annotations

import json

import nbformat
import pytest
from checks import ROOT

from rl687.errors import ConfigError
from rl687.report.pages.page import Page, fold_parameters


class _Page(Page):
    PARAMETERS = ("a", "b")

    def check(self, params: dict) -> dict:
        if params["a"] < 0:
            raise ConfigError(f"a must be >= 0; got {params['a']!r}")
        return {**params, "b": params["b"] or 2}


def test_a_page_takes_its_parameters_from_the_notebook_and_checks_them() -> None:
    page = _Page.open({"a": 1, "b": None, "other": 3})
    assert page.params == {"a": 1, "b": 2}
    with pytest.raises(ConfigError, match="a must be >= 0"):
        _Page.open({"a": -1, "b": None})
    with pytest.raises(ConfigError, match="parameters cell lacks b"):
        _Page.open({"a": 1})
    with pytest.raises(ConfigError, match="missing: b"):
        _Page({"a": 1})


def _notebook(own: str, injected: str):
    nb = nbformat.v4.new_notebook()
    nb.cells = [
        nbformat.v4.new_markdown_cell("# A page"),
        nbformat.v4.new_code_cell(own, metadata={"tags": ["parameters"]}),
        nbformat.v4.new_code_cell(injected, metadata={"tags": ["injected-parameters"]}),
        nbformat.v4.new_code_cell("page = Page.open(globals())"),
    ]
    return nb


def test_the_injected_values_replace_the_defaults_in_the_one_parameters_cell() -> None:
    own = (
        'env_id = "CartPole-v1"  # gymnasium id\n'
        "# a comment line stays\n"
        "alphas = [\n    0.1,\n    0.2,\n]\n"
        "runs = None  # runs per setting"
    )
    nb = _notebook(own, '# Parameters\nenv_id = "Acrobot-v1"\nalphas = [0.5]\nextra = 3\n')
    assert fold_parameters(nb)
    assert nb.cells[1].source == (
        'env_id = "Acrobot-v1"  # gymnasium id\n'
        "# a comment line stays\n"
        "alphas = [0.5]\n"
        "runs = None  # runs per setting\n"
        "extra = 3"
    )
    assert nb.cells[2].metadata["tags"] == ["injected-parameters", "remove-cell"]
    assert nb.cells[3].metadata.get("tags", []) == []
    # run again, the notebook's values still run: papermill's cell, hidden, is last
    exec(nb.cells[1].source + "\n" + nb.cells[2].source, scope := {})
    assert scope["env_id"] == "Acrobot-v1" and scope["alphas"] == [0.5]


def test_a_notebook_without_injected_values_is_left_as_it_is() -> None:
    nb = _notebook("gamma = 0.9  # γ", "")
    nb.cells.pop(2)
    before = json.dumps(nb)
    assert not fold_parameters(nb) and json.dumps(nb) == before


def test_every_page_notebook_opens_its_page_in_the_cell_after_its_parameters() -> None:
    # the plot setup and the parameters' check are that one call; no notebook repeats them
    for path in sorted((ROOT / "notebooks").glob("*.ipynb")):
        if path.name == "audit.ipynb":
            continue
        code = [c for c in nbformat.read(path, as_version=4).cells if c.cell_type == "code"]
        sources = "\n".join(c.source for c in code)
        assert "%matplotlib" not in sources and "rcParams" not in sources, path.name
        assert "figure_formats" not in sources, path.name
        opening = [c for c in code if ".open(globals()" in c.source]
        assert len(opening) == 1, path.name
        after = [c for c in code if "remove-input" not in c.metadata.get("tags", [])]
        # the algorithm pages' study text (a hidden cell of no output) may sit between
        assert after[1] is opening[0], path.name


def test_a_value_papermill_gives_for_a_name_the_parameters_cell_lacks_is_refused() -> None:
    inputs = ["", "a = 1  # the first\nb = None", "# Parameters\nalpha = 0.5\nbb = 3\n"]
    with pytest.raises(ConfigError) as err:
        _Page.open({"a": 1, "b": None, "In": inputs})
    assert str(err.value) == (
        "the notebook has no parameter alpha, bb (did you mean b?); its parameters: a, b"
    )
    inputs[2] = "# Parameters\na = 2\n"  # a name the cell has: taken
    assert _Page.open({"a": 2, "b": None, "In": inputs}).params == {"a": 2, "b": 2}
    assert _Page.open({"a": 2, "b": None, "In": inputs[:2]}).params == {"a": 2, "b": 2}


PAPERMILL = [
    (["-p", "runs", "-1"], "ConfigError: runs must be an integer >= 1; got -1"),
    (
        ["-p", "alhpa", "0.01"],
        "ConfigError: the notebook has no parameter alhpa (did you mean alpha?); "
        "its parameters: env_id, alpha, n,",
    ),
]


@pytest.mark.notebook
@pytest.mark.parametrize("given,line", PAPERMILL)
def test_the_papermill_route_refuses_a_bad_or_unknown_parameter_in_one_line(
    tmp_path, given, line
) -> None:
    import os
    import subprocess
    import sys

    papermill = os.path.join(os.path.dirname(sys.executable), "papermill")
    proc = subprocess.run(
        [papermill, "notebooks/sarsa.ipynb", str(tmp_path / "out.ipynb"), *given],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=300,
    )
    said = proc.stdout + proc.stderr
    assert proc.returncode != 0
    assert line in said
    # the notebook's own part is the one line: no frame of the library's checks under it
    cell = said.split('Exception encountered at "In [')[1]
    assert cell.strip().count("\n") == 1 and "rl687/" not in cell, cell
    assert len(said.splitlines()) < 45
