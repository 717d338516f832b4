"""Baselines of the reformer benchmarks: scipy BDF and SUNDIALS CVODE with the JAX-compiled model.

Both get the strongest settings they allow: the right-hand side ``jax.jit(plant.f)`` (numpy in and out), the
exact Jacobian from JAX (forward-mode products on the plant's coloured column blocks, scattered into a sparse
matrix), its sparsity pattern from AD (the nonzeros of the dense ``jax.jacfwd`` at two states, checked to lie
inside the declared block pattern), the same rtol/atol, and in the closed loop the last step size carried to the
next tick. CVODE runs with each of its direct linear solvers that fit the Jacobian's structure: the sparse
SuperLU_MT solver (``linsolver="sparse"``) and the banded one (``"band"``, the bandwidths of the AD pattern:
97 below and 7 above the diagonal at N = 15), the Jacobian given as values in either case; on this plant the
banded solver is the faster (open loop about 13x, the same steps and Jacobians), so it is CVODE's strongest
setting. scipy BDF uses its sparse LU (``splu``), with the exact sparse Jacobian (its strongest setting) and, in
the open loop, also with its own finite differences over the AD sparsity pattern (``jac_sparsity``).
"""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np
from scipy.integrate import solve_ivp
from scipy.sparse import csc_matrix

from h2loop.sim.block_rosenbrock import block_pattern
from h2loop.systems import reformer as ref

__all__ = ["JaxModel", "cvode_open_loop", "scipy_open_loop", "closed_loop"]


class JaxModel:
    """``f(x, u)`` and its sparse Jacobian as numpy callables, compiled once (compile time kept apart)."""

    def __init__(self, plant):
        p = plant.params
        self.plant = plant
        n = len(plant.states)
        pat = block_pattern(plant, n)
        fx = lambda x, u: plant.f(0.0, x, u, p)  # noqa: E731
        self._f = jax.jit(fx)
        self._g = jax.jit(lambda x, u: plant.g(0.0, x, u, p))
        x0 = np.asarray(plant.initial_state(p))
        u0 = np.asarray(plant.nominal_inputs(p))
        dense = jax.jit(jax.jacfwd(fx))
        rng = np.random.default_rng(0)
        mask = np.zeros((n, n), bool)
        for x, u in ((x0, u0), (x0 * (1 + 0.01 * rng.standard_normal(n)), 1.1 * u0)):
            mask |= np.asarray(dense(x, u)) != 0
        S = csc_matrix(mask.astype(float))
        S.sort_indices()
        self.sparsity = S
        rows, cols = S.indices, np.repeat(np.arange(n), np.diff(S.indptr))
        off = np.concatenate([[0], np.cumsum(pat.sizes)])
        blk = np.searchsorted(off, cols, side="right") - 1
        seed = pat.color[blk] * pat.m + (cols - off[blk])
        if not np.all(pat.seeds[seed, cols] == 1.0):
            raise AssertionError("AD sparsity lies outside the declared block pattern")
        si, ri = jnp.asarray(seed), jnp.asarray(rows)

        def csc_values(x, u):
            S_ = jnp.asarray(pat.seeds)
            Jc = jax.vmap(lambda v: jax.jvp(lambda z: fx(z, u), (x,), (v,))[1])(S_)
            return Jc[si, ri]

        self._jv = jax.jit(csc_values)
        self.n, self.nnz = n, S.nnz
        self.rows, self.cols = rows, cols
        self.bands = int(np.max(rows - cols)), int(np.max(cols - rows))
        self.warm(x0, u0)

    def warm(self, x, u):
        self.f(x, u), self.jac_values(x, u), self.g(x, u)

    def f(self, x, u):
        return np.asarray(self._f(x, u))

    def g(self, x, u):
        return np.asarray(self._g(x, u))

    def jac_values(self, x, u):
        return np.asarray(self._jv(x, u))

    def jac_matrix(self, x, u):
        S = self.sparsity
        return csc_matrix((self.jac_values(x, u), S.indices, S.indptr), shape=S.shape)


def _cvode(model, uref, rtol, atol, linsolver="sparse"):
    """A CVODE BDF instance on ``model`` under the inputs ``uref[0]``; ``linsolver`` ``"sparse"`` or ``"band"``."""
    from sksundae.cvode import CVODE

    def rhs(t, y, yp):
        yp[:] = model.f(y, uref[0])

    if linsolver == "sparse":
        def jac(t, y, yp, JJ):
            JJ[:] = model.jac_values(y, uref[0])

        kw = {"sparsity": model.sparsity}
    else:  # banded: a dense (n, n) template of which the solver reads the band
        def jac(t, y, yp, JJ):
            JJ[model.rows, model.cols] = model.jac_values(y, uref[0])

        kw = {"lband": model.bands[0], "uband": model.bands[1]}
    return CVODE(rhs, method="BDF", rtol=rtol, atol=atol, linsolver=linsolver, jacfn=jac, max_num_steps=100_000,
                 **kw)


