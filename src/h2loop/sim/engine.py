"""The hybrid loop: discrete controllers with zero-order hold over a continuous plant.

At every base tick ``t_n = n·T``:

1. the scenario's signals are sampled, ``r_n``;
2. the plant is measured with the inputs still held from the previous tick, ``y_n = (x_n, g(t_n, x_n, u_{n-1}))``;
3. each controller whose sample time divides ``n`` steps, in the given order (later ones see the outputs of
   earlier ones among ``r``); the others hold their outputs;
4. the plant inputs ``u_n`` are assembled by name (controller outputs, else signals) and held on
   ``[t_n, t_{n+1})``; the sample ``(t_n, x_n, u_n, g(t_n, x_n, u_n), ...)`` is logged (``t_n⁺``);
5. the plant is integrated to ``t_{n+1}`` by the plan's solver (:class:`~h2loop.core.AbstractSolver`), whose
   state rides in the loop's carry (:class:`LoopCarry`) from tick to tick.

With ``plan.reductions`` the rows are not logged: each updates the running reductions (:mod:`.reductions`).
Ticks run under ``lax.scan`` (in small blocks, see :func:`_ticks_per_block`); the last tick ``n = N`` updates and
logs without integrating.
"""

from __future__ import annotations

from typing import NamedTuple

import jax
import jax.numpy as jnp
import numpy as np

from ..core import fastmath
from ..core.solver import SolverStatus
from . import reductions as rd
from .plan import Plan
from .solvers import RK4, PlantTicks

__all__ = ["run", "run_reduced", "LoopCarry"]

STATUS_MESSAGES = {s.value: s.message for s in SolverStatus}
"""Status code → what it means and what to try (:class:`~h2loop.core.SolverStatus`)."""


class LoopCarry(NamedTuple):
    """What one tick hands to the next."""

    x: jax.Array  # plant state at the tick
    u: jax.Array  # plant inputs held over the previous tick
    held: list  # each controller's held outputs
    cstates: list  # each controller's state
    solver: object  # the solver's state (:meth:`AbstractSolver.advance`)
    status: jax.Array | None  # worst SolverStatus so far (None: checked on the logged rows after the loop)
    fail: jax.Array | None  # first failing tick, -1 for none
    acc: tuple | None  # running reductions (:mod:`.reductions`), None when none are asked for


def run(plant, controllers, signals, pp, cps, plan: Plan, x0=None):
    """Run one simulation; return ``(rows, status, fail_tick)`` with ``rows`` of shape (n_logs + 1, n_cols).

    ``x0``: the plant's initial state when evaluated before the loop (None: ``plant.initial_state(pp)`` in it).
    Traced with the vectorisable ``log``/``cos`` of :mod:`h2loop.core.fastmath` when ``plan.batched``.
    """
    with fastmath.vector_math(plan.batched):
        rows, status, fail, _ = _run(plant, controllers, signals, pp, cps, plan, x0)
    return rows, status, fail


def run_reduced(plant, controllers, signals, pp, cps, plan: Plan):
    """Run one simulation logging nothing; return ``(values, status, fail_tick)`` of ``plan.reductions``."""
    with fastmath.vector_math(plan.batched):
        _, status, fail, values = _run(plant, controllers, signals, pp, cps, plan)
    return values, status, fail


def _updater(plant, controllers, signals, pp, cps, plan: Plan):
    """``update(n, x, u_prev, held, cstates) -> (u, held, cstates, row)``: steps 1-4 of the tick (module doc)."""
    tick, input_names = plan.tick, plan.input_names
    state_names = [v.name for v in plant.states]
    output_names = [v.name for v in plant.outputs]

    def measure(t, x, u):
        y = dict(zip(state_names, x, strict=True))
        out = plant.g(t, x, u, pp)
        y.update(zip(output_names, out, strict=True))
        return y, out

    def update(n, x, u_prev, held, cstates):
        t = n * tick
        r = {name: signals[name](t) for name in plan.signal_names}
        y, _ = measure(t, x, u_prev)
        bus = dict(r)
        new_held, new_states = [], []
        for i, c in enumerate(controllers):
            u_i, s_i = c.step(t, y, bus, cstates[i], cps[i])
            u_i = {v.name: jnp.asarray(u_i[v.name], dtype=float) for v in c.outputs}
            if plan.multiples[i] > 1:
                active = (n % plan.multiples[i]) == 0
                def hold(a, b, active=active):
                    return jnp.where(active, a, b)

                u_i = jax.tree_util.tree_map(hold, u_i, held[i])
                s_i = jax.tree_util.tree_map(hold, s_i, cstates[i])
            bus.update(u_i)
            new_held.append(u_i)
            new_states.append(s_i)
        u = jnp.stack([bus[name] for name in input_names]) if input_names else jnp.zeros((0,))
        _, out = measure(t, x, u)
        extra = [bus[key] for key in plan.extra_keys]
        row = jnp.concatenate([jnp.reshape(t, (1,)), x, u, out, jnp.asarray(extra, dtype=float).reshape(-1)])
        if plan.logged is not None:
            row = row[np.asarray(plan.logged, dtype=int)]
        return u, new_held, new_states, row

    return update


