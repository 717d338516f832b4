"""Shared test setup: float64 JAX (via importing h2loop) and a non-interactive matplotlib backend."""

import matplotlib

matplotlib.use("Agg")

import h2loop  # noqa: E402,F401  (enables jax_enable_x64 before any test builds arrays)
