"""rl687.running.keys: a results-cache key changes with each field of a configuration."""

import rl687
from rl687.running.keys import config_key


def test_the_cache_key_covers_every_field():
    a = rl687.make_config("sarsa", alpha=0.01)
    assert config_key(a) != config_key(a.replace(alpha=0.02))
    assert config_key(a) != config_key(a.replace(seed=1))
    assert config_key(a) == config_key(rl687.make_config("sarsa", alpha=0.01))
