"""The bicycle's fuzzy-PID speed loop (controllers/pas_fuzzy.py).

Oracles: at the medium gain (the scheduler's output 0.5) the law reduces to the PAS/PI of ebike.md (PasPI), step
for step; the scheduler is seed 001's 25-rule FIS (its value checked against the FIS evaluated directly).
"""

import equinox as eqx
import jax.numpy as jnp
import numpy as np
import pytest

from h2loop import params
from h2loop.controllers.fuzzy_pid import kp_scheduler
from h2loop.controllers.pas_fuzzy import PasFuzzyPID
from h2loop.controllers.pas_pi import PasPI
from h2loop.core.declare import make

PS = params.load("ethanol_bicycle")


class _Half(eqx.Module):
    inputs: tuple = ("error", "power")
    input_names: tuple = ("error", "power")

    def __call__(self, e, p):
        return 0.5 + 0.0 * e


def _samples(n=40, seed=0):
    rng = np.random.default_rng(seed)
    for _ in range(n):
        yield {"speed": jnp.asarray(rng.uniform(0, 12)), "crank angle": jnp.asarray(rng.uniform(0, 6.3)),
               "stack voltage": jnp.asarray(rng.uniform(20, 36)), "stack power": jnp.asarray(rng.uniform(0, 900))}


def test_medium_gain_is_the_pas_pi():
    pi = make(PasPI, PS, "controller", derate="PAS derate")
    fz = make(PasFuzzyPID, PS, "controller", derate="PAS derate", fis=_Half())
    s_pi, s_fz = pi.init(pi.params), fz.init(fz.params)
    for y in _samples():
        r = {"PAS derate": jnp.asarray(0.9)}
        o1, s_pi = pi.step(0.0, y, r, s_pi, pi.params)
        o2, s_fz = fz.step(0.0, y, r, s_fz, fz.params)
        assert float(o2["converter ratio"]) == pytest.approx(float(o1["converter ratio"]), rel=1e-12, abs=1e-15)
        assert float(o2["speed demand"]) == pytest.approx(float(o1["speed demand"]), rel=1e-12)


def test_gain_follows_seed_001_scheduler():
    fz = make(PasFuzzyPID, PS, "controller", derate="PAS derate")
    p = fz.params
    y = {"speed": jnp.asarray(9.69), "crank angle": jnp.asarray(0.0), "stack voltage": jnp.asarray(30.0),
         "stack power": jnp.asarray(400.0)}
    out, _ = fz.step(0.0, y, {"PAS derate": jnp.asarray(1.0)}, fz.init(p), p)
    e_scale = (p["u_max"] - p["nominal_ratio"]) / p["kp"]
    kn = float(kp_scheduler()(0.5 / e_scale, 400.0 / 1526.0))
    assert float(out["speed demand"]) == pytest.approx(1.0 + 2 * 0.8 * kn * 0.5, rel=1e-9)


def test_bad_power_scale_is_refused():
    from h2loop.core.errors import ParameterError

    with pytest.raises(ParameterError, match="power_scale"):
        PasFuzzyPID({**make(PasPI, PS, "controller").params, "p_scale": -1.0})
