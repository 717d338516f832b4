"""The block ROS3 stiff solver ``"rosenbrock"`` (h2loop.sim.block_rosenbrock)."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.linalg import expm

from h2loop import params
from h2loop.core import ParameterError, Scenario, SolverOptions, Step
from h2loop.core.declare import bind
from h2loop.models import LinearPlant
from h2loop.models.reformer import PARAMETERS, ReformerPlant, nominal_inputs
from h2loop.sim import simulate
from h2loop.sim.block_rosenbrock import (
    BlockPattern,
    _factor,
    _solve,
    block_pattern,
    jacobian_blocks,
    make_stepper,
)

G = 0.43586652150845899941601945119356


@pytest.fixture(scope="module")
def small():
    """The reformer with 4 nodes per stage (layout 285: 76 states), a +10 % ethanol step applied."""
    p = jax.tree_util.tree_map(jnp.asarray, bind(PARAMETERS, params.load("garcia2012"), "plant"))
    plant = ReformerPlant(p, 4, "285")
    u = nominal_inputs(p) * jnp.array([1.1, 1, 1, 1, 1, 1])
    x0 = plant.initial_state(p)
    f = lambda t, z: plant.f(t, z, u, p)  # noqa: E731
    return plant, f, x0, block_pattern(plant, len(plant.states))


def _dense(blocks, pat):
    D, L, F = (np.asarray(b) for b in blocks)
    J = np.zeros((pat.n + 1, pat.n + 1))
    for b in range(pat.nb):
        for blk, c in ((D, b), (L, b - 1), (F, pat.far[b])):
            if c >= 0:
                J[np.ix_(pat.pad_idx[b], pat.pad_idx[c])] += blk[b]
    return J[:-1, :-1]


def test_compressed_jacobian_equals_dense(small):
    """Oracle: the dense forward-mode AD Jacobian (jax.jacfwd), entry by entry."""
    plant, f, x0, pat = small
    assert pat.n_colors == 3  # chain: 2 colours, plus one for the S2 exit block feeding every S3 node
    blocks = jax.jit(lambda x: jacobian_blocks(f, 0.0, x, pat))(x0)
    Jd = np.asarray(jax.jit(jax.jacfwd(lambda z: f(0.0, z)))(x0))
    np.testing.assert_allclose(_dense(blocks, pat), Jd, rtol=1e-12, atol=1e-12 * np.abs(Jd).max())


def test_block_forward_substitution_solves_the_system(small):
    """Oracle: numpy.linalg.solve of the dense matrix I/(hγ) − J."""
    plant, f, x0, pat = small
    blocks = jax.jit(lambda x: jacobian_blocks(f, 0.0, x, pat))(x0)
    h = 0.7
    rhs = jnp.asarray(np.random.default_rng(1).standard_normal(pat.n))
    k = jax.jit(lambda b, r: _solve(_factor(b, h * G, pat), r, pat))(blocks, rhs)
    M = np.eye(pat.n) / (h * G) - _dense(blocks, pat)
    np.testing.assert_allclose(k, np.linalg.solve(M, np.asarray(rhs)), rtol=1e-9, atol=1e-12)


def test_convergence_order_is_three(small):
    """Oracle: fitted convergence order (log-log regression, diffrax test_ode_order style) against a scipy
    Radau reference at rtol 1e-12."""
    plant, f, x0, pat = small
    T = 4.0
    fj, jj = jax.jit(f), jax.jit(jax.jacfwd(f, argnums=1))
    ref = solve_ivp(
        lambda t, z: np.asarray(fj(t, z)),
        (0, T),
        np.asarray(x0),
        method="Radau",
        rtol=1e-12,
        atol=1e-16,
        jac=lambda t, z: np.asarray(jj(t, z)),
    )
    step = jax.jit(make_stepper(f, pat))
    errs, hs = [], [0.5, 0.25, 0.125, 0.0625]
    scale = np.where([v.unit == "K" for v in plant.states], 1.0, 1e-2)
    for h in hs:
        x = x0
        for i in range(int(round(T / h))):
            x, _ = step(i * h, x, h)
        errs.append(np.max(np.abs(np.asarray(x) - ref.y[:, -1]) / scale))
    order = np.polyfit(np.log(hs), np.log(errs), 1)[0]
    assert order == pytest.approx(3.0, abs=0.35)


def test_reformer_step_response_matches_scipy_bdf():
    """Oracle: scipy solve_ivp BDF (exact Jacobian) at rtol 1e-9 on the 285-state plant (+10 % F_E step)."""
    p = jax.tree_util.tree_map(jnp.asarray, bind(PARAMETERS, params.load("garcia2012"), "plant"))
    plant = ReformerPlant(p, 15, "285")
    u0 = np.asarray(nominal_inputs(p))
    sig = {v.name: float(u0[i]) for i, v in enumerate(plant.inputs)}
    sig["F_E"] = Step(0.0, u0[0], 1.1 * u0[0])
    sc = Scenario(20.0, sig, solver=SolverOptions("rosenbrock", rtol=1e-7, atol=1e-12), tick=1.0)
    tr = simulate(plant, None, sc)
    u = jnp.asarray(u0 * np.array([1.1, 1, 1, 1, 1, 1]))
    fj = jax.jit(lambda z: plant.f(0.0, z, u, p))
    jj = jax.jit(jax.jacfwd(lambda z: plant.f(0.0, z, u, p)))
    ref = solve_ivp(
        lambda t, z: np.asarray(fj(z)),
        (0, 20),
        np.asarray(plant.initial_state(p)),
        method="BDF",
        rtol=1e-9,
        atol=1e-14,
        jac=lambda t, z: np.asarray(jj(z)),
        t_eval=tr.t,
    )
    i = plant.state_index("F_H2 S3 node 15")
    np.testing.assert_allclose(tr["F_H2 S3 node 15 [mol/s]"], ref.y[i], rtol=2e-6)
    j = plant.state_index("T S2 node 8")
    np.testing.assert_allclose(tr["T S2 node 8 [K]"], ref.y[j], rtol=1e-7)


def test_dense_fallback_on_a_plant_without_blocks():
    """Oracle: the matrix exponential (scipy.linalg.expm) of a stiff linear system (eigenvalues -1, -1000)."""
    A = np.array([[-1.0, 0.0], [999.0, -1000.0]])
    plant = LinearPlant(A, np.array([[1.0], [0.0]]), np.eye(2), inputs=[("u", "-")])
    sc = Scenario(
        2.0,
        {"u": 0.0},
        initial_state={"x1": 1.0, "x2": 0.0},
        solver=SolverOptions("rosenbrock", rtol=1e-9, atol=1e-12),
        tick=0.5,
    )
    tr = simulate(plant, None, sc)
    exact = np.stack([expm(A * t) @ np.array([1.0, 0.0]) for t in tr.t])
    np.testing.assert_allclose(tr["x1 [-]"], exact[:, 0], rtol=1e-7)
    np.testing.assert_allclose(tr["x2 [-]"], exact[:, 1], rtol=1e-6, atol=1e-12)


def test_bad_block_structure_raises():
    """Oracle: boundary validation names the offending field."""
    with pytest.raises(ParameterError, match="far"):
        BlockPattern((2, 2, 2), (-1, -1, 1))
    with pytest.raises(ParameterError, match="block_structure"):
        BlockPattern((2, 0), (-1, -1))
