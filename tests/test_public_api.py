"""The curated public API: every lazily exported name resolves, and importing a PID does not load scipy.

Oracle: the export tables themselves, and ``sys.modules`` in a fresh interpreter.
"""

import subprocess
import sys

import pytest

import h2loop.controllers
import h2loop.models


@pytest.mark.parametrize("pkg", [h2loop.controllers, h2loop.models], ids=lambda p: p.__name__)
def test_every_export_resolves(pkg):
    for name in pkg.__all__:
        assert getattr(pkg, name) is not None
    with pytest.raises(AttributeError):
        pkg.NoSuchThing  # noqa: B018


def test_pid_import_does_not_load_scipy():
    code = "import sys; from h2loop.controllers import PID; print('scipy.linalg' in sys.modules)"
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert r.stdout.strip() == "False"


def test_functions_are_not_shadowed_by_submodules():
    """``lqr`` is both a function and a submodule's name: the package attribute stays the function."""
    import importlib

    importlib.import_module("h2loop.controllers.lqr")
    from h2loop.controllers import dlqr, lqr

    assert callable(lqr) and callable(dlqr)


def test_import_h2loop_is_cheap_and_float64_either_order():
    """``import h2loop`` does not import JAX; arrays are float64 whether JAX is imported before or after."""
    lazy = "import sys, h2loop; print('jax' in sys.modules)"
    assert subprocess.run([sys.executable, "-c", lazy], capture_output=True, text=True,
                          check=True).stdout.strip() == "False"
    for code in ("import h2loop, jax.numpy as jnp; print(jnp.ones(1).dtype)",
                 "import jax.numpy as jnp, h2loop; print(jnp.ones(1).dtype)",
                 "import h2loop; from h2loop import simulate; import jax.numpy as jnp; print(jnp.ones(1).dtype)"):
        r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
        assert r.stdout.strip() == "float64", code
