"""The chain's initial steady state (chain spec §6) and the reformer tube of the chain's parameter set.

Nominal demand W_st = C₀ (``controller.stack_h2``, the flat cruise on reformate). The per-tube feed multiples
z = (z_E, z_W) of the nominal (F_E, F_W) solve, by ``scipy.optimize.root`` (hybr) to a residual of 1e-14::

    (i)  F_H2,X − x_ref/(1 − x_ref) · F_I,X = C₀     at the PrOx outlet (condenser at p_set, F_air by ratio)
    (ii) F_CO = r_CO F_H2                              at the reformer outlet

with the reformer at its marching steady state. The buffer then holds n_tot = p_set V/(R T_B), n_H2O = n_sat,
n_H2 = x_ref (n_tot − n_sat) and the inerts (1 − x_ref)(n_tot − n_sat) in the PrOx-outlet proportions.
"""

from __future__ import annotations

import numpy as np
import scipy.optimize

from ..core.errors import H2loopError
from ..models.buffer import saturated_moles
from ..models.condenser import knock_out
from ..models.prox import prox_outlet
from ..models.reformer.steady_state import steady_state
from ..models.reformer_bundle import ReformerBundle
from ..models.streams import CO, H2, H2O, INERT
from .reformer import make_plant

__all__ = ["tube", "steady_chain"]


def tube(params):
    """One reformer tube (:class:`~h2loop.models.reformer.ReformerPlant`) of the chain's ``plant.reformer.*``."""
    return make_plant(params, "plant.reformer")


def _outlet(plant, sigma, u):
    x = steady_state(plant, np.asarray(u), plant.params)
    bundle = ReformerBundle(plant, sigma, x)
    return np.asarray(bundle.outlet(x, bundle.params))[:8], np.asarray(x)


def steady_chain(params) -> dict:
    """The §6 steady state: ``z``, per-tube inputs, reformer state and outlet, PrOx air and outlet, buffer moles."""
    key = _key(params)
    if key not in _CACHE:
        _CACHE.clear() if len(_CACHE) > 8 else None
        _CACHE[key] = _steady_chain(params)
    return _CACHE[key]


_CACHE: dict = {}


def _key(params):
    keys = [k for k in params.keys() if k.startswith(("plant.", "controller."))]
    return tuple((k, repr(params[k])) for k in sorted(keys))


def _steady_chain(params) -> dict:
    plant = tube(params)
    sigma = float(params["plant.reformer.scale"])
    u_nom = np.asarray(plant.nominal_inputs())
    lam, y_o2 = params["controller.prox.lambda"], params["plant.prox.air_oxygen_fraction"]
    x_ref, c0 = params["controller.purge.h2_fraction"], params["controller.stack_h2"]
    r_co, p_set = params["controller.reformer.co_ratio"], params["controller.buffer.pressure_setpoint"]
    t_c, kappa = params["plant.condenser.temperature"], params["plant.prox.rate_ratio"]

    def streams(z):
        u = np.r_[z[0] * u_nom[0], z[1] * u_nom[1], u_nom[2:]]
        f_r, x = _outlet(plant, sigma, u)
        air = lam * f_r[CO] / (2.0 * y_o2)
        f_k, _ = knock_out(f_r, p_set, t_c, np)
        f_x, _, _ = prox_outlet(f_k, air, kappa, y_o2, np)
        return u, f_r, x, air, f_x

    def residual(z):
        _, f_r, _, _, f_x = streams(z)
        inert = sum(f_x[i] for i in INERT)
        return [(f_x[H2] - x_ref / (1.0 - x_ref) * inert - c0) / c0, (f_r[CO] - r_co * f_r[H2]) / f_r[CO]]

    sol = scipy.optimize.root(residual, [0.36, 0.32], method="hybr", options={"xtol": 1e-15})
    # hybr reports "xtol too small" once the residual is at rounding: judge by the residual itself
    if not np.all(np.isfinite(sol.x)) or np.max(np.abs(residual(sol.x))) > 1e-13:
        raise H2loopError(f"chain steady state: no feed meets the stack demand controller.stack_h2 = {c0:g} mol/s "
                          f"({sol.message}); check plant.reformer.scale and the purge/PrOx set-points")
    u, f_r, x, air, f_x = streams(sol.x)
    return {"z": sol.x, "tube inputs": u, "reformer state": x, "reformer outlet": f_r, "air": air,
            "prox outlet": f_x, "buffer": _buffer_moles(params, f_x)}


def _buffer_moles(params, f_x) -> np.ndarray:
    p = {"volume": params["plant.buffer.volume"], "temperature": params["plant.buffer.temperature"],
         "gas_constant": params["plant.constants.gas_constant"]}
    n_tot = params["controller.buffer.pressure_setpoint"] * 1e5 * p["volume"] / (p["gas_constant"] * p["temperature"])
    n_sat = float(saturated_moles(p, np))
    x_ref = params["controller.purge.h2_fraction"]
    inert = sum(f_x[i] for i in INERT)
    n = np.zeros(8)
    n[H2O], n[H2] = n_sat, x_ref * (n_tot - n_sat)
    for i in INERT:
        n[i] = (1.0 - x_ref) * (n_tot - n_sat) * f_x[i] / inert
    return n