def _initial_carry(plant, controllers, signals, pp, cps, plan: Plan, solver, check_rows: bool,
                   x0=None) -> LoopCarry:
    x0 = jnp.asarray(plant.initial_state(pp) if x0 is None else x0, dtype=float)
    for idx, value in plan.initial:
        x0 = x0.at[idx].set(value)
    held0 = [c.initial_output(cp) for c, cp in zip(controllers, cps, strict=True)]
    held0 = [{v.name: jnp.asarray(h[v.name], dtype=float) for v in c.outputs}
             for c, h in zip(controllers, held0, strict=True)]
    cstates0 = [c.init(cp) for c, cp in zip(controllers, cps, strict=True)]
    bus0 = {name: signals[name](jnp.zeros(())) for name in plan.signal_names}
    for h in held0:
        bus0.update(h)
    u0 = jnp.stack([jnp.asarray(bus0[name], dtype=float) for name in plan.input_names]) if plan.input_names \
        else jnp.zeros((0,))
    acc = None if plan.reductions is None else rd.acc_init(plan.reductions)
    carry = LoopCarry(x0, u0, held0, cstates0, solver.init(plant, jnp.zeros(()), x0, u0, pp), None, None, acc)
    if not check_rows:
        carry = carry._replace(status=jnp.zeros((), jnp.int32), fail=jnp.asarray(-1, jnp.int32))
    return carry


def _tick(plant, plan: Plan, solver, update, pp, check_rows: bool):
    """``tick_fn(carry, n) -> (carry, row)``: one tick of the loop (steps 1-5 of the module doc)."""
    tick, red = plan.tick, plan.reductions

    def tick_fn(c: LoopCarry, n):
        u, held, cstates, row = update(n, c.x, c.u, c.held, c.cstates)
        x1, sstate, st = solver.advance(plant, n * tick, tick, c.x, u, pp, c.solver)
        acc = None if red is None else rd.acc_update(red, c.acc, rd.derive(plant, red, row, pp), tick, n)
        if check_rows:
            return LoopCarry(x1, u, held, cstates, sstate, None, None, acc), row
        bad = jnp.where(jnp.all(jnp.isfinite(x1)), SolverStatus.OK, SolverStatus.NONFINITE)
        st = jnp.maximum(st, bad.astype(jnp.int32))
        fail = jnp.where((c.fail < 0) & (st > 0), n, c.fail).astype(jnp.int32)
        return LoopCarry(x1, u, held, cstates, sstate, jnp.maximum(c.status, st), fail, acc), \
            (row if red is None else None)

    return tick_fn


def _solver(plan: Plan, signals):
    solver = plan.solver.batched() if plan.batched else plan.solver
    if isinstance(solver, RK4) and solver.hoist and plan.lanes > 1:
        solver = RK4(solver.step, pack=_pack_size(plan.lanes))
    if isinstance(solver, PlantTicks):  # the plant's own scheme samples the scenario's signals itself
        solver = solver.with_signals(signals)
    return solver


