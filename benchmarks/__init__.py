"""h2loop's benchmarks: workloads with their baselines run in the same process (``python -m benchmarks``)."""
