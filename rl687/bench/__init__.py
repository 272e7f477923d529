"""The benchmark: the engine's workloads against their bounds, cold start, memory bound."""
