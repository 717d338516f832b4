"""The chain's new components: condenser, PrOx, buffer, reformate-fed stack (chain spec §3).

Oracles: the NIST Antoine value p_sat(328.15 K) = 0.157465 bar; conservation of every species and of C, H, O,
N atoms across each component; the implicit PrOx equation X + b(−ln(1 − X)) = λ solved to rounding and the
spec's hand checks (λ = 2.5: 1 − X = 3.4e-6; λ = 2: selectivity X/λ = 0.50); the spec's hand-computed stack
numbers (y_c = 0.163659 at λ_air = 2, crossover 1.86557e-5 mol/s, η_CO = 20 mV at 10 ppm and 113 mV at
100 ppm in 1 bar H2 at 0.5 A/cm², the Nernst penalty (RT/2F) ln(P_H2/1.5 bar)); and the pure-hydrogen limit
of the reformate stack, which must equal the hung2020 stack.
"""

import jax.numpy as jnp
import numpy as np
import pytest

from h2loop import params
from h2loop.core.declare import bind, make
from h2loop.core.errors import ParameterError
from h2loop.models.buffer import Buffer, saturated_moles
from h2loop.models.condenser import Condenser, knock_out
from h2loop.models.prox import Prox, co_conversion, prox_outlet
from h2loop.models.stack import PemStack
from h2loop.models.streams import ATOMS, CO, H2, H2O, O2_ATOMS, saturation_pressure

CHAIN = params.load("ethanol_bicycle")
# a reformate-like stream (mol/s): H2, CO, CO2, CH4, N2, H2O, EtOH, AcH
STREAM = np.array([3.558e-3, 7.46e-5, 1.2e-3, 3.0e-4, 0.0, 2.1e-3, 1e-6, 2e-6])


def test_saturation_pressure_nist():
    assert saturation_pressure(328.15) == pytest.approx(0.157465, rel=3e-6)


def test_condenser_conserves_and_saturates():
    gas, cond = knock_out(STREAM, 2.0, 328.15, np)
    assert np.allclose(gas.sum() + cond, STREAM.sum(), rtol=1e-15)
    dry = gas.sum() - gas[H2O]
    ps = saturation_pressure(328.15)
    assert gas[H2O] / gas.sum() == pytest.approx(ps / 2.0, rel=1e-13)  # saturated at p_c
    assert np.array_equal(np.delete(gas, H2O), np.delete(STREAM, H2O)) and dry > 0
    dry_gas, none = knock_out(STREAM * np.r_[1, 1, 1, 1, 1, 1e-3, 1, 1], 2.0, 328.15, np)
    assert none == 0.0  # below saturation: nothing condenses
    c = make(Condenser, CHAIN, "plant.condenser")
    y = np.asarray(c.g(0.0, jnp.zeros(1), jnp.asarray(np.r_[STREAM, 2.0]), c.params))
    assert np.allclose(y, np.r_[gas, cond], rtol=1e-14, atol=0)
    with pytest.raises(ParameterError, match="plant.condenser.temperature"):
        Condenser({"temperature": 350.0})


@pytest.mark.parametrize("lam", [0.5, 2.0, 2.5, 4.0])
def test_prox_equation_and_atoms(lam):
    kappa, y = 400.0, 0.21
    air = lam * STREAM[CO] / (2 * y)
    gas, h_ox, lam_out = prox_outlet(STREAM, air, kappa, y, np)
    b = STREAM[H2] / (kappa * STREAM[CO])
    s = -np.log(gas[CO] / STREAM[CO])  # s = −ln(1 − X), exact even where 1 − X ≈ 1e-11
    x = -np.expm1(-s)
    assert lam_out == pytest.approx(lam, rel=1e-14)
    assert x + b * s == pytest.approx(lam, rel=1e-12)
    atoms_in = STREAM @ ATOMS + air * y * O2_ATOMS + air * (1 - y) * np.array([0, 0, 0, 2.0])
    assert np.allclose(gas @ ATOMS, atoms_in, rtol=1e-14, atol=1e-19)
    assert h_ox == pytest.approx((lam - x) * STREAM[CO], rel=1e-13)
    xj = float(co_conversion(jnp.asarray(lam), jnp.asarray(b)))
    assert xj == pytest.approx(x, rel=1e-14, abs=1e-16)


def test_prox_hand_checks():
    b = 1 / (400 * 0.02097)
    assert 1 - co_conversion(2.5, b, np) == pytest.approx(3.4e-6, rel=0.02)
    x2 = co_conversion(2.0, b, np)
    assert 1 - x2 == pytest.approx(2.3e-4, rel=0.03) and x2 / 2.0 == pytest.approx(0.50, abs=0.005)
    gas, h_ox, lam = prox_outlet(np.r_[1e-3, 0, 0, 0, 0, 0, 0, 0], 1e-4, 400.0, 0.21, np)
    assert lam == 0.0 and h_ox == pytest.approx(2 * 0.21e-4, rel=1e-15) and gas[CO] == 0.0
    p = make(Prox, CHAIN, "plant.prox")
    y = np.asarray(p.g(0.0, jnp.zeros(2), jnp.asarray(np.r_[STREAM, 1e-4]), p.params))
    g2, h2, l2 = prox_outlet(STREAM, 1e-4, 400.0, 0.21, np)
    assert np.allclose(y[:10], np.r_[g2, h2, l2], rtol=1e-13, atol=0)


