"""The chain advanced by its own tick scheme (chain spec §7): each component with its own steps, coupled by means.

The engine runs the 1 s supervisor (solver ``"cosim"``) and holds its outputs u over ``[t_k, t_k + T)``; this
plant then advances the chain over that period in sub-ticks of the coupling tick Δt_c (= T by default, 0.01 s
for the coupling-error check). In each sub-tick ``[t_j, t_j + Δt_c)``:

1. reformer R: RK4 with step h_R (≤ Δt_c), u held; the outlet g is integrated with the same RK4 weights,
   giving the sub-tick mean F̄_R;
2. condenser K at p_B(t_j), PrOx X with F_air: the means F̄_X and H̄_ox;
3. bicycle (stack on reformate, converter, motor, bicycle, wheel meter): Δt_c / T_s samples of the speed
   controller (period T_s = 10 ms, grade sampled at every t_n = n T_s), each followed by T_s / h RK4 steps, with
   (P_H2, x_CO p_B) and the assist derate s_p of the buffer at t_j; W_st = Δn_H2 / Δt_c + k j_n A / 2F (the
   crossover);
4. buffer B: RK4 with step h_B (≤ Δt_c) under F̄_X, W_st and u_p, clipped to saturation after each step.

The totalisers (feeds, outlet, condensate, PrOx, purge, H2 consumed) advance by the same means, so the
downstream balances close whatever Δt_c. The state is the connected chain's (same names) plus the speed
controller's state and its held command ``converter ratio``; the initial buffer is computed from the
parameters (chain spec §6), so a sweep of volume or pressure set-point needs no rebuild.
"""

from __future__ import annotations

from typing import ClassVar

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
from jax.flatten_util import ravel_pytree

from ..core.composite import connect
from ..core.errors import H2loopError
from ..core.plant import AbstractPlant
from ..core.variable import Variable
from ..models.buffer import saturated_moles
from ..models.prox import prox_outlet
from ..models.streams import H2, H2O, INERT
from ..sim.hoist import split
from ..sim.rk4 import rk4_advance
from ..sim.serial import serial_under_vmap

__all__ = ["ChainTicks", "BIKE_PARTS"]

BIKE_PARTS = ("stack", "converter", "motor", "bike", "wheel")
"""The components advanced at the bicycle's step."""
MEASURED = ("reformer H2", "reformer CO", "reformer CO2", "reformer CH4", "reformer EtOH", "reformer AcH",
            "buffer pressure", "anode H2O fraction")
"""The chain outputs the supervisor measures, first among the plant's outputs."""
EXTRA = (Variable("anode CO", "ppm", "x_CO (wet) of the buffer"),
         Variable("PAS derated", "-", "1 while the assist derate acts (s_p < 1 from p_B), else 0"))
"""The outputs after :data:`MEASURED`: the sweep's worst anode CO and derate time are running reductions of
them (:func:`h2loop.systems.ethanol_bicycle_report.metric_reductions`)."""


def _ratio(a, b, what):
    n = round(a / b)
    if n < 1 or abs(a / b - n) > 1e-9 * n:
        raise H2loopError(f"chain tick scheme: {what} ({a:g} / {b:g} s) must be a whole number")
    return int(n)


