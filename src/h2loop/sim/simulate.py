"""``simulate`` and ``batch``: the one thin call that composes plant, controllers and scenario."""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Sequence

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np

from ..core.compiler import BATCH_COMPILER_OPTIONS, ENGINE_COMPILER_OPTIONS
from ..core.controller import AbstractController
from ..core.errors import H2loopError, ParameterError, SimulationError
from ..core.plant import AbstractPlant
from ..core.scenario import Scenario
from ..core.trajectory import Trajectory
from .checks import check_params, check_signals
from .engine import STATUS_MESSAGES, run
from .plan import make_plan
from .segments import check_segment, run_segments
from .solvers import PlantTicks, from_options

__all__ = ["simulate", "batch", "stack", "status_message"]


def _controllers(controller) -> tuple:
    if controller is None:
        return ()
    if isinstance(controller, AbstractController):
        return (controller,)
    if isinstance(controller, Sequence) and all(isinstance(c, AbstractController) for c in controller):
        return tuple(controller)
    raise H2loopError(f"controller must be an AbstractController or a sequence of them, not {controller!r}")


def _as_array(a):
    # numpy for plain numbers (jnp.asarray costs a dispatch per leaf); JAX arrays and tracers stay JAX
    if isinstance(a, jax.Array):
        a = _strong_leaf(a)
        return a if a.dtype == jnp.result_type(float) or a.dtype == bool else jnp.asarray(a, dtype=float)
    return np.asarray(a) if isinstance(a, (bool, np.bool_)) else np.asarray(a, dtype=float)


def _as_arrays(tree):
    return jax.tree_util.tree_map(_as_array, tree)


def _strong_leaf(a):
    if isinstance(a, jax.Array) and getattr(a, "weak_type", False):
        return jnp.asarray(a, dtype=a.dtype)
    return a


def _strong(tree):
    """``tree`` with its weakly typed JAX arrays (``jnp.asarray`` of a Python number) made strong. A weak and a
    strong f64 leaf trace to different programs: a study that builds the same loop's parameters or signals both
    ways would otherwise compile that loop twice."""
    return jax.tree_util.tree_map(_strong_leaf, tree)


def _loop_arg(tree):
    """A plant or controllers as the compiled loop takes them: weak arrays made strong, and the Python numbers
    of their ``params`` (the loop reads the traced copies ``pp``/``cps``) as numpy scalars, which
    ``equinox.filter_jit`` traces instead of keying its cache on them: a system built from another parameter
    set reuses the trace (hung2020 traced its four batch loops again, about 1 s each, for the fitted set's
    column). Other Python numbers (sample times, settings) stay static."""
    def leaf(path, a):
        if type(a) is float and any(getattr(k, "name", None) == "params" for k in path):
            return np.float64(a)
        return _strong_leaf(a)

    return jax.tree_util.tree_map_with_path(leaf, tree)


@eqx.filter_jit(compiler_options=ENGINE_COMPILER_OPTIONS)
def _run_single(plant, controllers, signals, pp, cps, plan, x0=None):
    return run(plant, controllers, signals, pp, cps, plan, x0)


def _initial_state(plant, pp):
    """The initial state evaluated before the loop, for a plant with a costly one (else None: in the loop).

    Called outside the loop's program (under an outer trace it is traced there), so a plant whose
    ``initial_state`` runs its own jit-compiled solve (the reformer's node marching) compiles that once per
    process instead of once inside every loop (the reformer's loops: about 1 s of compilation each)."""
    return jnp.asarray(plant.initial_state(pp), dtype=float) if plant.costly_initial_state else None


@eqx.filter_jit(compiler_options=BATCH_COMPILER_OPTIONS)
def _run_batch(plant, controllers, signals, pp, cps, plan, axes):
    return jax.vmap(lambda a, b: run(plant, controllers, signals, a, b, plan), in_axes=axes)(pp, cps)


