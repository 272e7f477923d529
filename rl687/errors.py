"""The errors rl687 raises for input it cannot accept."""


class ConfigError(ValueError):
    """A parameter outside what is allowed; the message names the parameter."""
