"""PairingPI: the garcia2012 study's one controller for all five pairings.

Oracle: :class:`~h2loop.controllers.DecentralizedPI` as :func:`h2loop.systems.reformer.make_controller` builds it
for each of Table 1's structures (spec §15), with the engine's routing of a signal to an input no controller
writes: tick by tick, PairingPI must give the same inputs bit for bit.
"""

import jax
import numpy as np
import pytest

from h2loop import params
from h2loop.models.reformer.reactor import INPUTS
from h2loop.studies.garcia2012.pairing import PairingPI, open_loop_params, pairing_params
from h2loop.systems import reformer as ref

NAMES = [v.name for v in INPUTS]


def _ticks(n, u_nom, seed):
    """Measurements, references and input signals for ``n`` ticks; errors big enough to hit the limits."""
    rng = np.random.default_rng(seed)
    for _ in range(n):
        y = {"F_H2": rng.uniform(0.5, 1.5) * 1e-3, "F_CO": rng.uniform(0.5, 1.5) * 1e-5}
        r = {ref.REFERENCES[0]: 1e-3, ref.REFERENCES[1]: 1e-5}
        r |= {n_: u * rng.uniform(0.9, 1.1) for n_, u in zip(NAMES, u_nom, strict=True)}
        yield y, r


@pytest.mark.parametrize("structure", sorted(ref.STRUCTURES))
def test_pairing_pi_equals_decentralized_pi(structure):
    ps = params.load("garcia2012")
    # large gains, so that the clamping anti-windup and the limits are exercised
    dec = ref.make_controller(ps, structure, (1e6, 1e5, 1e8, 1e7))
    u_nom = np.array([float(ps[f"plant.nominal.{n}"]) for n in NAMES])
    cp = pairing_params(dec, u_nom)
    pair = PairingPI(cp, ref.REFERENCES, dec.sample_time)
    written = {v.name for v in dec.outputs}
    init_d, init_p = dec.initial_output(dec.params), pair.initial_output(cp)
    for n in NAMES:
        assert float(init_p[n]) == (float(init_d[n]) if n in written else u_nom[NAMES.index(n)])
    sd, sp = dec.init(dec.params), pair.init(cp)
    step_d = jax.jit(lambda *a: dec.step(*a))
    step_p = jax.jit(lambda *a: pair.step(*a))
    limited = 0
    for k, (y, r) in enumerate(_ticks(30, u_nom, structure)):
        ud, sd = step_d(float(k), y, r, sd, dec.params)
        up, sp = step_p(float(k), y, r, sp, cp)
        for n in NAMES:
            want = ud[n] if n in written else r[n]
            assert float(up[n]) == float(want), (structure, k, n)
        lo_hi = [ref.limits(ps, n) for n in written]
        limited += sum(float(ud[n]) in lh for n, lh in zip(written, lo_hi, strict=True))
    assert limited > 0  # the limits were reached in the sequence


def test_open_loop_params_pass_every_signal_through():
    ps = params.load("garcia2012")
    u_nom = np.array([float(ps[f"plant.nominal.{n}"]) for n in NAMES])
    cp = open_loop_params(u_nom * 1.01)
    pair = PairingPI(cp, ref.REFERENCES, 1.0)
    assert [float(pair.initial_output(cp)[n]) for n in NAMES] == list(u_nom * 1.01)
    s = pair.init(cp)
    for k, (y, r) in enumerate(_ticks(5, u_nom, 7)):
        u, s = pair.step(float(k), y, r, s, cp)
        assert [float(u[n]) for n in NAMES] == [r[n] for n in NAMES]
