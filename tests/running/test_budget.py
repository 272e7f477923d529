"""rl687.running.budget: a request that cannot fit in memory is refused, naming its
parameter, before any work."""

from __future__ import annotations

import pandas as pd
import pytest
from checks import RUN

from rl687.cli.commands import main


@pytest.mark.parametrize(
    "args,name",
    [
        (["--episodes", "1000000000000"], "episodes"),
        (["--runs", "1000000000", "--episodes", "1"], "runs"),
        (["--n", "1000000000", "--episodes", "3"], "n"),
    ],
)
def test_a_request_that_cannot_fit_is_refused_naming_the_parameter(cache_path, capsys, args, name):
    assert main([*RUN, *args]) == 2
    err = capsys.readouterr().err
    assert f"error: {name} must be smaller" in err and "of memory" in err and "available" in err


def test_a_request_that_fits_is_accepted(tmp_path, cache_path):
    out = tmp_path / "many.csv"
    assert main([*RUN, "--runs", "300", "--episodes", "1", "--no-cache", "--out", str(out)]) == 0
    assert len(pd.read_csv(out)) == 300