def cvode_open_loop(model, x0, u, t_out, rtol, atol, linsolver="sparse"):
    """CVODE over ``t_out`` (one call, its state carried across the output times); returns the states."""
    sol = _cvode(model, [jnp.asarray(u)], rtol, atol, linsolver).solve(t_out, x0)
    if not sol.success:
        raise RuntimeError(f"CVODE failed: {sol.message}")
    return sol.y


def scipy_open_loop(model, x0, u, t_out, rtol, atol, jacobian="exact"):
    """scipy BDF over ``t_out`` (one call, output by its dense interpolant); returns the states.

    ``jacobian="exact"``: the exact sparse Jacobian from JAX (the strongest setting); ``"sparsity"``: scipy's own
    finite differences grouped by the AD sparsity pattern (``jac_sparsity``, the setting the issue names)."""
    uu = jnp.asarray(u)
    jac = {"jac": lambda t, z: model.jac_matrix(z, uu)} if jacobian == "exact" else {"jac_sparsity": model.sparsity}
    sol = solve_ivp(lambda t, z: model.f(z, uu), (t_out[0], t_out[-1]), x0, method="BDF", t_eval=t_out,
                    rtol=rtol, atol=atol, **jac)
    if not sol.success:
        raise RuntimeError(f"scipy BDF failed: {sol.message}")
    return sol.y.T


def closed_loop(model, system, horizon, rtol, atol, backend="scipy"):
    """Structure 1 under its PI law in Python, the plant advanced tick by tick with the inputs held.

    ``backend="scipy"``: one BDF solve per tick, the last step size carried as ``first_step``.
    ``backend="cvode"`` (sparse) or ``"cvode-band"``: one CVODE instance for the whole run, stopped at every tick
    (``tstop``), its step size, order and Jacobian carried; the inputs change between ticks. Returns final
    (F_H2, F_CO, F_E, F_W).
    """
    plant, ctrl = system.plant, system.controllers[0]
    cp = {k: np.asarray(v) for k, v in ctrl.loop_arrays(ctrl.params).items()}
    x = np.asarray(plant.initial_state(plant.params))
    u = np.asarray(plant.nominal_inputs(plant.params)).copy()
    idx = [plant.input_index(v.name) for v in ctrl.outputs]
    I, ts = np.zeros(2), ctrl.sample_time
    n, sig, h = int(round(horizon / ts)), system.signals, None
    uref = [jnp.asarray(u)]
    cv = None
    if backend.startswith("cvode"):
        cv = _cvode(model, uref, rtol, atol, "band" if backend == "cvode-band" else "sparse")
        cv.init_step(0.0, x)
    for k in range(n + 1):
        t = k * ts
        y = model.g(x, uref[0])
        r = np.array([float(sig[ref.REFERENCES[0]](t)), float(sig[ref.REFERENCES[1]](t))])
        e = r - y[:2]
        v = cp["u0"] + cp["kp"] * e + cp["ki"] * I
        uc = np.clip(v, cp["u_min"], cp["u_max"])
        wind = ((v > cp["u_max"]) & (e * cp["ki"] > 0)) | ((v < cp["u_min"]) & (e * cp["ki"] < 0))
        I = np.where(wind, I, I + ts * e)
        u[idx] = uc
        uref[0] = jnp.asarray(u)
        if k == n:
            break
        if cv is not None:
            sol = cv.step(t + ts, tstop=t + ts)
            ok, x = sol.success, sol.y
        else:
            uu = uref[0]
            sol = solve_ivp(lambda _t, z, uu=uu: model.f(z, uu), (t, t + ts), x, method="BDF", rtol=rtol,
                            atol=atol, jac=lambda _t, z, uu=uu: model.jac_matrix(z, uu), first_step=h)
            ok, x = sol.success, sol.y[:, -1]
            h = min(ts, sol.t[-1] - sol.t[-2]) if len(sol.t) > 1 else h
        if not ok:
            raise RuntimeError(f"{backend} failed at t = {t}: {sol.message}")
    return np.array([y[0], y[1], u[0], u[1]])
