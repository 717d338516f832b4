"""A single run in compiled segments: one compilation serves runs of every duration.

``simulate(..., segment=K)`` runs the hybrid loop (:mod:`.engine`) as repeated calls of one compiled program of
``K`` base ticks. The loop's carry (:class:`~.engine.LoopCarry`: plant state, held inputs, controller and
solver states, status) goes from one call to the next; the segment's first tick ``n0`` and the run's last tick
``N`` are traced arguments, so the program depends on ``K``, not on the duration. Ticks ``n ≥ N`` of the last
segment are skipped (``lax.cond``: the carry stays as it is) and their rows dropped; the closing sample at
``t_N`` is the same update without integration as in the unsegmented loop.

Every tick computes what the unsegmented loop computes, in the same order, so the results are those of the
unsegmented run up to the rounding of a differently compiled program (within the solver's tolerance). A study
that runs many lengths of one closed loop (García et al. 2012: 300 s to 25,000 s) compiles it once.
"""

from __future__ import annotations

import dataclasses

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np

from ..core import fastmath
from ..core.compiler import ENGINE_COMPILER_OPTIONS
from ..core.errors import ParameterError
from ..core.solver import SolverStatus
from .engine import _initial_carry, _scan, _solver, _tick, _updater
from .plan import Plan

__all__ = ["run_segments", "check_segment"]


def check_segment(segment, plan: Plan) -> int:
    """``segment`` as a number of ticks, checked: a whole number ≥ 1, a multiple of the logging interval."""
    if isinstance(segment, bool) or not isinstance(segment, int | np.integer) or segment < 1:
        raise ParameterError("segment", segment, "a whole number of base ticks >= 1")
    if segment % plan.log_every:
        raise ParameterError("segment", segment, f"a multiple of the {plan.log_every} ticks between logged rows")
    return int(segment)


@eqx.filter_jit(compiler_options=ENGINE_COMPILER_OPTIONS)
def _start(plant, controllers, signals, pp, cps, plan, x0=None):
    with fastmath.vector_math(plan.batched):
        solver = _solver(plan, signals)
        return _initial_carry(plant, controllers, signals, pp, cps, plan, solver, check_rows=False, x0=x0)


@eqx.filter_jit(compiler_options=ENGINE_COMPILER_OPTIONS)
def _segment(plant, controllers, signals, pp, cps, plan, carry, n0, n_end):
    """``(carry, rows, last)``: ticks ``n0 … n0 + K − 1`` (those before ``n_end``), then the sample at
    ``min(n0 + K, n_end)`` without integration."""
    with fastmath.vector_math(plan.batched):
        solver = _solver(plan, signals)
        update = _updater(plant, controllers, signals, pp, cps, plan)
        tick_fn = _tick(plant, plan, solver, update, pp, check_rows=False)
        width = plan.width

        def masked(c, n):
            return jax.lax.cond(n < n_end, tick_fn, lambda c, n: (c, jnp.zeros(width)), c, n)

        carry, rows = _scan(masked, carry, plan, n0)
        n_last = jnp.minimum(n0 + plan.n_ticks, n_end)
        *_, last = update(n_last, carry.x, carry.u, carry.held, carry.cstates)
    return carry, rows, last


def run_segments(plant, controllers, signals, pp, cps, plan: Plan, segment: int, x0=None):
    """``(rows, status, fail_tick)`` of the run ``plan`` in segments of ``segment`` ticks (as :func:`.engine.run`;
    ``x0``: the initial state when evaluated before, else the plant's in the first program)."""
    seg = dataclasses.replace(plan, n_ticks=segment)
    carry = _start(plant, controllers, signals, pp, cps, seg, x0)
    n_end = jnp.asarray(plan.n_ticks)
    parts, last = [], None
    for n0 in range(0, plan.n_ticks, segment):
        carry, rows, last = _segment(plant, controllers, signals, pp, cps, seg, carry, jnp.asarray(n0), n_end)
        parts.append(rows)
    rows = np.concatenate([np.asarray(r) for r in parts])[: plan.n_ticks // plan.log_every]
    rows = np.concatenate([rows, np.asarray(last)[None, :]])
    status = int(carry.status)
    if not np.all(np.isfinite(rows)):
        status = max(status, int(SolverStatus.NONFINITE))
    return rows, status, int(carry.fail)