def _prepare(plant, controller, scenario, plant_params, controller_params):
    if not isinstance(plant, AbstractPlant):
        raise H2loopError(f"plant must be an AbstractPlant, not {type(plant).__name__}")
    if not isinstance(scenario, Scenario):
        raise H2loopError(f"scenario must be a Scenario, not {type(scenario).__name__}")
    ctrls = _controllers(controller)
    solver = from_options(scenario.solver)
    if plant.own_ticks and not isinstance(solver, PlantTicks):
        raise ParameterError("simulation.solver", solver.name, f'"cosim" ({type(plant).__name__} brings its own '
                             "tick scheme)")
    plan = make_plan(plant, ctrls, scenario)
    check_signals(plan, scenario, plant, ctrls)
    if plant_params is not None:
        check_params(plant_params, plant.params, f"plant_params ({type(plant).__name__})")
    pp = _as_arrays(plant.params if plant_params is None else plant_params)
    if controller_params is None:
        cps = tuple(_as_arrays(c.params) for c in ctrls)
    else:
        cps = tuple(controller_params) if len(ctrls) != 1 or isinstance(controller_params, tuple) and \
            len(controller_params) == 1 else (controller_params,)
        if len(ctrls) == 1 and isinstance(controller_params, tuple) and not isinstance(ctrls[0].params, tuple):
            cps = controller_params  # a tuple for one controller whose parameters are not a tuple: one per entry
        if len(cps) != len(ctrls):
            raise H2loopError(f"controller_params has {len(cps)} entries for {len(ctrls)} controllers")
        for i, (c, given) in enumerate(zip(ctrls, cps, strict=True)):
            where = "controller_params" + (f"[{i}]" if len(ctrls) > 1 else "")
            check_params(given, c.params, f"{where} ({type(c).__name__})")
        cps = tuple(_as_arrays(c) for c in cps)
    return ctrls, plan, pp, cps


def simulate(plant, controller=None, scenario: Scenario | None = None, *, plant_params=None,
             controller_params=None, segment: int | None = None) -> Trajectory:
    """Simulate ``plant`` under ``controller`` (one, several, or ``None``) through ``scenario``.

    Parameters
    ----------
    plant : AbstractPlant
    controller : AbstractController, sequence of them, or None
        Several controllers may have different sample times (whole multiples of the fastest); they step in
        the given order, later ones seeing the outputs of earlier ones.
    scenario : Scenario
    plant_params, controller_params : pytree, optional
        Numbers to use instead of ``plant.params`` / each controller's ``params`` (same structure).
    segment : int, optional
        Run the loop as repeated calls of one compiled program of this many base ticks (a multiple of the
        ticks between logged rows), so that runs of any duration share one compilation
        (:mod:`h2loop.sim.segments`); results as without it, within the solver's tolerance.

    Returns
    -------
    Trajectory
        Every state, input, output, controller output and signal by label at the logging times.

    Raises
    ------
    SimulationError
        When the solver fails or the state becomes non-finite; the message says when and what to try.

    See Also
    --------
    batch : the same run for many parameter sets at once.
    h2loop.sim.solvers : the solver objects a scenario may take.

    Examples
    --------
    A first-order lag ``x' = -x + u`` after a unit step, against ``1 - exp(-t)``:

    >>> import math
    >>> import h2loop
    >>> from h2loop.core import Scenario, SolverOptions, Step
    >>> from h2loop.models import LinearPlant
    >>> lag = LinearPlant([[-1.0]], [[1.0]], states=[("x", "-")], inputs=[("u", "-")])
    >>> sc = Scenario(5.0, {"u": Step(0.0, 0.0, 1.0)}, solver=SolverOptions("rk4", step=0.01), tick=0.1)
    >>> tr = h2loop.simulate(lag, None, sc)
    >>> tr.names
    ('time [s]', 'x [-]', 'u [-]', 'y1 [-]')
    >>> len(tr.t), bool(abs(tr["x [-]"][-1] - (1 - math.exp(-5.0))) < 1e-9)
    (51, True)
    """
    if scenario is None:
        raise H2loopError("simulate() needs a scenario")
    ctrls, plan, pp, cps = _prepare(plant, controller, scenario, plant_params, controller_params)
    signals, ctrls = _strong(dict(scenario.signals)), _loop_arg(ctrls)
    t0 = time.perf_counter()
    x0 = _initial_state(plant, pp)
    if segment is None:
        rows, status, fail = _run_single(_loop_arg(plant), ctrls, signals, pp, cps, plan, x0)
        rows = np.asarray(rows)
        status, fail = int(status), int(fail)
    else:
        rows, status, fail = run_segments(_loop_arg(plant), ctrls, signals, pp, cps, plan, check_segment(segment, plan),
                                          x0)
    wall = time.perf_counter() - t0
    if status:
        when = f" at t = {fail * plan.tick:g} s" if fail >= 0 else ""
        raise SimulationError(f"simulation of {type(plant).__name__} failed{when}: {STATUS_MESSAGES[status]}")
    cols = {name: rows[:, i] for i, name in enumerate(plan.columns)}
    return Trajectory(cols, np.asarray(status), _meta(plan, wall))


