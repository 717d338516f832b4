"""The runs of García et al. (2012) as declared cases, each run through :func:`h2loop.studies.case.run_case`.

Every run, closed loop of any structure or open-loop step, uses the same signal layout (two-level
:class:`~h2loop.core.Steps` for both set-points and all six inputs) and the same controller,
:class:`~.pairing.PairingPI`, whose pairing is a parameter: runs of the same length share one compiled loop
whatever the structure (the optimisation tuner's five structures compile once; the open-loop steps reuse
structure 1's 1000 s loop). A :class:`LoopCase` is a :class:`~h2loop.studies.case.Case` (name, scenario,
section) with the system it runs on: the plant (from an operating point, for OP1-OP4) and the PairingPI of
its structure and gains.
"""

from __future__ import annotations

import dataclasses
from concurrent.futures import ThreadPoolExecutor

import equinox as eqx
import jax.numpy as jnp
import numpy as np

from ...core import Scenario, Steps
from ...core.errors import H2loopError
from ...systems import reformer as ref
from ...systems.base import System
from ..case import Case, CaseRun, run_case
from .model import INPUT_NAMES, SEGMENT, SOLVER, SOLVER_BY_STRUCTURE, Context
from .pairing import PairingPI, open_loop_params, pairing_params

__all__ = ["Setup", "FULL", "QUICK", "LoopCase", "step_case", "loop_case", "run", "run_all", "refs"]


@dataclasses.dataclass(frozen=True)
class Setup:
    """What one reproduction runs: the structures, the open-loop horizon, the operating points, the
    optimisation budget and whether the set-point scenarios are shortened."""

    quick: bool
    structures: tuple[int, ...]
    open_loop: float
    """Duration of the open-loop steps [s]."""
    ops: int
    """How many of OP1-OP4 start structure 1."""
    evaluations: int
    """Closed-loop runs the optimisation tuner may use per structure."""

    def scenario(self, s: int) -> dict:
        """The set-point test of structure ``s`` (``duration``, ``H2`` and ``CO`` as (time, change))."""
        sc = dict(ref.SETPOINT_SCENARIOS[s])
        if self.quick:
            sc.update(duration=500.0, H2=(250.0, sc["H2"][1]), CO=(50.0, sc["CO"][1]))
        return sc

    def step_inputs(self) -> tuple[str, ...]:
        """The inputs stepped by +1 % for the tuning (those of the structures run), sorted."""
        if self.quick:
            return ("F_E", "F_W")
        return tuple(sorted({n for s in ref.STRUCTURES for n in ref.STRUCTURES[s]}))


FULL = Setup(False, tuple(ref.STRUCTURES), 1000.0, 4, 20)
QUICK = Setup(True, (1,), 300.0, 1, 15)
"""Quick: structure 1 only, 300 s open-loop steps, 500 s set-point tests, OP1 only, 15 runs of the tuner."""


def refs(sc: dict) -> tuple:
    """The two reference steps ``((t, 1, 1 + d) for H2, (t, 1, 1 + d) for CO)`` of a set-point scenario."""
    return ((sc["H2"][0], 1.0, 1.0 + sc["H2"][1]), (sc["CO"][0], 1.0, 1.0 + sc["CO"][1]))


@dataclasses.dataclass(frozen=True)
class LoopCase(Case):
    """A case with the system it runs on (the plant and the PairingPI of its structure and gains)."""

    system: System | None = None
    structure: int = 0
    """Table 1's structure of the loops (0: open loop)."""
    gains: tuple[float, ...] = ()
    """(kp1, ki1, kp2, ki2) of the loops (empty: open loop)."""


def _signals(y0, u0, refs_, dist):
    """Two-level steps for both references and all six inputs (those a loop writes stay at their operating
    value; the signal layout is the same for every structure, so is the compiled loop)."""
    sig = {}
    for name, y, (t, a, b) in zip(ref.REFERENCES, y0, refs_, strict=True):
        sig[name] = Steps([0.0, t], [y * a, y * b])
    for i, n in enumerate(INPUT_NAMES):
        t, a, b = dist.get(n, (1.0, 1.0, 1.0))
        sig[n] = Steps([0.0, t], [u0[i] * a, u0[i] * b])
    return sig