def _run(plant, controllers, signals, pp, cps, plan: Plan, x0=None):
    solver = _solver(plan, signals)
    tick, red = plan.tick, plan.reductions
    update = _updater(plant, controllers, signals, pp, cps, plan)
    # Fixed-step RK4 cannot fail by itself, so with every tick logged the finiteness of the state is checked
    # on the logged rows after the loop (row k holds x_k) instead of inside every tick.
    check_rows = isinstance(solver, RK4) and plan.log_every == 1 and red is None
    tick_fn = _tick(plant, plan, solver, update, pp, check_rows)
    if plan.checkpoint:
        tick_fn = jax.checkpoint(tick_fn)
    carry = _initial_carry(plant, controllers, signals, pp, cps, plan, solver, check_rows, x0)
    carry, rows = _scan(tick_fn, carry, plan)
    *_, last = update(jnp.asarray(plan.n_ticks), carry.x, carry.u, carry.held, carry.cstates)
    if check_rows:
        rows = jnp.concatenate([rows, last[None, :]], axis=0)
        bad = ~jnp.all(jnp.isfinite(rows[1:, _state_columns(plan, len(plant.states))]), axis=1)
        status = jnp.zeros((), jnp.int32)
        fail = jnp.where(jnp.any(bad), jnp.argmax(bad), -1).astype(jnp.int32)
    else:
        status, fail = carry.status, carry.fail
    values = None
    if red is None:
        rows = rows if check_rows else jnp.concatenate([rows, last[None, :]], axis=0)
        finite = jnp.all(jnp.isfinite(rows))
    else:
        acc = rd.acc_update(red, carry.acc, rd.derive(plant, red, last, pp), tick, plan.n_ticks)
        values = rd.acc_values(red, acc, plan.n_ticks * tick)
        finite = jnp.all(jnp.isfinite(values))
    status = jnp.maximum(status, jnp.where(finite, SolverStatus.OK, SolverStatus.NONFINITE).astype(jnp.int32))
    return rows, status, fail, values


def _state_columns(plan: Plan, n_states: int) -> np.ndarray:
    """Positions of the plant's state columns among the logged ones."""
    logged = range(len(plan.columns)) if plan.logged is None else plan.logged
    return np.asarray([k for k, i in enumerate(logged) if 1 <= i <= n_states], dtype=int)


def _scan(tick_fn, carry, plan: Plan, n0=0):
    """Run ``tick_fn`` over the ticks ``n0 … n0 + N−1``; return the carry and the logged rows (None when
    reducing)."""
    L = plan.log_every
    B = _ticks_per_block(plan)
    if plan.reductions is not None or (L == 1 and not B):
        return jax.lax.scan(tick_fn, carry, _shift(n0, jnp.arange(plan.n_ticks)))
    if L == 1:
        def ticks(carry, b):
            return jax.lax.scan(tick_fn, carry, _shift(n0, b * B + jnp.arange(B)))

        carry, rows = jax.lax.scan(ticks, carry, jnp.arange(plan.n_ticks // B))
        return carry, rows.reshape(plan.n_ticks, plan.width)

    def block(carry, b):
        def inner(c, j):
            c2, row = tick_fn(c[0], _shift(n0, b * L + j))
            return (c2, jnp.where(j == 0, row, c[1])), None

        (carry, row), _ = jax.lax.scan(inner, (carry, jnp.zeros(plan.width)), jnp.arange(L))
        return carry, row

    return jax.lax.scan(block, carry, jnp.arange(plan.n_ticks // L))


def _pack_size(lanes: int) -> int:
    """Numbers per packed vector of invariants (:mod:`.hoist`) for a tick traced in ``lanes`` lanes: 512 bytes
    over all lanes, see :func:`_ticks_per_block` (0, one vector, beyond 8 lanes: the buffers exceed it anyway)."""
    return 64 // lanes if lanes <= 8 else 0


def _shift(n0, n):
    """Tick indices ``n`` offset by ``n0`` (a segment's first tick; the unsegmented loop adds nothing)."""
    return n if isinstance(n0, int) and n0 == 0 else n0 + n


def _ticks_per_block(plan: Plan) -> int:
    """Ticks per inner loop whose logged rows fit in 512 bytes (0: a row alone is larger).

    Performance note (XLA on CPU): the thunk executor runs a loop body's kernels one after another on the
    calling thread only when every buffer it touches is at most 512 bytes (or it has at most 8 kernels);
    otherwise it dispatches them to the thread pool, which costs more than the small kernels themselves. A
    tick that writes into the whole table of logged rows is such a body, so the ticks run in blocks of ``B``
    whose rows (``B × n_cols`` numbers, each in ``plan.lanes`` lanes) stay under that size, and the blocks'
    small loop writes them.
    """
    cap = 512 // (8 * plan.width * plan.lanes)
    for b in range(min(cap, plan.n_ticks), 0, -1):
        if plan.n_ticks % b == 0:
            return b
    return 0
