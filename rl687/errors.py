"""The errors rl687 raises for input it cannot accept."""


class ConfigError(ValueError):
    """A parameter outside what is allowed; the message names the parameter.

    In IPython (a notebook's kernel, and so papermill's route) it is shown as its one
    line, ``ConfigError: <message>``, not under the traceback of the library's checks,
    which says nothing more to whoever gave the value (``%tb`` still shows it).
    """

    def _render_traceback_(self) -> list[str]:
        return [f"{type(self).__name__}: {self}"]
