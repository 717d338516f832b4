"""Controllability of the ethanol reformer: gains, RGA, condition number and MRI of every 2×2 pairing.

Run: ``python examples/rga_table.py [OUT_DIR]`` — the scaled steady-state gain matrix of the garcia2012 model
(relative central differences of converged steady states, spec §11), then all 30 ways of pairing the six
inputs with F_H2 and F_CO, ranked by condition number, with the five structures of the paper marked. Writes
``rga_table.csv``.
"""

import csv
import sys
from pathlib import Path

import jax
import jax.numpy as jnp
import numpy as np

from h2loop import params
from h2loop.analysis import finite_difference_gains, rank_pairings
from h2loop.models.reformer import march
from h2loop.systems import reformer

out = Path(sys.argv[1] if len(sys.argv) > 1 else ".")
plant = reformer.make_plant(params.load("garcia2012"))
p = plant.params
outlet = jax.jit(lambda u: march(u, p, plant.nodes)[0][2, -1])  # the steady outlet flows of the last node
u0 = np.asarray(plant.nominal_inputs(p))
names = [v.name for v in plant.inputs]


def steady_outputs(u):
    y = np.asarray(outlet(jnp.asarray(u, dtype=float)))
    return y[[3, 4]]  # F_H2, F_CO


G = finite_difference_gains(steady_outputs, u0, h=0.01)
print("scaled gains (relative central differences, h = 1 %):")
print(f"{'':6s}" + "".join(f"{n:>9s}" for n in names))
for name, row in zip(("F_H2", "F_CO"), G, strict=True):
    print(f"{name:6s}" + "".join(f"{g:9.4f}" for g in row))

paper = {pair: i + 1 for i, pair in enumerate(reformer.STRUCTURES.values())}
ranking = rank_pairings(G, names, ("F_H2", "F_CO"))
print(f"\n{'rank':>4s}  {'F_H2 <-':8s} {'F_CO <-':8s} {'lambda11':>9s} {'NI':>8s} {'CN':>9s} {'MRI':>8s}  paper")
with (out / "rga_table.csv").open("w", newline="") as f:
    w = csv.writer(f)
    w.writerow(["rank", "F_H2 input", "F_CO input", "lambda11", "niederlinski", "condition_number", "mri",
                "paper structure"])
    for r in ranking:
        s = paper.get(tuple(r["inputs"]), "")
        print(f"{r['rank']:4d}  {r['inputs'][0]:8s} {r['inputs'][1]:8s} {r['lambda11']:9.3f} "
              f"{r['niederlinski']:8.3f} {r['condition_number']:9.2f} {r['mri']:8.4f}  {s}")
        w.writerow([r["rank"], *r["inputs"], r["lambda11"], r["niederlinski"], r["condition_number"], r["mri"], s])
print(f"\nwrote {out / 'rga_table.csv'}")