class ChainTicks(AbstractPlant):
    """The chain of ``chain`` (a connected composite) advanced by the tick scheme (module docstring).

    Parameters
    ----------
    chain : Composite
        The connected chain (:func:`h2loop.systems.ethanol_bicycle.plant`).
    speed : AbstractController
        The bicycle's speed controller (PAS/PI or fuzzy-PID), writing ``converter ratio`` and reading the
        derate ``PAS derate``.
    inert_fractions : array (6,)
        F_i / F_I of the initial PrOx outlet (the initial buffer's inert proportions, spec §6).
    init : mapping
        ``p_set`` [bar] and ``x_ref`` [-] of the initial buffer; ``derate`` (p_min, p_low) [bar] of the assist
        derate ``s_p = clamp((p_B − p_min)/(p_low − p_min), 0, 1)``, from p_B at each coupling tick.
    coupling_tick, reformer_step, buffer_step, step : float
        Δt_c, h_R, h_B, h [s] (spec §7: 1, 0.05, 0.1, 0.001).
    """

    params: dict
    chain: AbstractPlant
    bike: AbstractPlant
    speed: object
    states: tuple = eqx.field(static=True)
    inputs: tuple = eqx.field(static=True)
    outputs: tuple = eqx.field(static=True)
    steps: tuple = eqx.field(static=True)
    _unravel: object = eqx.field(static=True)
    _n_chain: int = eqx.field(static=True)
    _outlet: tuple = eqx.field(static=True)
    own_ticks: ClassVar[bool] = True

    def __init__(self, chain, speed, inert_fractions, init, coupling_tick=1.0, reformer_step=0.05,
                 buffer_step=0.1, step=1e-3):
        comps = chain.components
        wiring = [c for c in _bike_connections(chain)]
        names = {k: v for k, v in dict(chain.names).items() if k.split(".")[0] in BIKE_PARTS}
        logged = ("stack voltage", getattr(speed, "power", "stack voltage"))  # what the speed loop measures
        self.bike = connect({n: comps[n] for n in BIKE_PARTS}, wiring, names=names,
                            logged=tuple(dict.fromkeys(logged)))
        self.chain, self.speed = chain, speed
        flat, self._unravel = ravel_pytree(speed.init(speed.params))
        self._n_chain = len(chain.states)
        self._outlet = _outlet_index(comps["reformer"])
        self.states = tuple(chain.states) + (Variable("converter ratio", "-", "held speed-controller command"),) + \
            tuple(Variable(f"speed controller state {i}", "-") for i in range(flat.shape[0]))
        self.inputs = tuple(v for v in chain.inputs if v.name != "converter ratio")
        by_name = {v.name: v for v in chain.outputs}
        self.outputs = tuple(by_name[n] for n in MEASURED) + EXTRA
        ts = float(speed.sample_time)
        sub = float(coupling_tick)
        h_r, h_b = min(float(reformer_step), sub), min(float(buffer_step), sub)
        self.steps = (sub, _ratio(sub, h_r, "coupling tick / reformer step"),
                      _ratio(sub, h_b, "coupling tick / buffer step"), _ratio(sub, ts, "coupling tick / "
                      "speed-controller period"), _ratio(ts, float(step), "controller period / bicycle step"), ts)
        self.params = {"chain": chain.params, "speed": speed.params,
                       "init": {"p_set": jnp.asarray(float(init["p_set"])), "x_ref": jnp.asarray(float(init["x_ref"])),
                                "inert": jnp.asarray(inert_fractions, dtype=float),
                                "derate": jnp.asarray(init["derate"], dtype=float)}}

    # -- layout -------------------------------------------------------------------------------------------
    def _slice(self, name):
        a, b = self.chain._offsets[self.chain._index[name]]
        return a, b

    def _bike_index(self):
        return jnp.concatenate([jnp.arange(*self._slice(n)) for n in BIKE_PARTS])

    def initial_state(self, p):
        x = self.chain.initial_state(p["chain"])
        a, _ = self._slice("buffer")
        x = x.at[a:a + 8].set(self._buffer_moles(p))
        flat, _ = ravel_pytree(self.speed.init(p["speed"]))
        held = self.speed.initial_output(p["speed"])["converter ratio"]
        return jnp.concatenate([x, jnp.reshape(held, (1,)), flat])

    def _buffer_moles(self, p):
        b = p["chain"]["buffer"]
        n_tot = p["init"]["p_set"] * 1e5 * b["volume"] / (b["gas_constant"] * b["temperature"])
        n_sat = saturated_moles(b)
        x_ref = p["init"]["x_ref"]
        n = jnp.zeros(8).at[H2O].set(n_sat).at[H2].set(x_ref * (n_tot - n_sat))
        return n.at[jnp.asarray(INERT)].set((1.0 - x_ref) * (n_tot - n_sat) * p["init"]["inert"])

    # -- the engine's view -----------------------------------------------------------------------------
    def f(self, t, x, u, p):
        raise H2loopError("the chain advances by its own tick scheme: use simulation.solver = \"cosim\"")

    def g(self, t, x, u, p):
        pc = p["chain"]
        a, b = self._slice("reformer")
        out = self.chain.components["reformer"].outlet(x[a:b], pc["reformer"])
        a, _ = self._slice("buffer")
        q = self.chain.components["buffer"].terms(x[a:a + 8], jnp.zeros(10), pc["buffer"])
        derated = (self._derate(q["p"], p) < 1.0).astype(float)
        return jnp.stack([out[0], out[1], out[2], out[3], out[6], out[7], q["p"], q["x"][H2O], 1e6 * q["x"][1],
                          derated])

    @staticmethod
    def _derate(p_b, p):
        """s_p = clamp((p_B − p_min)/(p_low − p_min), 0, 1) (spec §5.6)."""
        p_min, p_low = p["init"]["derate"][0], p["init"]["derate"][1]
        return jnp.clip((p_b - p_min) / (p_low - p_min), 0.0, 1.0)

    def constrain(self, x, p):
        return x

    def tick_advance(self, signals, batched=False):
        """``advance(t0, dt, x, u, p) -> (x1, status)`` over one supervisor period (module docstring)."""
        bike_advance = rk4_advance(self.bike, self.steps[4], pack_invariants=not batched)
        names = [v.name for v in self.inputs]

        def advance(t0, dt, x, u, p):
            n_sub = _ratio(float(dt), self.steps[0], "supervisor period / coupling tick")
            uu = dict(zip(names, u, strict=True))

            def sub(j, x):
                return self._sub_tick(t0 + j * self.steps[0], x, uu, p, signals, bike_advance, batched)

            x1 = jax.lax.fori_loop(0, n_sub, sub, x) if n_sub > 1 else sub(0, x)
            return x1, jnp.zeros((), jnp.int32)

        return advance

    def _sub_tick(self, t0, x, uu, p, signals, bike_advance, batched=False):
        dt = self.steps[0]
        pc, comps = p["chain"], self.chain.components
        a_b, _ = self._slice("buffer")
        buf = comps["buffer"]
        q = buf.terms(x[a_b:a_b + 8], jnp.zeros(10), pc["buffer"])
        p_b = q["p"]
        x = self._reformer(t0, x, uu, pc, batched)
        f_r = x[-1]
        x = x[0]
        cond = comps["condenser"]
        gas_k = cond.evaluate_outputs(t0, None, jnp.concatenate([f_r, jnp.reshape(p_b, (1,))]), pc["condenser"])
        air = uu["air to PrOx"]
        gas_x, h_ox, _ = prox_outlet(gas_k[:8], air, pc["prox"]["rate_ratio"], pc["prox"]["air_oxygen_fraction"])
        w_st, x = self._bike(t0, x, uu, p, q, signals, bike_advance)
        x = self._buffer(t0, x, jnp.concatenate([gas_x, jnp.stack([w_st, uu["purge opening"]])]), pc)
        add = {"feed": jnp.stack([uu["ethanol feed"], uu["water feed"]]), "outlet": f_r,
               "condenser": gas_k[8:9], "prox": jnp.stack([h_ox, air])}
        for name, rate in add.items():
            a, b = self._slice(name)
            x = x.at[a:b].add(dt * rate)
        return x

    def _reformer(self, t0, x, uu, pc, batched=False):
        """RK4 of the bundle over the sub-tick; returns ``(x, F̄_R)``."""
        dt, m = self.steps[0], self.steps[1]
        h = dt / m
        bundle = self.chain.components["reformer"]
        pr = pc["reformer"]
        ur = jnp.stack([uu["ethanol feed"], uu["water feed"]] + [uu[f"reformer.{n}"] for n in
                                                                  ("T_in", "T_F1", "T_F2", "T_F3")])
        a, b = self._slice("reformer")

        def out(xr, pr):  # σ × the outlet node, by static indices (bundle.outlet without unpacking every stage)
            return pr["scale"] * jnp.stack([xr[i] if i >= 0 else 0.0 * xr[0] for i in self._outlet])

        def advance(t0, xr0, ur, pr):
            # what depends only on the parameters and the held feeds is evaluated once per tick (sim.hoist)
            pre, post = split(lambda inv, var: bundle.f(var[0], var[1], inv[1], inv[0]), (pr, ur), (t0, xr0))
            c = pre((pr, ur))

            def f(t, xr):
                return post(c, (t, xr))

            return jax.lax.fori_loop(0, m, lambda i, cr: body(f, t0, pr, i, cr), (xr0, jnp.zeros(8)))

        def body(f, t0, pr, i, cr):
            xr, acc = cr
            t = t0 + i * h
            k1 = f(t, xr)
            x2 = xr + 0.5 * h * k1
            k2 = f(t + 0.5 * h, x2)
            x3 = xr + 0.5 * h * k2
            k3 = f(t + 0.5 * h, x3)
            x4 = xr + h * k3
            k4 = f(t + h, x4)
            acc = acc + (h / 6.0) * (out(xr, pr) + 2.0 * out(x2, pr) + 2.0 * out(x3, pr) + out(x4, pr))
            return bundle.constrain(xr + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4), pr), acc

        # a batch of designs advances its reformers one after another (sim.serial: faster than vectorised)
        xr, acc = (serial_under_vmap(advance) if batched else advance)(t0, x[a:b], ur, pr)
        return x.at[a:b].set(xr), acc / dt

    def _bike(self, t0, x, uu, p, q, signals, bike_advance):
        """The bicycle over the sub-tick at the buffer's (P_H2, p_CO) of its start; returns ``(W_st, x)``."""
        dt, n_s, ts = self.steps[0], self.steps[3], self.steps[5]
        idx = self._bike_index()
        n = self._n_chain
        pb = {k: p["chain"][k] for k in BIKE_PARTS}
        ps = p["chain"]["stack"]
        bs = self.bike
        p_h2 = jnp.maximum(q["x"][H2] * q["p"], 1e-9)
        p_co = q["x"][1] * q["p"]
        ext = {"grade": None, "converter ratio": None, "stack.H2 pressure": p_h2, "stack.CO pressure": p_co}
        snames = [v.name for v in bs.states]
        onames = [v.name for v in bs.outputs]
        k0 = jnp.round(t0 / ts)
        s_p = self._derate(q["p"], p)  # spec §5.6, from p_B at the coupling tick

        def inputs(d, grade):
            vals = {**ext, "grade": grade, "converter ratio": d}
            return jnp.stack([jnp.asarray(vals[v.name], dtype=float) for v in bs.inputs])

        def sample(i, c):
            xb, d, cs = c
            t = (k0 + i) * ts
            grade = signals["grade"](t) if "grade" in signals else uu["grade"]
            y = dict(zip(snames, xb, strict=True))
            y.update(zip(onames, bs.g(t, xb, inputs(d, grade), pb), strict=True))
            out, cs = self.speed.step(t, y, {"PAS derate": s_p}, self._unravel(cs), p["speed"])
            d = jnp.asarray(out["converter ratio"], dtype=float)
            xb, _ = bike_advance(t, ts, xb, inputs(d, grade), pb)
            return xb, d, ravel_pytree(cs)[0]

        used = self._slice("stack")[0] + [v.name for v in self.chain.components["stack"].states].index(
            "hydrogen used")
        before = x[used]
        xb, d, cs = jax.lax.fori_loop(0, n_s, sample, (x[idx], x[n], x[n + 1:]))
        x = x.at[idx].set(xb).at[n].set(d).at[n + 1:].set(cs)
        cross = ps["cells"] * ps["crossover_current_density"] * ps["cell_area"] / (2.0 * ps["faraday"])
        return (x[used] - before) / dt + cross, x

    def _buffer(self, t0, x, ub, pc):
        """RK4 of the buffer (with its totals) over the sub-tick under held inflow, W_st and u_p."""
        dt, m = self.steps[0], self.steps[2]
        h = dt / m
        buf = self.chain.components["buffer"]
        pb = pc["buffer"]
        a, b = self._slice("buffer")

        def body(i, xb):
            t = t0 + i * h
            k1 = buf.f(t, xb, ub, pb)
            k2 = buf.f(t + 0.5 * h, xb + 0.5 * h * k1, ub, pb)
            k3 = buf.f(t + 0.5 * h, xb + 0.5 * h * k2, ub, pb)
            k4 = buf.f(t + h, xb + h * k3, ub, pb)
            return buf.constrain(xb + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4), pb)

        return x.at[a:b].set(jax.lax.fori_loop(0, m, body, x[a:b]))


def _outlet_index(bundle) -> tuple:
    """State index of each chain species at the reformer outlet (−1: not a state, zero), from the tube layout."""
    from ..models.reformer_bundle import OUTLET_ORDER

    n = len(bundle.states)
    X = np.asarray(bundle.tube.stage_arrays(jnp.arange(1.0, n + 1.0)))[2, -1]
    return tuple(-1 if i is None else int(X[i]) - 1 for i in OUTLET_ORDER)


def _bike_connections(chain):
    """The connections of ``chain`` among :data:`BIKE_PARTS` (by their ``component.port`` names)."""
    from .ethanol_bicycle import _connections

    return [(a, b) for a, b in _connections() if a.split(".")[0] in BIKE_PARTS and b.split(".")[0] in BIKE_PARTS]
