"""Steady state of the reformer by node marching (spec §9-§11; seed Table 2)."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from h2loop import params
from h2loop.analysis import condition_number, finite_difference_gains, mri, rga
from h2loop.core.declare import bind
from h2loop.models.reformer import PARAMETERS, ReformerPlant, march, nominal_inputs, steady_state
from h2loop.systems.reformer import make_plant


@pytest.fixture(scope="module")
def plant():
    return make_plant(params.load("garcia2012"))


@pytest.fixture(scope="module")
def outlet(plant):
    """Jitted, vmapped steady outlet (F_H2, F_CO) as a function of the inputs."""
    p = plant.params
    f = jax.jit(jax.vmap(lambda u: march(u, p, plant.nodes)[0][2, -1]))
    return lambda U: np.asarray(f(jnp.atleast_2d(jnp.asarray(U, dtype=float))))


def test_table2_nominal_outputs(plant):
    """Oracle: seed Table 2 (F_H2 = 6.39e-3, F_CO = 1.34e-4 mol/s) and spec §10 (outlet to 4-5 digits)."""
    p = plant.params
    x = steady_state(plant, nominal_inputs(p))
    y = np.asarray(plant.g(0.0, x, nominal_inputs(p), p))
    assert y[0] == pytest.approx(6.390e-3, rel=1e-6)
    assert y[1] == pytest.approx(1.340e-4, rel=1e-6)
    np.testing.assert_allclose(y[2:7], [2.1586e-3, 3.641e-4, 5.087e-3, 1.48e-6, 1.016e-5], rtol=2e-3)
    assert y[7] == pytest.approx(613.4, abs=0.05)


def test_atoms_close_and_residual_vanishes(plant):
    """Oracle: C, H, O conservation to 1e-12 relative (spec §10/§13) and f(x_ss) = 0, both layouts."""
    p = plant.params
    for pl in (plant, ReformerPlant(dict(p), 15, "360")):
        u = nominal_inputs(p)
        x = steady_state(pl, u)
        X = pl.stage_arrays(x)
        a_in = np.asarray(pl.atoms(jnp.array([u[0], 0, u[1], 0, 0, 0, 0.0])))
        a_out = np.asarray(pl.atoms(X[2, -1, :7]))
        np.testing.assert_allclose(a_in, [2.680e-3, 2.446e-2, 9.550e-3], rtol=1e-12)
        assert np.max(np.abs(a_out - a_in) / a_in) < 1e-12
        f = np.asarray(jax.jit(lambda *a, pl=pl: pl.f(*a))(0.0, x, u, p))
        assert np.max(np.abs(f)) < 1e-12
        T = np.asarray(X[..., 7])
        np.testing.assert_allclose(
            [T[0].min(), T[0].max(), T[1].min(), T[1].max()], [609.4, 644.3, 623.0, 673.4], atol=0.06
        )


def test_layouts_identical(plant):
    """Oracle: spec §10 ("layout 360 identical")."""
    p = plant.params
    big = ReformerPlant(dict(p), 15, "360")
    X1 = plant.stage_arrays(steady_state(plant, nominal_inputs(p)))
    X2 = big.stage_arrays(steady_state(big, nominal_inputs(p)))
    np.testing.assert_allclose(X1, X2, rtol=1e-14, atol=1e-20)


def test_h2_maximum_in_stage2_furnace(outlet, plant):
    """Oracle: spec §9 (F_H2 at T_F2 = 640/665/678/690/715 K; F_CO rising monotonically)."""
    u0 = np.asarray(nominal_inputs(plant.params))
    U = np.tile(u0, (5, 1))
    U[:, 4] = [640, 665, 678, 690, 715]
    out = outlet(U)
    np.testing.assert_allclose(out[:, 3] * 1e3, [5.929, 6.347, 6.390, 6.368, 6.273], atol=6e-4)
    np.testing.assert_allclose(out[:, 4] * 1e4, [1.00, 1.28, 1.34, 1.36, 1.38], atol=6e-3)


def test_gain_matrix_rga_cn_mri(outlet, plant):
    """Oracle: spec §11 tables (scaled central differences h = 0.01; RGA, CN, MRI of structures 1-5)."""
    u0 = np.asarray(nominal_inputs(plant.params))
    G = finite_difference_gains(lambda u: outlet(u)[0, [3, 4]], u0, h=0.01)
    expected = [
        [0.8458, 0.1204, -0.0017, -0.0759, 0.0163, -0.0654],
        [2.3754, -1.2468, -0.0020, -0.1112, 1.5519, 3.1210],
    ]
    np.testing.assert_allclose(G, expected, atol=6e-4)
    table = {
        1: (0, 1, 0.787, 5.74, 0.483),
        2: (0, 4, 1.030, 6.73, 0.435),
        3: (1, 4, 0.902, 19.1, 0.104),
        4: (2, 4, 1.013, 928.0, 0.0017),
        5: (3, 4, 1.016, 20.9, 0.075),
    }
    for s, (i, j, lam, cn, m) in table.items():
        S = G[:, [i, j]]
        assert rga(S)[0, 0] == pytest.approx(lam, abs=6e-3), s
        assert condition_number(S) == pytest.approx(cn, rel=6e-3), s
        assert mri(S) == pytest.approx(m, rel=0.03, abs=6e-4), s


def test_grid_dependence_30_nodes():
    """Oracle: spec §10 grid table (30 nodes/stage: F_H2 +0.64 %, F_CO +0.87 % vs 15 nodes)."""
    p = bind(PARAMETERS, params.load("garcia2012"), "plant")
    y15 = np.asarray(march(nominal_inputs(p), jax.tree_util.tree_map(jnp.asarray, p), 15)[0][2, -1])
    y30 = np.asarray(march(nominal_inputs(p), jax.tree_util.tree_map(jnp.asarray, p), 30)[0][2, -1])
    assert 100 * (y30[3] / y15[3] - 1) == pytest.approx(0.64, abs=0.006)
    assert 100 * (y30[4] / y15[4] - 1) == pytest.approx(0.87, abs=0.006)


@pytest.mark.slow
@pytest.mark.parametrize("nodes, dh2, dco", [(60, 0.95, 1.30), (120, 1.10, 1.50)])
def test_grid_dependence_fine(nodes, dh2, dco):
    """Oracle: spec §10 grid table (60 and 120 nodes per stage)."""
    p = jax.tree_util.tree_map(jnp.asarray, bind(PARAMETERS, params.load("garcia2012"), "plant"))
    y15 = np.asarray(march(nominal_inputs(p), p, 15)[0][2, -1])
    y = np.asarray(march(nominal_inputs(p), p, nodes)[0][2, -1])
    assert 100 * (y[3] / y15[3] - 1) == pytest.approx(dh2, abs=0.006)
    assert 100 * (y[4] / y15[4] - 1) == pytest.approx(dco, abs=0.006)
