"""The CI workflow and the pre-commit hooks, checked offline.

Every workflow file is validated against the GitHub workflow schema
(``check-jsonschema --builtin-schema vendor.github-workflows``) and audited by
``zizmor --offline``; the workflow must run the README's test command, the one
``.ci/run`` runs, and cache results under a key that hashes the code deciding them.
The pre-commit hooks run for real in a scratch repository.
"""

from __future__ import annotations

import fnmatch
import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from rl687.numerics import jit

pytestmark = pytest.mark.site

ROOT = Path(__file__).resolve().parents[1]
BIN = Path(sys.executable).parent
WORKFLOWS = sorted((ROOT / ".github" / "workflows").glob("*.y*ml"))
WORKFLOW = ROOT / ".github" / "workflows" / "report.yml"
PRE_COMMIT_CONFIG = ROOT / ".pre-commit-config.yaml"
FULL_SHA = re.compile(r"^[^@\s]+@[0-9a-f]{40}$")


def _run(*command: str | Path, cwd: Path = ROOT, env: dict | None = None):
    return subprocess.run(
        [str(c) for c in command],
        cwd=cwd,
        env=env,
        stdin=subprocess.DEVNULL,
        capture_output=True,
        text=True,
        check=False,
    )


def _load(path: Path) -> dict:
    data = yaml.safe_load(path.read_text(encoding="utf-8"))
    # YAML 1.1 reads the key `on` as True
    if True in data:
        data["on"] = data.pop(True)
    return data


def _steps(workflow: dict) -> list[tuple[str, dict]]:
    return [(name, step) for name, job in workflow["jobs"].items() for step in job.get("steps", [])]


def _commands(lines: list[str]) -> list[str]:
    """Shell lines without comments, blank lines and the set-up of a script."""
    out = []
    for line in lines:
        command = line.split("#", 1)[0].strip() if not line.startswith("#!") else ""
        if command and not re.match(r"^(set|cd)\b", command):
            out.append(command)
    return out


def readme_test_command() -> str:
    """The test command of the README's quick start (the one line that runs the tests)."""
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    block = re.search(r"## Quick start\s+```bash\n(.*?)```", readme, re.DOTALL)
    assert block, "README.md has no bash block under '## Quick start'"
    tests = [c for c in _commands(block.group(1).splitlines()) if re.search(r"\btest\b", c)]
    assert len(tests) == 1, f"the quick start should name one test command; it has {tests}"
    return tests[0]


# -- every workflow file --------------------------------------------------------------------


def test_there_is_a_workflow() -> None:
    assert WORKFLOW in WORKFLOWS


def test_workflows_match_the_github_schema() -> None:
    result = _run(
        BIN / "check-jsonschema", "--builtin-schema", "vendor.github-workflows", *WORKFLOWS
    )
    assert result.returncode == 0, result.stdout + result.stderr


def test_the_schema_check_catches_a_broken_workflow(tmp_path: Path) -> None:
    broken = tmp_path / "broken.yml"
    # a job without runs-on, and a step that is neither `uses` nor `run`
    broken.write_text("on: push\njobs:\n  test:\n    steps:\n      - name: nothing\n")
    result = _run(BIN / "check-jsonschema", "--builtin-schema", "vendor.github-workflows", broken)
    assert result.returncode != 0, result.stdout


def _zizmor(*paths: Path) -> subprocess.CompletedProcess[str]:
    return _run(
        BIN / "zizmor",
        "--offline",
        "--no-config",
        "--no-progress",
        "--persona",
        "auditor",
        "--format",
        "plain",
        *paths,
    )


def test_workflows_pass_zizmor() -> None:
    result = _zizmor(*WORKFLOWS)
    assert result.returncode == 0, result.stdout + result.stderr
    assert "No findings" in result.stdout, result.stdout


