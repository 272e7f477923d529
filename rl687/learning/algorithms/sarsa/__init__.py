"""n-step SARSA (Sutton & Barto, 2018, §10.2)."""