def _buffer_state(n):
    return jnp.asarray(np.r_[n, np.zeros(10)])


def test_buffer_pressure_saturation_and_conservation():
    buf = make(Buffer, CHAIN, "plant.buffer")
    p = buf.params
    assert float(saturated_moles(p)) == pytest.approx(0.057713, rel=1e-5)
    n_tot = 2.0e5 * 0.01 / (8.314462618 * 328.15)
    assert n_tot == pytest.approx(0.733033, rel=1e-6)
    n = np.array([0.256621, 1e-7, 0.2, 0.1, 0.1, 0.0, 0.0, 0.0])
    n[H2O] = float(saturated_moles(p))
    n[4] = n_tot - n.sum() + n[4]
    x = _buffer_state(n)
    u = jnp.asarray(np.r_[STREAM, 2.29e-3, 0.7])
    y = np.asarray(buf.g(0.0, x, u, p))
    assert y[0] == pytest.approx(2.0, rel=1e-12)
    assert y[1] == pytest.approx(n[H2] / n_tot, rel=1e-13)
    dx = np.asarray(buf.f(0.0, x, u, p))
    assert dx[H2O] == pytest.approx(0.0, abs=1e-18)  # saturated and wetter inflow: water is held at n_sat
    f_p = 0.02 * 0.7 * (2.0 - 1.01325)
    assert y[6] == pytest.approx(f_p, rel=1e-13)
    # held + purged + condensed + consumed changes by exactly the inflow
    assert dx[:8].sum() + dx[8:16].sum() + dx[16] + 2.29e-3 == pytest.approx(STREAM.sum(), rel=1e-13)
    assert dx[17] == 2.29e-3
    clipped = np.asarray(buf.constrain(x.at[H2O].add(1e-4), p))
    assert clipped[H2O] == pytest.approx(n[H2O], rel=1e-15) and clipped[16] == pytest.approx(1e-4, rel=1e-9)


def _stacks(**over):
    hung = params.load("hung2020")
    h2 = make(PemStack, hung, "plant.stack")
    vals = {**{k: CHAIN[k] for k in CHAIN.keys()}, **over}
    ref = PemStack(bind(PemStack.declaration("reformate"), vals, "plant.stack"), feed="reformate")
    return h2, ref


def test_reformate_stack_pure_hydrogen_limit_equals_hung2020():
    h2, ref = _stacks(**{"plant.stack.air_stoichiometry": 1e30})
    for i in (0.0, 5.0, 10.977, 27.794, 44.0):
        y_h = np.asarray(h2.evaluate_outputs(0.0, np.zeros(2), np.array([i]), h2.params, np))
        y_r = np.asarray(ref.evaluate_outputs(0.0, np.zeros(2), np.array([i, 1.5, 0.0]), ref.params, np))
        assert np.array_equal(y_h, y_r[: len(y_h)])  # bit for bit (numpy)
        j_h = np.asarray(h2.g(0.0, jnp.zeros(2), jnp.asarray([i]), h2.params))
        j_r = np.asarray(ref.g(0.0, jnp.zeros(2), jnp.asarray([i, 1.5, 0.0]), ref.params))
        assert np.allclose(j_h, j_r[: len(j_h)], rtol=1e-15, atol=0)
        f_h = np.asarray(h2.f(0.0, jnp.zeros(2), jnp.asarray([i]), h2.params))
        f_r = np.asarray(ref.f(0.0, jnp.zeros(2), jnp.asarray([i, 1.5, 0.0]), ref.params))
        assert np.allclose(f_h, f_r, rtol=1e-15, atol=0)


def test_reformate_stack_hand_checks():
    _, ref = _stacks()
    p = ref.params
    lam = p["air_stoichiometry"]
    assert 0.5 * (0.21 + 0.21 * (lam - 1) / (lam - 0.21)) == pytest.approx(0.163659, rel=3e-6)
    i = 0.5 * 45.0  # 0.5 A/cm²
    names = [v.name for v in ref.outputs]

    def out(i, p_h2, p_co):
        return dict(zip(names, ref.evaluate_outputs(0.0, np.zeros(2), np.array([i, p_h2, p_co]), p, np),
                        strict=True))

    assert out(i, 1.0, 1e-5)["CO overpotential"] == pytest.approx(0.020, abs=5e-4)
    assert out(i, 1.0, 1e-4)["CO overpotential"] == pytest.approx(0.113, abs=5e-4)
    assert out(0.0, 1.0, 0.0)["hydrogen uptake"] == pytest.approx(1.86557e-5, rel=1e-5)
    rt2f = 8.314462618 * 328.15 / (2 * 96485.33212)
    dv = out(i, 0.70016, 0.0)["cell voltage"] - out(i, 1.5, 0.0)["cell voltage"]
    assert dv == pytest.approx(rt2f * np.log(0.70016 / 1.5), rel=1e-12)
    assert rt2f * np.log(1.5 / 0.70) == pytest.approx(0.0108, abs=1e-4)
    with pytest.raises(ParameterError, match="feed"):
        PemStack(p, feed="methanol")
