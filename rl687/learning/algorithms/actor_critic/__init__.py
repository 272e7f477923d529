"""One-step actor-critic (Sutton & Barto, 2018, §13.5)."""
