"""The simulations and steady-state analyses of the garcia2012 study (García et al. 2012; spec reformer.md).

One :class:`Context` per parameter set holds the plant, its nominal point and a jitted steady-state map.
Every run, closed loop of any structure or open-loop step, uses the same signal layout (two-level
:class:`Steps` for both set-points and all six inputs) and the same controller,
:class:`~h2loop.studies.garcia2012_pairing.PairingPI`, whose pairing is a parameter: runs of the same
length share one compiled loop whatever the structure (the optimisation tuner's five structures compile
once; the open-loop steps reuse structure 1's 1000 s loop).
"""

from __future__ import annotations

import dataclasses

import jax
import jax.numpy as jnp
import numpy as np

from ..analysis import fit_fopdt, simc, ziegler_nichols
from ..core import Scenario, SolverOptions, Steps
from ..models.reformer import march
from ..models.reformer.reactor import INPUTS
from ..sim import simulate
from ..systems import reformer as ref
from .garcia2012_pairing import PairingPI, open_loop_params, pairing_params

__all__ = [
    "Context",
    "context",
    "reachability",
    "open_loop_step",
    "tune",
    "closed_loop",
    "change_metrics",
    "INPUT_NAMES",
    "OUTPUT_NAMES",
]

INPUT_NAMES = tuple(v.name for v in INPUTS)
OUTPUT_NAMES = ("F_H2", "F_CO")
SOLVER = SolverOptions("ros34pw2", rtol=1e-6, atol=1e-10)
SOLVER_BY_STRUCTURE = {5: SolverOptions("rosenbrock", rtol=1e-6, atol=1e-10)}
"""Structure 5's closed loop keeps ROS3: under ROS34PW2 it takes 6-7 steps per 1 s tick after about 1000 s (2.6 ms
of CPU per tick against ROS3's 0.11 ms); ROS34PW2 is 2-6x faster than ROS3 on the other structures."""
SEGMENT = 500
"""Ticks per compiled segment (``simulate(..., segment=)``): runs of every length share one compiled loop."""


@dataclasses.dataclass
class Context:
    """The plant, its nominal inputs/outputs and the steady outlet map ``y_ss(U)`` (rows of inputs)."""

    params: object
    plant: object
    u0: np.ndarray
    y0: np.ndarray
    outlet: object

    def steady(self, U) -> np.ndarray:
        """Steady (F_H2, F_CO) for input rows ``U`` (shape (k, 6) or (6,))."""
        U = np.atleast_2d(np.asarray(U, dtype=float))
        return np.asarray(self.outlet(jnp.asarray(U)))[:, [3, 4]]


def context(params) -> Context:
    """Build the study context from a ``garcia2012`` parameter set."""
    plant = ref.make_plant(params)
    p = plant.params
    outlet = jax.jit(jax.vmap(lambda u: march(u, p, plant.nodes)[0][2, -1]))
    u0 = np.asarray(plant.nominal_inputs(p))
    ctx = Context(params, plant, u0, np.zeros(2), outlet)
    ctx.y0 = ctx.steady(u0)[0]
    return ctx


def reachability(ctx: Context, structure: int, d_h2: float, d_co: float, G=None, iters: int = 40) -> dict:
    """Steady inputs that put (F_H2, F_CO) at ``y0 (1 + d)`` with the structure's two inputs (Newton).

    Newton on the relative moves of the two inputs, damped to 20 % per iteration, inside the physical range
    (flows −90 %…+200 %, temperatures 400…900 K). Returns the moves [%] when a steady solution exists,
    whether they lie within the actuator limits (spec §15), and the small-signal estimate ``G_s⁻¹ Δy``
    from the scaled gain matrix ``G`` (2 × 6) when given.
    """
    names = ref.STRUCTURES[structure]
    idx = [INPUT_NAMES.index(n) for n in names]
    target = np.array([1 + d_h2, 1 + d_co])
    lim = [ref.limits(ctx.params, n) for n in names]
    lo = np.array([a for a, _ in lim]) / ctx.u0[idx] - 1
    hi = np.array([b for _, b in lim]) / ctx.u0[idx] - 1
    pairs = list(zip(names, idx, strict=True))
    flow = [ref.unit(n) == "mol/s" for n in names]  # a flow, else a temperature [K]
    phys_lo = np.array([-0.9 if f else 400.0 / ctx.u0[i] - 1 for f, (_, i) in zip(flow, pairs, strict=True)])
    phys_hi = np.array([2.0 if f else 900.0 / ctx.u0[i] - 1 for f, (_, i) in zip(flow, pairs, strict=True)])
    z = np.zeros(2)  # relative moves of the two inputs
    ok = False
    eps = 1e-4
    for _ in range(iters):
        U = np.tile(ctx.u0, (3, 1))
        U[:, idx] *= 1 + z
        U[1, idx[0]] = ctx.u0[idx[0]] * (1 + z[0] + eps)
        U[2, idx[1]] = ctx.u0[idx[1]] * (1 + z[1] + eps)
        Y = ctx.steady(U) / ctx.y0
        r = Y[0] - target
        if np.max(np.abs(r)) < 1e-9:
            ok = True
            break
        J = np.stack([(Y[1] - Y[0]) / eps, (Y[2] - Y[0]) / eps], axis=1)
        try:
            dz = np.linalg.solve(J, -r)
        except np.linalg.LinAlgError:
            break
        dz *= min(1.0, 0.2 / max(np.max(np.abs(dz)), 1e-300))
        z = np.clip(z + dz, phys_lo, phys_hi)
    linear = None
    if G is not None:
        linear = (100 * np.linalg.solve(np.asarray(G)[:, idx], np.array([d_h2, d_co]))).tolist()
    inside = bool(ok and np.all(z >= lo - 1e-12) and np.all(z <= hi + 1e-12))
    return {
        "structure": structure,
        "inputs": names,
        "d_H2 [%]": 100 * d_h2,
        "d_CO [%]": 100 * d_co,
        "converged": ok,
        "moves [%]": (100 * z).tolist() if ok else None,
        "linear moves [%]": linear,
        "within_limits": inside,
        "limits [%]": [(100 * lo).tolist(), (100 * hi).tolist()],
    }


