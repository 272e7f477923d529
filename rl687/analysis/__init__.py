"""Analysis: statistics over runs, measures of a learning curve, dynamic programming."""
