"""Learning: configurations, features, episodes, the lane engine and the algorithms."""