def batch(plant, controller=None, scenario: Scenario | None = None, *, plant_params=None,
          controller_params=None) -> Trajectory:
    """Run the same simulation for N parameter sets at once (``jax.vmap``), identical to N single runs.

    ``plant_params`` and/or ``controller_params`` carry a leading axis of length N on every leaf (see
    :func:`stack`); the one not given is shared by all designs. Failed designs are not raised: their status
    (``Trajectory.status``, 0 = ok) says what went wrong (:func:`status_message`).

    See Also
    --------
    simulate : one run; stack : parameter sets stacked into one batched pytree;
    h2loop.sim.batch_reduce : maxima, means, finals and integrals per design without logging every tick.

    Examples
    --------
    The lag ``x' = a x + u`` for ``a = -1`` and ``a = -2``: finals ``1 - exp(-5)`` and ``(1 - exp(-10)) / 2``.

    >>> import numpy as np
    >>> import h2loop
    >>> from h2loop.core import Scenario, SolverOptions, Step
    >>> from h2loop.models import LinearPlant
    >>> from h2loop.sim import stack
    >>> lag = LinearPlant([[-1.0]], [[1.0]], states=[("x", "-")], inputs=[("u", "-")])
    >>> designs = stack([{**lag.params, "A": np.array([[-a]])} for a in (1.0, 2.0)])
    >>> sc = Scenario(5.0, {"u": Step(0.0, 0.0, 1.0)}, solver=SolverOptions("rk4", step=0.01), tick=0.1)
    >>> tr = h2loop.batch(lag, None, sc, plant_params=designs)
    >>> tr.batch_size, tr.status.tolist()
    (2, [0, 0])
    >>> np.round(tr["x [-]"][:, -1], 6).tolist()
    [0.993262, 0.499977]
    """
    if scenario is None:
        raise H2loopError("batch() needs a scenario")
    if plant_params is None and controller_params is None:
        raise H2loopError("batch() needs batched plant_params and/or controller_params")
    ctrls, plan, pp, cps = _prepare(plant, controller, scenario, plant_params, controller_params)
    axes = (0 if plant_params is not None else None, 0 if controller_params is not None else None)
    sizes = {np.shape(leaf)[0] for tree, ax in zip((pp, cps), axes, strict=True) if ax is not None
             for leaf in jax.tree_util.tree_leaves(tree)}
    if len(sizes) != 1:
        raise H2loopError(f"batched parameters need one common leading axis; found lengths {sorted(sizes)}")
    t0 = time.perf_counter()
    plan = dataclasses.replace(plan, batched=True)
    rows, status, fail = _run_batch(_loop_arg(plant), _loop_arg(ctrls), _strong(dict(scenario.signals)), pp, cps, plan,
                                    axes)
    rows = np.asarray(rows)
    wall = time.perf_counter() - t0
    cols = {name: rows[:, :, i] for i, name in enumerate(plan.columns)}
    meta = _meta(plan, wall) | {"fail_time [s]": np.where(np.asarray(fail) >= 0, np.asarray(fail) * plan.tick,
                                                          np.nan)}
    return Trajectory(cols, np.asarray(status), meta)


def stack(trees):
    """Stack a list of parameter pytrees (same structure) into one batched pytree with a leading axis."""
    trees = list(trees)
    if not trees:
        raise H2loopError("stack() needs at least one parameter set")
    def stack_leaf(path, *xs):
        try:
            first = np.asarray(xs[0])
            dtype = bool if first.dtype == np.bool_ else float
            return jnp.asarray(np.stack([np.asarray(x, dtype=dtype) for x in xs]))
        except (TypeError, ValueError):
            bad = next((x for x in xs if not _is_number(x)), xs[0])
            raise H2loopError(f"stack(): {jax.tree_util.keystr(path)} = {bad!r} is not a number (valid: numbers or "
                              "arrays of one shape across the designs)") from None

    return jax.tree_util.tree_map_with_path(stack_leaf, *trees)


def _is_number(x) -> bool:
    try:
        return np.asarray(x).dtype.kind in "biuf"
    except (TypeError, ValueError):
        return False


def status_message(code: int) -> str:
    """What a status code of :func:`batch` means."""
    return STATUS_MESSAGES.get(int(code), f"unknown status {code}")


def _meta(plan, wall):
    return {"tick [s]": plan.tick, "solver": plan.method, "steps per tick": plan.steps_per_tick,
            "ticks": plan.n_ticks, "wall time [s]": wall}