def _held(sig) -> np.ndarray:
    """The six input signals at t = 0 (what the plant sees before the first tick)."""
    return np.array([float(sig[n](0.0)) for n in INPUT_NAMES])


def step_case(ctx: Context, name: str, input_: str, rel: float, duration: float, section: str = "") -> LoopCase:
    """Open-loop step ``rel`` of input ``input_`` at t = 0 from nominal.

    Run as a :class:`PairingPI` with no loop (every input follows its signal, the references are unused), so
    it shares the closed loops' compiled program of the same length.
    """
    sig = {r: Steps([0.0, duration], [y, y]) for r, y in zip(ref.REFERENCES, ctx.y0, strict=True)}
    sig |= {
        n: Steps([-1.0, 0.0], [ctx.u0[i], ctx.u0[i] * (1 + rel * (n == input_))])
        for i, n in enumerate(INPUT_NAMES)
    }
    cp = open_loop_params(_held(sig))
    system = System(ctx.plant, (PairingPI(cp, ref.REFERENCES, 1.0),))
    return LoopCase(name, Scenario(duration, sig, solver=SOLVER), section=section, system=system,
                    segment=SEGMENT)


def loop_case(ctx: Context, name: str, structure: int, gains, duration: float, refs_=None, dist=None, u_op=None,
              section: str = "") -> LoopCase:
    """Closed loop of ``structure`` with ``gains`` (kp1, ki1, kp2, ki2).

    ``refs_``: ((t, a, b) for H2, (t, a, b) for CO): the reference goes from ``a y0`` to ``b y0`` at t.
    ``dist``: {input: (t, a, b)} steps of non-manipulated inputs (× nominal). ``u_op``: start from the
    steady state of other inputs (an operating point; references and the controller bias follow it).
    """
    refs_ = refs_ or ((duration, 1.0, 1.0), (duration, 1.0, 1.0))
    pi = ref.make_controller(ctx.params, structure, gains)  # validates the gains and sets the limits
    plant = ctx.plant
    cp = {loop: dict(v) for loop, v in pi.params.items()}
    y0, u0 = ctx.y0, ctx.u0
    if u_op is not None:
        u0 = np.asarray(u_op, dtype=float)
        pp = dict(ctx.plant.params)
        pp["nominal"] = {n: jnp.asarray(u0[i]) for i, n in enumerate(INPUT_NAMES)}
        plant = eqx.tree_at(lambda m: m.params, ctx.plant, pp)
        for i, n in enumerate(ref.STRUCTURES[structure]):
            cp[f"loop{i + 1}"]["u0"] = jnp.asarray(u0[INPUT_NAMES.index(n)])
        y0 = ctx.steady(u0)[0]
    sig = _signals(y0, u0, refs_, dist or {})
    cp = pairing_params(pi, _held(sig)) | {"u0": jnp.stack([cp[f"loop{i + 1}"]["u0"] for i in range(len(cp))])}
    system = System(plant, (PairingPI(cp, ref.REFERENCES, pi.sample_time),))
    solver = SOLVER_BY_STRUCTURE.get(structure, SOLVER)
    return LoopCase(name, Scenario(duration, sig, solver=solver), section=section, system=system,
                    structure=structure, gains=tuple(map(float, gains)), segment=SEGMENT)


def run(case: LoopCase) -> CaseRun:
    """Run ``case`` on its own system (:func:`~h2loop.studies.case.run_case`: one :func:`h2loop.sim.simulate`)."""
    if case.system is None:
        raise H2loopError(f"case {case.name!r} has no system (build it with step_case or loop_case)")
    return run_case(lambda params: case.system, None, case)


def run_all(cases) -> dict[str, CaseRun]:
    """``{case name: run}``, two at a time on two threads (JAX releases the GIL while compiled code runs; the
    runs are independent, so the numbers do not depend on the order)."""
    cases = list(cases)
    with ThreadPoolExecutor(max_workers=2) as pool:
        return {c.name: r for c, r in zip(cases, pool.map(run, cases), strict=True)}
