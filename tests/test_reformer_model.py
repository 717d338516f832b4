"""The reformer plant (spec reformer.md §2-§8): thermodynamics, layouts, Jacobian structure, dynamics."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from h2loop import params
from h2loop.core import ParameterError, Scenario, SolverOptions, Step
from h2loop.core.declare import bind
from h2loop.models.reformer import PARAMETERS, ReformerPlant, nominal_inputs
from h2loop.models.reformer import layout as lay
from h2loop.models.reformer.thermo import ATOMS, NU, cp, equilibrium_constant, reaction_enthalpy
from h2loop.sim import simulate
from h2loop.systems.reformer import make_plant


@pytest.fixture(scope="module")
def plant():
    return make_plant(params.load("garcia2012"))


def test_equilibrium_constants_and_enthalpies_match_spec_table():
    """Oracle: spec §5 check table (K4 at 613/678 K, K1 and ΔH1..4 at 648 K, to the printed digits)."""
    K = np.asarray(equilibrium_constant(jnp.array([613.0, 678.0, 648.0])))
    assert K[0, 3] == pytest.approx(23.8, abs=0.05)
    assert K[1, 3] == pytest.approx(11.6, abs=0.05)
    assert K[2, 0] == pytest.approx(3.72, abs=0.005)
    assert K[2, 1] == pytest.approx(2.4e5, rel=0.02)
    assert K[2, 2] == pytest.approx(7.4e7, rel=0.01)
    dH = np.asarray(reaction_enthalpy(648.0)) / 1e3
    np.testing.assert_allclose(dH, [72.8, 124.2, -18.6, -38.3], atol=0.05)


def test_enthalpy_is_integral_of_cp():
    """Oracle: dh/dT = Cp (fundamental relation), by automatic differentiation."""
    from h2loop.models.reformer.thermo import enthalpy

    dh = jax.jacfwd(enthalpy)(650.0)
    np.testing.assert_allclose(dh, cp(650.0), rtol=1e-12)


def test_every_reaction_conserves_atoms():
    """Oracle: element conservation, ATOMS · ν = 0 for R1..R4."""
    np.testing.assert_array_equal(ATOMS @ NU, 0.0)


def test_layouts_have_285_and_360_states(plant):
    """Oracle: the seed's 285 ODEs (section 2) and the spec §7 count 15 × 8 × 3 = 360."""
    assert len(plant.states) == 285
    p = bind(PARAMETERS, params.load("garcia2012"), "plant")
    assert len(ReformerPlant(p, 15, "360").states) == 360
    assert plant.states[0].label == "F_EtOH S1 node 1 [mol/s]"
    assert plant.states[4].label == "T S1 node 1 [K]"
    assert plant.states[75].label == "F_EtOH S2 node 1 [mol/s]"  # offset 15·5 (spec §7)
    assert plant.states[75 + 120].label == "F_H2O S3 node 1 [mol/s]"  # offset 15·5 + 15·8


@pytest.mark.parametrize("layout", lay.LAYOUTS)
@pytest.mark.parametrize("nodes", [2, 15])
def test_outlet_slices_equal_the_unpacked_outlet_node(layout, nodes):
    """Oracle: the full unpacking (spec §7): the outputs' static slices are the last S3 row of ``unpack``,
    passthrough included, for distinct values in every state."""
    n = sum(lay.block_structure(layout, nodes)[0])
    x = jnp.arange(n, dtype=float) + 0.5
    np.testing.assert_array_equal(lay.outlet(x, layout, nodes), lay.unpack(x, layout, nodes)[2, -1])


def test_layouts_give_the_same_derivatives(plant):
    """Oracle: layout equivalence (spec §7): the 285 derivatives are a subset of the 360 ones."""
    p = plant.params
    big = ReformerPlant(dict(p), 15, "360")
    x = plant.initial_state(p)
    rng = np.random.default_rng(0)
    x = x * (1 + 0.05 * rng.standard_normal(x.shape))
    u = nominal_inputs(p) * jnp.array([1.1, 0.95, 1.0, 1.02, 0.99, 1.01])
    X = plant.stage_arrays(x)
    f285 = jax.jit(lambda *a: plant.f(*a))(0.0, x, u, p)
    f360 = jax.jit(lambda *a: big.f(*a))(0.0, lay.pack(X, "360"), u, p)
    np.testing.assert_allclose(f285, lay.pack(big.stage_arrays(f360), "285"), rtol=1e-13, atol=1e-18)


def test_declared_block_structure_covers_the_jacobian(plant):
    """Oracle: the dense AD Jacobian's sparsity lies inside the declared node blocks (spec §7 pattern)."""
    p = plant.params
    x = plant.initial_state(p)
    J = np.asarray(jax.jit(jax.jacfwd(lambda z: plant.f(0.0, z, nominal_inputs(p), p)))(x))
    sizes, far = plant.block_structure()
    off = np.concatenate([[0], np.cumsum(sizes)])
    allowed = np.zeros_like(J, dtype=bool)
    for b in range(len(sizes)):
        for c in (b, b - 1, far[b]):
            if c >= 0:
                allowed[off[b] : off[b + 1], off[c] : off[c + 1]] = True
    assert not np.any((J != 0) & ~allowed)
    assert np.any(
        J[off[2 * 15 + 3] : off[2 * 15 + 4], off[2 * 15 - 1] : off[2 * 15]] != 0
    )  # the S3 passthrough


def test_bad_structure_raises():
    """Oracle: boundary validation names the parameter and the valid range."""
    p = bind(PARAMETERS, params.load("garcia2012"), "plant")
    with pytest.raises(ParameterError, match="plant.layout"):
        ReformerPlant(p, 15, "300")
    with pytest.raises(ParameterError, match="plant.nodes"):
        ReformerPlant(p, 1, "285")
    with pytest.raises(ParameterError, match="k_ref"):
        ReformerPlant({**p, "k_ref": {**p["k_ref"], "S1": [1.0, 2.0]}}, 15, "285")


def test_ethanol_step_shows_the_11_s_pure_delay(plant):
    """Oracle: seed section 3 ("pure delay of approximately 11 s") and spec §12 (t2% = 11.0 s, t63% = 15.8 s,
    final change +8.22 % of F_H2 for a +10 % ethanol step)."""
    p = plant.params
    u0 = np.asarray(nominal_inputs(p))
    names = [v.name for v in plant.inputs]
    sig = {n: float(v) for n, v in zip(names, u0, strict=True)}
    sig["F_E"] = Step(0.0, u0[0], 1.1 * u0[0])
    sc = Scenario(60.0, sig, solver=SolverOptions("rosenbrock", rtol=1e-8, atol=1e-13), tick=0.05)
    tr = simulate(plant, None, sc)
    t, y = tr.t, np.asarray(tr["F_H2 [mol/s]"])
    y0 = y[0]
    final = 1.0822 * y0  # spec §12 final value (1000 s)
    frac = (y - y0) / (final - y0)
    t2 = np.interp(0.02, frac[: np.argmax(frac > 0.5)], t[: np.argmax(frac > 0.5)])
    t63 = np.interp(0.632, frac[: np.argmax(frac > 0.9)], t[: np.argmax(frac > 0.9)])
    assert t2 == pytest.approx(11.0, abs=0.1)
    assert t63 == pytest.approx(15.8, abs=0.2)
