"""Shared test setup: float64 JAX (via importing h2loop) and a non-interactive matplotlib backend."""

import matplotlib

matplotlib.use("Agg")

import h2loop  # noqa: E402,F401  (enables jax_enable_x64 before any test builds arrays)


def pytest_sessionfinish(session):
    """Free JAX's compiled programs and buffers before a pytest-xdist worker reports that it has finished.

    Otherwise the worker's last garbage collection (pytest's unraisable-exception cleanup, after it reported)
    runs JAX's collection callback over every executable of the session; when that takes more than 5 s,
    execnet interrupts the worker with SIGINT and ``make test`` ends with a KeyboardInterrupt traceback from
    ``_xla_gc_callback``.
    """
    import gc

    import jax

    jax.clear_caches()
    gc.collect()
