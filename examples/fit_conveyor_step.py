"""Seed 001's conveyor: fit the DC-motor plant to the step response of the paper's identified eq. (1).

Run: ``python examples/fit_conveyor_step.py [OUT_DIR]``. Maghfiroh et al. (2020) identify the conveyor as the
discrete model eq. (1), ``y_{k+1} = 0.9 y_k + 0.04 y_{k-1} + u_k`` (rpm, V, Ts = 0.5 s: see
``h2loop.models.conveyor``). h2loop simulates a DC motor instead, whose viscous friction b and inertia J are
*calibrated* so that its DC gain and dominant pole equal eq. (1)'s (``motor_constants``). Here b and J are
*fitted* to eq. (1)'s 12 V step response (67 samples, 33 s) by least squares, with R and k fixed by the stall
and no-load currents, and the two are compared. They agree: fitted from (2 b, J / 2), the DC gain is 16.66
against 16.67 rpm/V and the time constant 8.40 against 8.43 s; the 0.11 rpm rms misfit that remains is eq. (1)'s
fast second mode (4.3 % of the response, gone within a sample), which a first-order motor cannot follow.
"""

import math
import sys
from pathlib import Path

import numpy as np

from h2loop import Param, Scenario, SolverOptions, params
from h2loop.core.declare import Binding
from h2loop.core.signal import Constant
from h2loop.fitting import fit_system
from h2loop.fitting.figure import fit_figure
from h2loop.models.conveyor import RPM_PER_RAD_S, ConveyorPlant, identified_step
from h2loop.systems.base import System
from h2loop.systems.conveyor import plant_from

out = Path(sys.argv[1] if len(sys.argv) > 1 else "out")
calibrated = plant_from(params.load("maghfiroh2020"))
p = {k: float(v) for k, v in calibrated.constants(calibrated.params).items()}
plant = ConveyorPlant(p["R"], p["k"], p["b"], p["J"])
binding = Binding.of([(0, (), "motor", (Param("b", "N m s/rad"), Param("J", "kg m^2")))])
system = System(plant, signals={"voltage": Constant(12.0), "load mass": Constant(0.0)}, binding=binding)
ts, n = 0.5, 67
scenario = Scenario(ts * (n - 1), dict(system.signals), {}, SolverOptions("rk4", 0.005), ts)
data = {"time [s]": ts * np.arange(n), "speed [rpm]": identified_step(12.0, n)}
free = {"motor.b": (2 * p["b"], 0.0, math.inf), "motor.J": (0.5 * p["J"], 0.0, math.inf)}
res = fit_system(system, scenario, data, free, {"speed [rpm]": 1.0})


def gain_tau(b, J):
    den = p["R"] * b + p["k"] ** 2
    return p["k"] / den * RPM_PER_RAD_S, J * p["R"] / den


print(f"{res.status} after {res.iterations} iterations, rms misfit {math.sqrt(res.cost / n):.2f} rpm")
for name, (b, J) in (("calibrated to eq. (1)", (p["b"], p["J"])), ("fitted to its step", tuple(res.values))):
    g, tau = gain_tau(b, J)
    print(f"{name:22s} b = {b:.4g} N m s/rad, J = {J:.4g} kg m^2: DC gain {g:.2f} rpm/V, time constant {tau:.2f} s")
for key, (lo, hi) in zip(res.keys, res.ci95, strict=True):
    print(f"  {key} 95 % CI [{lo:.4g}, {hi:.4g}]")
out.mkdir(parents=True, exist_ok=True)
fit_figure(res, out / "fit_conveyor_step.png", title="conveyor: DC motor fitted to eq. (1)'s 12 V step")
print(f"wrote {out / 'fit_conveyor_step.png'}")