def _signals(ctx, structure, refs, dist):
    """Two-level steps for both references and all six inputs (those a loop writes stay at their operating
    value; the signal layout is the same for every structure, so is the compiled loop)."""
    sig = {}
    for name, y, (t, a, b) in zip(ref.REFERENCES, ctx.y0, refs, strict=True):
        sig[name] = Steps([0.0, t], [y * a, y * b])
    for i, n in enumerate(INPUT_NAMES):
        t, a, b = dist.get(n, (1.0, 1.0, 1.0))
        sig[n] = Steps([0.0, t], [ctx.u0[i] * a, ctx.u0[i] * b])
    return sig


def _held(sig) -> np.ndarray:
    """The six input signals at t = 0 (what the plant sees before the first tick)."""
    return np.array([float(sig[n](0.0)) for n in INPUT_NAMES])


def _controller(params, sample_time: float = 1.0) -> PairingPI:
    return PairingPI(params, ref.REFERENCES, sample_time)


def open_loop_step(ctx: Context, name: str, rel: float, duration: float):
    """Open-loop response (t, F_H2, F_CO) to a step ``rel`` of input ``name`` at t = 0 from nominal.

    Run as a :class:`PairingPI` with no loop (every input follows its signal, the references are unused), so
    it shares the closed loops' compiled program of the same length.
    """
    sig = {r: Steps([0.0, duration], [y, y]) for r, y in zip(ref.REFERENCES, ctx.y0, strict=True)}
    sig |= {
        n: Steps([-1.0, 0.0], [ctx.u0[i], ctx.u0[i] * (1 + rel * (n == name))])
        for i, n in enumerate(INPUT_NAMES)
    }
    cp = open_loop_params(_held(sig))
    tr = simulate(ctx.plant, _controller(cp), Scenario(duration, sig, solver=SOLVER), controller_params=cp,
                  segment=SEGMENT)
    return tr.t, np.asarray(tr["F_H2 [mol/s]"]), np.asarray(tr["F_CO [mol/s]"])


def tune(ctx: Context, structure: int, steps: dict) -> dict:
    """ZN reaction-curve and SIMC PI settings of both loops from FOPDT fits of open-loop steps.

    ``steps[input] = (t, F_H2, F_CO, rel)``. The FOPDT is fitted (``tangent`` for ZN, as the paper's
    reaction curve; ``least_squares`` for SIMC) to the paired output, its final value the exact new steady
    state. SIMC uses τc = max(2L, T/3): twice the dead time (Skogestad's robust choice, for the loop
    interaction, λ11 ≈ 0.8 in structure 1), and for the slow furnace loops (T ≈ 1400 s) no faster than a
    third of the open-loop time constant, so the temperature moves stay moderate. Gains in absolute SI.
    """
    out = {}
    for loop, (name, k) in enumerate(zip(ref.STRUCTURES[structure], (1, 2), strict=True)):
        t, h2, co, rel = steps[name]
        y = (h2, co)[loop]
        i = INPUT_NAMES.index(name)
        du = ctx.u0[i] * rel
        u1 = ctx.u0.copy()
        u1[i] += du
        yf = float(ctx.steady(u1)[0, loop])
        fits = {}
        for method in ("tangent", "least_squares"):
            try:
                fits[method] = fit_fopdt(t, y, du, 0.0, y_final=yf, method=method)
            except ValueError as e:  # a response that an FOPDT cannot describe
                fits[method] = str(e)
        zn = ziegler_nichols(fits["tangent"], "PI") if not isinstance(fits["tangent"], str) else None
        fo = fits["least_squares"]
        sm = simc(fo, max(2.0 * fo.dead_time, fo.time_constant / 3)) if not isinstance(fo, str) else None
        out[f"loop{k}"] = {"input": name, "output": OUTPUT_NAMES[loop], "fopdt": fits, "zn": zn, "simc": sm}
    return out


