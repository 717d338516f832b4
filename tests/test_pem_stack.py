"""PEM stack model (h2loop.models.pem_stack): polarisation, Faraday consumption, flows, errors."""

import math

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from h2loop import params
from h2loop.core import ParameterError
from h2loop.models import pem_stack as pem

R, F = 8.314462618, 96485.33212


@pytest.fixture(scope="module")
def sp():
    return {k.split(".")[-1]: v for k, v in params.load("hung2020").values("plant.stack.").items()}


def _hand_cell_voltage(j, T=328.15, p_fuel=1.5, p_air=1.0):
    """The spec's eqs. 15-18 written out with the math module (independent of the implementation)."""
    e_n = 1.229 - 8.5e-4 * (T - 298.15) + R * T / (2 * F) * math.log(p_fuel * math.sqrt(0.21 * p_air))
    v_act = R * T / (0.5 * 2 * F) * math.log((j + 2e-3) / 1e-6)
    v_ohm = j * 0.15
    v_conc = 0.05 * math.log(1.4 / (1.4 - j))
    return e_n - v_act - v_ohm - v_conc


@pytest.mark.parametrize("j", [0.0, 0.05, 0.3, 0.978, 1.2, 1.39])
@pytest.mark.parametrize("p_fuel", [1.0, 1.5, 3.5])
def test_polarisation_curve_matches_hand_computed_points(sp, j, p_fuel):
    """Oracle: eqs. 15-18 of the spec evaluated by hand with math.log (section 2)."""
    got = pem.cell_voltage(j, {**sp, "fuel_pressure": p_fuel})
    assert float(got) == pytest.approx(_hand_cell_voltage(j, p_fuel=p_fuel), rel=1e-13, abs=1e-13)


def test_spec_table_values_to_printed_digits(sp):
    """Oracle: spec section 2 (printed values): OCV 0.983 V at 1.5 bar and 0.978 V at 1.0 bar; 48 % (LHV,
    Table 2 of the paper) gives 0.601 V at 0.978 A/cm², i.e. 44.0 A, 24.1 V and 1.06 kW for k = 40; peak
    power 0.63 W/cm² at 1.21 A/cm², 1.13 kW for k = 40."""
    assert round(pem.open_circuit_voltage(sp), 3) == 0.983
    assert round(pem.open_circuit_voltage({**sp, "fuel_pressure": 1.0}), 3) == 0.978
    v = float(pem.cell_voltage(0.978, sp))
    assert round(v, 3) == 0.601
    assert round(float(pem.efficiency(v, sp)), 2) == 0.48
    i = 0.978 * sp["cell_area"]
    assert round(i, 1) == 44.0
    assert round(float(pem.stack_voltage(i, sp)), 1) == 24.1
    assert round(float(pem.stack_power(i, sp)) / 1000, 2) == 1.06
    curve = pem.polarization_curve(sp, n=13991, j_max=1.399)
    k = int(np.argmax(curve["power density [W/cm²]"]))
    assert round(float(curve["current density [A/cm²]"][k]), 2) == 1.21
    assert round(float(curve["power density [W/cm²]"][k]), 2) == 0.63
    assert round(float(curve["stack power [W]"][k]) / 1000, 2) == 1.13


def test_pressure_term_of_the_nernst_voltage(sp):
    """Oracle: spec section 5.4, (RT/2F) ln 3.5 = 17.7 mV per cell (+0.71 V for k = 40), 1.0 to 3.5 bar."""
    d = pem.open_circuit_voltage({**sp, "fuel_pressure": 3.5}) - pem.open_circuit_voltage(
        {**sp, "fuel_pressure": 1.0})
    assert d == pytest.approx(R * 328.15 / (2 * F) * math.log(3.5), rel=1e-12)
    assert round(d * 1000, 1) == 17.7
    assert round(40 * d, 2) == 0.71


@pytest.mark.parametrize("current", [0.0, 1.0, 22.0, 44.01])
@pytest.mark.parametrize("cells", [1.0, 10.0, 27.3, 40.0])
def test_faraday_law_is_exact(current, cells):
    """Oracle: Faraday's law (eqs. 20-21): k I charges per second need k I / 2F mol H2 and k I / 4F mol O2;
    molar masses 2.01588 and 31.9988 g/mol."""
    n_h2 = pem.hydrogen_consumption(current, cells)
    n_o2 = pem.oxygen_consumption(current, cells)
    assert float(n_h2) * 2 * F == pytest.approx(cells * current, rel=1e-15, abs=0)
    assert float(n_o2) * 4 * F == pytest.approx(cells * current, rel=1e-15, abs=0)
    assert float(pem.hydrogen_mass_flow(current, cells)) == pytest.approx(2.01588 * float(n_h2), rel=1e-15)
    assert float(pem.oxygen_mass_flow(current, cells)) == pytest.approx(31.9988 * float(n_o2), rel=1e-15)


