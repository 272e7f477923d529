"""Running experiments: the public API, results cache, pools, Dask, budgets, progress, warm-up."""
