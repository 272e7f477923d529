"""Sarsa(λ) with accumulating traces (Sutton & Barto, 2018, §12.7)."""