def test_flows_follow_the_ideal_gas_law(sp):
    """Oracle: ideal gas law. 1 mol/s at 0 °C, 1 atm is 22.413969 L/mol (CODATA molar volume) x 60 =
    1344.838 SLPM; lpm at 55 °C and the supply pressure; the air/fuel ratio is (P_fuel/P_air)/(2·0.21) =
    3.57 at 1.5 bar (spec section 5.1)."""
    assert float(pem.standard_flow_slpm(1.0)) == pytest.approx(22.413969545 * 60, rel=1e-9)
    i = 20.0
    n = 40 * i / (2 * F)
    assert float(pem.hydrogen_flow_lpm(i, sp)) == pytest.approx(n * R * 328.15 / 1.5e5 * 6e4, rel=1e-14)
    ratio = float(pem.air_flow_lpm(i, sp) / pem.hydrogen_flow_lpm(i, sp))
    assert ratio == pytest.approx(1.5 / (2 * 0.21), rel=1e-14)
    assert round(ratio, 2) == 3.57


@pytest.mark.parametrize("key, value", [("fuel_pressure", 0.0), ("fuel_pressure", -1.0),
                                        ("air_pressure", 0.0), ("cells", 0.5), ("temperature", 272.0),
                                        ("temperature", 380.0), ("cell_area", 0.0)])
def test_stand_alone_functions_reject_bad_parameters(sp, key, value):
    """Oracle: the spec's validity rules (P > 0, k >= 1, T in [273.15, 373.15] K) name the parameter."""
    with pytest.raises(ParameterError, match=rf"plant\.stack\.{key} = "):
        pem.cell_voltage(0.5, {**sp, key: value})


@pytest.mark.parametrize("j", [1.4, 1.5, -0.1, float("nan")])
def test_current_at_or_above_the_limit_is_rejected(sp, j):
    """Oracle: eq. 18 is undefined for j >= j_L (and j < 0 is not a load): a clear error, not a NaN."""
    with pytest.raises(ParameterError, match="current density"):
        pem.cell_voltage(np.array([0.1, j]), sp)


def test_parameter_set_rejects_bad_stack_values():
    """Oracle: the same rules apply to scenario overrides of hung2020 before anything runs."""
    ps = params.load("hung2020")
    for key, value in (("plant.stack.fuel_pressure", 0.0), ("plant.stack.cells", 0.0),
                       ("plant.stack.temperature", 400.0), ("plant.stack.air_pressure", -1.0)):
        with pytest.raises(ParameterError, match=key.replace(".", r"\.")):
            ps.with_overrides({key: value})


def test_rhs_version_clamps_and_agrees(sp):
    """Oracle: the validated function (below the clamp) and the spec's clamp j <- min(j, 0.999 j_L)."""
    f = jax.jit(pem.cell_voltage_rhs)
    jsp = {k: jnp.asarray(v) for k, v in sp.items()}
    j = np.linspace(0.0, 0.999 * 1.4, 50)
    np.testing.assert_allclose(np.asarray(f(jnp.asarray(j), jsp)), pem.cell_voltage(j, sp), rtol=1e-13,
                               atol=1e-13)
    at_clamp = float(pem.cell_voltage(0.999 * 1.4, sp))
    for big in (1.4, 2.0, 50.0):
        assert float(f(jnp.asarray(big), jsp)) == pytest.approx(at_clamp, rel=1e-14)


def test_efficiency_and_curve_are_consistent(sp):
    """Oracle: definitions, P = V I and η = V_cell / 1.253 V, on every point of the returned curve."""
    c = pem.polarization_curve(sp, n=50)
    np.testing.assert_allclose(c["stack power [W]"], c["stack voltage [V]"] * c["stack current [A]"],
                               rtol=1e-14)
    np.testing.assert_allclose(c["efficiency [-]"], c["cell voltage [V]"] / 1.253, rtol=1e-14)
    assert np.all(np.diff(c["cell voltage [V]"]) < 0)