def test_zizmor_catches_an_unsafe_workflow(tmp_path: Path) -> None:
    unsafe = tmp_path / "unsafe.yml"
    unsafe.write_text(
        "on: pull_request_target\n"
        "jobs:\n"
        "  test:\n"
        "    runs-on: ubuntu-24.04\n"
        "    steps:\n"
        "      - uses: some-owner/some-action@v1\n"
        '      - run: echo "${{ github.event.pull_request.title }}"\n'
    )
    result = _zizmor(unsafe)
    assert result.returncode != 0
    for audit in ("unpinned-uses", "template-injection", "excessive-permissions"):
        assert audit in result.stdout, f"zizmor did not report {audit}:\n{result.stdout}"


def test_every_action_is_pinned_to_a_full_commit() -> None:
    for path in WORKFLOWS:
        for job, step in _steps(_load(path)):
            if "uses" in step:
                assert FULL_SHA.match(step["uses"]), f"{path.name}, job {job}: {step['uses']}"


# -- the report's workflow ------------------------------------------------------------------


@pytest.fixture(scope="module")
def workflow() -> dict:
    return _load(WORKFLOW)


def test_workflow_runs_on_push_and_pull_request(workflow: dict) -> None:
    assert {"push", "pull_request"} <= set(workflow["on"])


def test_workflow_runs_the_test_command_of_the_readme_and_ci(workflow: dict) -> None:
    command = readme_test_command()
    ci = _commands((ROOT / ".ci" / "run").read_text(encoding="utf-8").splitlines())
    assert ci == [command], f".ci/run runs {ci}; README.md's test command is {command!r}"
    runs = [step["run"].strip() for _, step in _steps(workflow) if "run" in step]
    assert command in runs, f"the workflow runs {runs}, not {command!r}"


def test_workflow_sets_up_python_with_pip_caching(workflow: dict) -> None:
    setup = [
        s for _, s in _steps(workflow) if s.get("uses", "").startswith("actions/setup-python@")
    ]
    assert len(setup) == 1
    assert str(setup[0]["with"]["python-version"]) == "3.11"
    assert setup[0]["with"]["cache"] == "pip"
    assert setup[0]["with"]["cache-dependency-path"] == "requirements.txt"


def test_workflow_caches_results_under_a_hash_of_the_code(workflow: dict) -> None:
    caches = [s for _, s in _steps(workflow) if s.get("uses", "").startswith("actions/cache@")]
    assert len(caches) == 1
    paths = caches[0]["with"]["path"].split()
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    assert ".rl687-cache" in paths and "`.rl687-cache/`" in readme
    # the compiled loops: rl687.numerics.jit keeps them in the package when it is writable
    compiled = Path(jit.CACHE_DIR)
    if os.access(ROOT / "rl687", os.W_OK):
        relative = compiled.relative_to(ROOT).as_posix()
        assert any(fnmatch.fnmatch(relative, p) for p in paths), (relative, paths)
    key = caches[0]["with"]["key"]
    hashed = re.findall(r"hashFiles\(([^)]*)\)", key)
    assert len(hashed) == 1, key
    patterns = {p.strip().strip("'\"") for p in hashed[0].split(",")}
    assert patterns == {"rl687/**/*.py", "requirements.txt"}, patterns
    assert "restore-keys" not in caches[0]["with"], (
        "a partial key match would restore stale results"
    )


def test_workflow_publishes_the_site_from_the_default_branch_only(workflow: dict) -> None:
    assert workflow["permissions"] == {}, "the workflow grants nothing by default"
    jobs = workflow["jobs"]
    on_default = "github.ref_name == github.event.repository.default_branch"
    for name, job in jobs.items():
        granted = job.get("permissions", {})
        if name == "pages":
            assert granted == {"pages": "write", "id-token": "write"}
            assert on_default in job["if"] and job["needs"] == "test"
            steps = [s["uses"].split("@")[0] for s in job["steps"]]
            assert steps == ["actions/deploy-pages"]
        else:
            assert granted == {"contents": "read"}, f"job {name} asks for {granted}"
    uploads = [s for s in jobs["test"]["steps"] if "upload-pages-artifact" in s.get("uses", "")]
    assert len(uploads) == 1 and uploads[0]["with"]["path"] == "_build/html"
    assert on_default in uploads[0]["if"]
    checkout = [s for s in jobs["test"]["steps"] if "actions/checkout" in s.get("uses", "")]
    assert checkout[0]["with"]["persist-credentials"] is False


