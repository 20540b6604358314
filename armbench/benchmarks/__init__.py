"""armbench.benchmarks."""