def closed_loop(ctx: Context, structure: int, gains, duration: float, refs=None, dist=None, u_op=None):
    """Closed loop of ``structure`` with ``gains`` (kp1, ki1, kp2, ki2).

    ``refs``: ((t, a, b) for H2, (t, a, b) for CO): the reference goes from ``a y0`` to ``b y0`` at t.
    ``dist``: {input: (t, a, b)} steps of non-manipulated inputs (× nominal). ``u_op``: start from the
    steady state of other inputs (an operating point; references and the controller bias follow it).
    """
    refs = refs or ((duration, 1.0, 1.0), (duration, 1.0, 1.0))
    pi = ref.make_controller(ctx.params, structure, gains)  # validates the gains and sets the limits
    pp = dict(ctx.plant.params)
    cp = {loop: dict(v) for loop, v in pi.params.items()}
    y0 = ctx.y0
    if u_op is not None:
        u_op = np.asarray(u_op, dtype=float)
        pp["nominal"] = {n: jnp.asarray(u_op[i]) for i, n in enumerate(INPUT_NAMES)}
        for i, n in enumerate(ref.STRUCTURES[structure]):
            cp[f"loop{i + 1}"]["u0"] = jnp.asarray(u_op[INPUT_NAMES.index(n)])
        y0 = ctx.steady(u_op)[0]
    sub = dataclasses.replace(ctx, y0=y0, u0=ctx.u0 if u_op is None else u_op)
    sig = _signals(sub, structure, refs, dist or {})
    cp = pairing_params(pi, _held(sig)) | {"u0": jnp.stack([cp[f"loop{i + 1}"]["u0"] for i in range(len(cp))])}
    tr = simulate(
        ctx.plant, _controller(cp, pi.sample_time),
        Scenario(duration, sig, solver=SOLVER_BY_STRUCTURE.get(structure, SOLVER)), plant_params=pp,
        controller_params=cp, segment=SEGMENT
    )
    return tr


def change_metrics(
    ctx: Context, tr, structure: int, t_change: float, t_end: float, which: int, y0=None, u_nom=None
) -> dict:
    """Settling time, overshoot and input moves after a set-point change of loop ``which`` (0 H2, 1 CO).

    Settling: both outputs within ``0.02 |Δr/r|`` (relative) of their references for good, counted from
    the change; overshoot in % of the change; moves of both manipulated inputs in % of nominal at the end
    of the window, with a flag for an input at its limit.
    """
    y0 = ctx.y0 if y0 is None else y0
    u_nom = ctx.u0 if u_nom is None else u_nom
    t = tr.t
    m = (t >= t_change - 1e-9) & (t < t_end - 1e-9)  # up to the next change (exclusive)
    ys = [np.asarray(tr[f"{n} [mol/s]"])[m] for n in OUTPUT_NAMES]
    rs = [np.asarray(tr[ref.column(n)])[m] for n in ref.REFERENCES]
    r_before = float(np.asarray(tr[ref.column(ref.REFERENCES[which])])[np.flatnonzero(t < t_change)[-1]])
    r_after = float(rs[which][-1])
    rel = abs(r_after / r_before - 1)
    band = 0.02 * rel
    err = np.max(np.stack([np.abs(y / r - 1) for y, r in zip(ys, rs, strict=True)]), axis=0)
    outside = np.flatnonzero(err > band)
    tt = t[m]
    if outside.size == 0:
        ts = 0.0
    elif outside[-1] == len(tt) - 1:
        ts = float("nan")  # not settled within the window
    else:
        ts = float(tt[outside[-1] + 1] - t_change)
    y = ys[which]
    d = (y - r_before) / (r_after - r_before)
    over = float(max(0.0, 100 * (np.max(d) - 1)))
    moves, sat = {}, {}
    for n in ref.STRUCTURES[structure]:
        u = np.asarray(tr[ref.column(n)])[m]
        i = INPUT_NAMES.index(n)
        moves[n] = float(100 * (u[-1] / u_nom[i] - 1))
        lo, hi = ref.limits(ctx.params, n)
        lo, hi = lo * u_nom[i] / ctx.u0[i], hi * u_nom[i] / ctx.u0[i]
        sat[n] = bool(u[-1] <= lo * (1 + 1e-9) or u[-1] >= hi * (1 - 1e-9))
    return {
        "settling [s]": ts,
        "overshoot [%]": over,
        "moves [%]": moves,
        "saturated": sat,
        "final error [%]": float(100 * np.max(err[-1:])),
        "change [%]": 100 * (r_after / r_before - 1),
    }