def test_workflow_installs_chromium_as_make_test_does(workflow: dict) -> None:
    runs = [step["run"].strip() for _, step in _steps(workflow) if "run" in step]
    assert "sudo make browser" in runs
    assert runs.index("sudo make browser") < runs.index(readme_test_command())


# -- pre-commit -----------------------------------------------------------------------------


def test_pre_commit_config_is_valid() -> None:
    result = _run(BIN / "pre-commit", "validate-config", PRE_COMMIT_CONFIG)
    assert result.returncode == 0, result.stdout + result.stderr


def _hook(hook_id: str) -> dict:
    config = yaml.safe_load(PRE_COMMIT_CONFIG.read_text(encoding="utf-8"))
    hooks = [h for repo in config["repos"] for h in repo["hooks"] if h["id"] == hook_id]
    assert len(hooks) == 1, f"expected one hook {hook_id}"
    return hooks[0]


@pytest.mark.parametrize("path", sorted((ROOT / "notebooks").glob("*.ipynb")), ids=lambda p: p.name)
def test_source_notebook_is_as_the_hook_leaves_it(path: Path, tmp_path: Path) -> None:
    """No outputs, execution counts or stray metadata: stripping changes nothing."""
    nb = json.loads(path.read_text(encoding="utf-8"))
    for cell in nb["cells"]:
        if cell["cell_type"] == "code":
            assert cell["outputs"] == [] and cell["execution_count"] is None, cell["source"][:2]
    copy = tmp_path / path.name
    shutil.copyfile(path, copy)
    entry = _hook("nbstripout")["entry"].split()
    result = _run(BIN / entry[0], *entry[1:], copy)
    assert result.returncode == 0, result.stderr
    assert copy.read_bytes() == path.read_bytes(), f"{path.name} changes when stripped"


def test_pre_commit_hooks_run_offline_and_strip_outputs(tmp_path: Path) -> None:
    repo = tmp_path / "repo"
    # what the hooks look at: the notebooks, and the package (ruff sorts its imports as
    # first-party)
    for folder in ("notebooks", "rl687"):
        shutil.copytree(ROOT / folder, repo / folder, ignore=shutil.ignore_patterns("__pycache__"))
    for name in (".pre-commit-config.yaml", "pyproject.toml"):
        shutil.copyfile(ROOT / name, repo / name)
    env = {
        **os.environ,
        "PATH": f"{BIN}{os.pathsep}{os.environ.get('PATH', '')}",
        "PRE_COMMIT_HOME": str(tmp_path / "pre-commit-home"),
    }
    for command in (["init", "-q"], ["add", "-A"]):
        assert _run("git", *command, cwd=repo, env=env).returncode == 0
    clean = _run(BIN / "pre-commit", "run", "--all-files", cwd=repo, env=env)
    assert clean.returncode == 0, clean.stdout + clean.stderr

    notebook = repo / "notebooks" / "sarsa.ipynb"
    original = notebook.read_bytes()
    nb = json.loads(original)
    code = next(c for c in nb["cells"] if c["cell_type"] == "code")
    code["execution_count"] = 1
    code["outputs"] = [{"name": "stdout", "output_type": "stream", "text": ["a result\n"]}]
    notebook.write_text(json.dumps(nb, indent=1, ensure_ascii=False) + "\n", encoding="utf-8")
    dirty = _run(BIN / "pre-commit", "run", "--all-files", cwd=repo, env=env)
    assert dirty.returncode != 0, "pre-commit accepted a notebook with outputs"
    assert "nbstripout" in dirty.stdout or "strip the outputs" in dirty.stdout, dirty.stdout
    assert notebook.read_bytes() == original, "the hook did not restore the notebook"
