"""rl687.errors: a ConfigError is its one line where IPython shows it."""

from __future__ import annotations

from rl687.errors import ConfigError


def test_ipython_shows_a_config_error_as_its_one_line(capsys):
    from IPython.core.interactiveshell import InteractiveShell

    shell = InteractiveShell.instance(colors="nocolor")
    try:
        result = shell.run_cell("from rl687 import make_config\nmake_config('sarsa', runs=-1)")
    finally:
        InteractiveShell.clear_instance()
    assert isinstance(result.error_in_exec, ConfigError)
    shown = capsys.readouterr()
    said = (shown.out + shown.err).strip()
    assert said == "ConfigError: runs must be an integer >= 1; got -1", said
