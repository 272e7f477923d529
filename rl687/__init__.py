"""rl687: n-step SARSA and one-step actor-critic with Fourier features, batched in numpy.

The names below are loaded when first used (PEP 562), so ``import rl687`` costs
almost nothing: ``rl687 --help`` and ``import rl687.envs.gridworld`` (gymnasium
imports it to make the GridWorld) load neither numba nor pandas.

Importing the package makes ``gymnasium.make("rl687/GridWorld687-v0")`` work, as
gymnasium's environment packages do, without importing gymnasium itself: that
would cost ``rl687 --help`` gymnasium's import and numpy's (about 0.2 s, against
a budget of 0.3 s for the whole command), and gymnasium 1.x loads no plugins from
entry points that could do it instead (0.x's ``gymnasium.envs`` group is gone).
So the 687-GridWorld is registered (`rl687.envs`) as soon as gymnasium is there:
at once if it is imported already, otherwise right after gymnasium's own import
finishes, by `_AfterGymnasium`, a one-shot import hook. A program that never
imports gymnasium pays nothing; one that does finds the id registered.

>>> import gymnasium, rl687
>>> gymnasium.make("rl687/GridWorld687-v0").reset(seed=0)
(0, {'cell': (0, 0)})
"""

from __future__ import annotations

import importlib
import importlib.util
import sys

__version__ = "0.1.0"

#: Where each public name lives: ``rl687.<name>`` is ``<module>.<name>``.
_EXPORTS = {
    "run": "rl687.running.experiment",
    "sweep": "rl687.running.experiment",
    "learned": "rl687.running.experiment",
    "make_config": "rl687.learning.algorithms",
    "SarsaConfig": "rl687.learning.algorithms.sarsa.config",
    "ActorCriticConfig": "rl687.learning.algorithms.actor_critic.config",
    "ConfigError": "rl687.errors",
    "GRIDWORLD_ID": "rl687.envs",
}

__all__ = ["__version__", *_EXPORTS]


def __getattr__(name: str):
    """Import the module that defines ``name`` (a public name or a submodule) on first use."""
    if name in _EXPORTS:
        value = getattr(importlib.import_module(_EXPORTS[name]), name)
    elif not name.startswith("_") and importlib.util.find_spec(f"{__name__}.{name}") is not None:
        value = importlib.import_module(f"{__name__}.{name}")
    else:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    globals()[name] = value  # the next access is a plain lookup
    return value


def __dir__() -> list[str]:
    return sorted({*globals(), *_EXPORTS})


def _register_with_gymnasium() -> None:
    """Register the 687-GridWorld with gymnasium: import `rl687.envs`, which does.

    Inside the import of `rl687.envs` itself (its first line imports gymnasium),
    this finds the package already in ``sys.modules`` and leaves the registering
    to the rest of its body.
    """
    importlib.import_module("rl687.envs")


class _AfterGymnasium:
    """An import hook that registers the 687-GridWorld once gymnasium has been imported.

    First on ``sys.meta_path``, it answers only for ``gymnasium``: it takes the
    spec the other finders give and makes its loader, once gymnasium's module has
    run, take the hook off the path and call `_register_with_gymnasium`. The
    module, its spec and its loader are gymnasium's own; nothing else is changed.
    """

    def find_spec(self, fullname: str, path=None, target=None):
        if fullname != "gymnasium":
            return None
        for finder in sys.meta_path:
            find = getattr(finder, "find_spec", None)
            spec = None if finder is self or find is None else find(fullname, path, target)
            if spec is not None:
                break
        else:
            return None
        loader = spec.loader
        if loader is None or not hasattr(loader, "exec_module"):
            return spec
        exec_module = loader.exec_module

        def exec_then_register(module) -> None:
            exec_module(module)
            del loader.exec_module  # the loader's own method again
            _remove_hook()
            _register_with_gymnasium()

        loader.exec_module = exec_then_register
        return spec


def _is_hook(finder) -> bool:
    """Whether ``finder`` is an `_AfterGymnasium`, of this module or of an earlier load of it."""
    return type(finder).__module__ == __name__ and type(finder).__qualname__ == "_AfterGymnasium"


def _remove_hook() -> None:
    """Take every `_AfterGymnasium` off ``sys.meta_path``."""
    sys.meta_path[:] = [f for f in sys.meta_path if not _is_hook(f)]


if "gymnasium" in sys.modules:
    _register_with_gymnasium()
elif not any(_is_hook(f) for f in sys.meta_path):
    sys.meta_path.insert(0, _AfterGymnasium())
