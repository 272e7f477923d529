"""Progress of a computation, on standard error: a tqdm bar on a terminal, plain lines otherwise.

The library shows none by default (notebooks stay free of it); the command line
passes a `Progress` to `rl687.running.compute.compute`.
"""

from __future__ import annotations

import sys
import time
from typing import TextIO

#: Seconds between two plain progress lines when standard error is not a terminal.
EVERY = 10.0

#: Work expected to take longer than this many seconds is announced with its estimate.
ANNOUNCE_OVER = 60.0


def _duration(seconds: float) -> str:
    if seconds < 90:
        return f"{seconds:.0f} s"
    if seconds < 5400:
        return f"{seconds / 60:.0f} min"
    return f"{seconds / 3600:.1f} h"


class Progress:
    """Tells how a computation goes: runs done, environment steps per second, time left.

    Parameters
    ----------
    stream : file, optional
        Where to write (default: standard error).
    bar : bool, optional
        A tqdm bar (default: when ``stream`` is a terminal) or plain lines.
    every : float
        Seconds between two plain lines.
    """

    def __init__(
        self, stream: TextIO | None = None, bar: bool | None = None, every: float = EVERY
    ) -> None:
        self.stream = stream or sys.stderr
        self.bar = self.stream.isatty() if bar is None else bar
        self.every = every
        self._tqdm = None
        self.total = self.done = self.steps = 0
        self._start = self._last = time.monotonic()

    def say(self, text: str) -> None:
        """Write one line, above the bar if there is one."""
        if self._tqdm is not None:
            self._tqdm.write(f"rl687: {text}", file=self.stream)
        else:  # the line and its newline in one write: an interrupt cannot split them
            self.stream.write(f"rl687: {text}\n")
            self.stream.flush()

    def start(
        self,
        settings: int,
        settings_cached: int,
        runs: int,
        runs_cached: int,
        estimate: float | None = None,
        workers: int = 1,
        at_most: bool = True,
    ) -> None:
        """Begin: say what came from the cache; ``runs - runs_cached`` runs are left to do.

        ``estimate`` is the seconds they are expected to take on ``workers``
        workers: said when it is more than `ANNOUNCE_OVER`, then replaced by what the
        finished runs measure. ``at_most``: it is a bound, every episode at its time
        limit (`rl687.running.compute.expected_seconds`); else it is priced from the
        episode lengths and the engine's speed seen before (`rl687.running.rates`).
        """
        self.total = runs - runs_cached
        if runs_cached:
            self.say(
                f"taken from the cache: {runs_cached} of {runs} runs "
                f"({settings_cached} of {settings} settings complete)"
            )
        if self.total and estimate is not None and estimate > ANNOUNCE_OVER:
            on = f"{workers} worker{'s' if workers != 1 else ''}"
            how = (
                f"up to about {_duration(estimate)} on {on} (each episode counted at its time "
                "limit)"
                if at_most
                else f"about {_duration(estimate)} on {on} (from the episode lengths and the "
                "engine's speed seen before)"
            )
            self.say(f"{self.total} runs to compute: {how}; Ctrl-C keeps the finished runs")
        if self.total and self.bar:
            from tqdm import tqdm

            self._tqdm = tqdm(total=self.total, unit="run", file=self.stream, dynamic_ncols=True)
        self._start = self._last = time.monotonic()

    def update(self, runs: int, steps: int) -> None:
        """``runs`` more runs are done, having taken ``steps`` environment steps."""
        self.done += runs
        self.steps += steps
        now = time.monotonic()
        rate = self.steps / max(now - self._start, 1e-9)
        left = (now - self._start) / max(self.done, 1) * (self.total - self.done)
        if self._tqdm is not None:
            self._tqdm.set_postfix_str(
                f"{rate:,.0f} steps/s, about {_duration(left)} left", refresh=False
            )
            self._tqdm.update(runs)
        elif now - self._last >= self.every and self.done < self.total:
            self._last = now
            self.say(
                f"{self.done} of {self.total} runs done, {rate:,.0f} steps/s, "
                f"about {_duration(left)} left"
            )

    def close(self) -> None:
        """End the bar, if any."""
        if self._tqdm is not None:
            self._tqdm.close()
            self._tqdm = None
