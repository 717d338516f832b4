"""Fit a PEM cell's exchange current density, area resistance and limiting current to a V-I table.

Run: ``python examples/fit_polarisation.py [OUT_DIR]``. The table is a galvanodynamic polarisation sweep (the
current density ramped at 1 A/cm² per second, the voltage logged), the measurement a test stand makes; here it is
synthetic so that the answer is known: hung2020's cell (eqs. 15-18) with j_0 = 3e-6 A/cm², r = 0.12 Ω cm² and
j_L = 1.6 A/cm², at 31 current densities from 0 to 1.5 A/cm², plus 2 mV of Gaussian noise (seed 4). The fit
starts from hung2020's j_0 and r (1e-6, 0.15) and j_L = 2.0 (j_L is bounded below by the largest measured
current, 1.5 A/cm²: a limiting current below a measured one is unphysical, and the clamp of the losses there
makes a spurious minimum), plus 7 more starts from a Latin hypercube, solved at once under ``jax.vmap``; all
three must lie inside their 95 % intervals.

The sweep is a component of the user's own (this file), declared with :class:`h2loop.Param` so that the fit
reaches its parameters through the generic binding, as for any h2loop component: one state, the current
density ``j`` with ``dj/dt = rate``, one output, the cell voltage.
"""

import math
import sys
from pathlib import Path

import equinox as eqx
import jax.numpy as jnp
import numpy as np

from h2loop import AbstractPlant, Param, Scenario, SolverOptions, params
from h2loop.core.declare import Binding, bind
from h2loop.core.variable import variables
from h2loop.fitting import fit_system
from h2loop.models import pem_stack
from h2loop.systems.base import System

CELL = ("fuel_pressure", "air_pressure", "temperature", "standard_potential", "potential_slope",
        "oxygen_fraction", "transfer_coefficient", "electrons", "exchange_current_density",
        "crossover_current_density", "area_resistance", "limiting_current_density", "concentration_coefficient")
TRUTH = {"plant.stack.exchange_current_density": 3e-6, "plant.stack.area_resistance": 0.12,
         "plant.stack.limiting_current_density": 1.6}


class PolarisationSweep(AbstractPlant):
    """Galvanodynamic sweep of one cell: ``dj/dt = rate`` [A/cm²/s], output ``V_cell(j)`` (hung2020 eqs. 15-18)."""

    parameters = tuple(Param(k, key=f"plant.stack.{k}") for k in CELL) + (Param("rate", "A/(cm^2 s)"),)
    params: dict
    states: tuple = eqx.field(static=True, default=variables(("current density", "A/cm^2")))
    inputs: tuple = eqx.field(static=True, default=())
    outputs: tuple = eqx.field(static=True, default=variables(("cell voltage", "V")))

    def f(self, t, x, u, p):
        return jnp.reshape(p["rate"], (1,))

    def g(self, t, x, u, p):
        return jnp.reshape(pem_stack.cell_voltage_rhs(x[0], p), (1,))


def sweep_system():
    values = params.load("hung2020").values() | {"sweep.rate": 1.0}
    plant = PolarisationSweep(bind(PolarisationSweep.parameters, values, "sweep"))
    return System(plant, binding=Binding.of([(0, (), "sweep", PolarisationSweep.parameters)]))


out = Path(sys.argv[1] if len(sys.argv) > 1 else "out")
system = sweep_system()
scenario = Scenario(1.5, {}, {}, SolverOptions("rk4", 0.01), 0.01)
j = np.round(np.linspace(0.0, 1.5, 31), 2)  # on the logged grid: no interpolation between samples
truth_cell = {k: v for k, v in params.load("hung2020").values("plant.stack.").items()}
truth_cell = {k.removeprefix("plant.stack."): v for k, v in (truth_cell | TRUTH).items()}
volts = np.asarray(pem_stack.cell_voltage(j, truth_cell)) + 0.002 * np.random.default_rng(4).standard_normal(j.size)
data = {"time [s]": j / 1.0, "cell voltage [V]": volts}  # time of the 1 A/cm²/s sweep = j
free = {"plant.stack.exchange_current_density": (1e-6, 0.0, math.inf),
        "plant.stack.area_resistance": (0.15, 0.0, 1.0),
        "plant.stack.limiting_current_density": (2.0, 1.501, 5.0)}  # above every measured current
res = fit_system(system, scenario, data, free, {"cell voltage [V]": 1.0}, starts=8, seed=0)
print(f"{res.status} after {res.iterations} iterations, rms residual {1e3 * math.sqrt(res.cost / j.size):.2f} mV")
costs = res.solution.costs
print(f"{int(np.sum(costs <= res.cost * (1 + 1e-6)))} of {costs.size} starts reached the best cost")
for key, truth in TRUTH.items():
    lo, hi = res.ci95[res.keys.index(key)]
    inside = "inside" if lo < truth < hi else "OUTSIDE"
    print(f"{key}: fitted {res[key]:.4g}, 95 % CI [{lo:.4g}, {hi:.4g}], truth {truth:g} ({inside})")
for w in res.warnings:
    print("warning:", w)

import matplotlib  # noqa: E402

matplotlib.use("Agg")
from h2loop.fitting.figure import fit_figure  # noqa: E402

out.mkdir(parents=True, exist_ok=True)
fit_figure(res, out / "fit_polarisation.png", title="polarisation sweep (time [s] = current density [A/cm²])")
print(f"wrote {out / 'fit_polarisation.png'}")
