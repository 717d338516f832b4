"""Polarisation and power curves of the hung2020 PEM stack at three hydrogen pressures.

Run: ``python examples/polarization_curve.py [OUT_DIR]`` — prints the open-circuit voltage, the nominal point
(48 % LHV efficiency) and the peak power, and writes ``polarization_curve.png``.
"""

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from h2loop import params  # noqa: E402
from h2loop.models import pem_stack  # noqa: E402

out = Path(sys.argv[1] if len(sys.argv) > 1 else ".")
ps = params.load("hung2020")
stack = {key.removeprefix("plant.stack."): v for key, v in ps.values("plant.stack.").items()}

fig, (ax_v, ax_p) = plt.subplots(1, 2, figsize=(10, 4))
for pressure in (1.0, 1.5, 3.5):
    sp = stack | {"fuel_pressure": pressure}
    curve = pem_stack.polarization_curve(sp, n=300)
    j = curve["current density [A/cm²]"]
    ax_v.plot(j, curve["cell voltage [V]"], label=f"P_H2 = {pressure} bar")
    ax_p.plot(j, curve["stack power [W]"], label=f"P_H2 = {pressure} bar")
    k = int(np.argmax(curve["stack power [W]"]))
    print(f"P_H2 = {pressure:3.1f} bar: OCV {pem_stack.open_circuit_voltage(sp):.3f} V/cell, peak "
          f"{curve['stack power [W]'][k]:.0f} W at {j[k]:.2f} A/cm²")

nominal = 0.978  # A/cm², the 48 % point of Table 2
v = float(pem_stack.cell_voltage(nominal, stack))
print(f"nominal point: {v:.3f} V/cell, efficiency {100 * float(pem_stack.efficiency(v, stack)):.1f} % (LHV)")
ax_v.set(xlabel="current density [A/cm²]", ylabel="cell voltage [V]", title="polarisation curve")
ax_p.set(xlabel="current density [A/cm²]", ylabel="stack power [W]", title=f"{int(stack['cells'])} cells")
for ax in (ax_v, ax_p):
    ax.grid(alpha=0.3)
    ax.legend()
fig.tight_layout()
fig.savefig(out / "polarization_curve.png", dpi=110)
print(f"wrote {out / 'polarization_curve.png'}")
