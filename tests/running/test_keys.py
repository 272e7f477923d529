"""rl687.running.keys: a results-cache key changes with each field of a configuration."""

import rl687
from rl687.running.keys import config_key


def test_the_cache_key_covers_every_field():
    a = rl687.make_config("sarsa", alpha=0.01)
    assert config_key(a) != config_key(a.replace(alpha=0.02))
    assert config_key(a) != config_key(a.replace(seed=1))
    assert config_key(a) == config_key(rl687.make_config("sarsa", alpha=0.01))


def test_minus_zero_and_zero_are_one_setting():
    from rl687.running.keys import run_key, setting_key

    zero = rl687.make_config("sarsa", gamma=0.0, epsilon_min=0.0)
    minus = rl687.make_config("sarsa", gamma=-0.0, epsilon_min=-0.0)
    assert setting_key(minus) == setting_key(zero) and config_key(minus) == config_key(zero)
    assert run_key(minus, 3) == run_key(zero, 3)


def test_the_keys_of_settings_without_minus_zero_are_those_they_were():
    # written down before −0 was read as 0: the pages' runs are read back under these keys
    a = rl687.make_config("sarsa", alpha=0.01)
    b = rl687.make_config("actor-critic", env_id="Acrobot-v1", gamma=0.0, order=2)
    c = rl687.make_config("sarsa", epsilon_decay=0, bounds=((-4.8, 4.8), (-4, 4), (-1, 1), (0, 1)))
    assert [config_key(a), config_key(b), config_key(c)] == KEYS


KEYS = ["21bd7cdf38c4f6a34cd7f669", "86282df75efe3ed9daf39877", "816b673c26a35a054ac2b781"]
