"""The benchmark: the engine's workloads against their bounds, cold start, memory bound.

`workloads` (what each workload runs), `bound` (the floor's and the learning's
compiled runs), `timing` (the timers), `table` (``rl687 bench``'s table),
`scaling` (the performance page's studies), `coldstart` and `membound`. The
report's cost, workload (d), is the report's (`rl687.report.cost`).
"""
