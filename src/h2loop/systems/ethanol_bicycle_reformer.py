"""The balance across the chain's reformer (chain spec §8): fed atoms − outlet atoms − change of gas hold-up.

Gas hold-up of σ tubes: ``n_i = σ Σ_nodes F_i,k ε A Δz / Q_k`` with ``Q_k = ΣF⁺ R T_k / P`` (the S3 EtOH/AcH
passthrough counts zero), and::

    R_e(t) = ∫(feed atoms − outlet atoms) dt − (hold-up atoms(t) − hold-up atoms(0))      (C, H, O)

garcia2012 advects the total molar flow as a front (reformer.md assumption 5), so R_e does not close in
transients (chain spec finding 7); it is reported, not forced to zero.
"""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np

from ..models.reformer.thermo import ATOMS as TUBE_ATOMS

__all__ = ["hold_up_atoms", "reformer_residual"]


def hold_up_atoms(bundle, x_rows, p=None) -> np.ndarray:
    """C, H, O atoms [mol] held as gas in the bundle at each state row ``x_rows`` (n, n_states)."""
    p = bundle.params if p is None else p
    tp = p["tube"]
    area = jnp.pi * tp["tube_diameter"] ** 2 / 4.0
    n_nodes = bundle.tube.nodes
    dz = (tp["stage_length"] / n_nodes)[:, None]
    count = np.ones((3, 1, 7))
    if bundle.tube.layout == "285":
        count[2, :, 0:2] = 0.0  # the S3 passthrough is not held

    def one(x):
        X = bundle.tube.stage_arrays(x)
        F, T = X[..., :7], X[..., 7]
        q = jnp.sum(jnp.maximum(F, 0.0), axis=-1) * tp["gas_constant"] * T / tp["pressure"]
        n = p["scale"] * jnp.sum(count * F * (tp["open_fraction"] * area * dz / q)[..., None], axis=(0, 1))
        return n @ jnp.asarray(TUBE_ATOMS).T

    return np.asarray(jax.vmap(one)(jnp.asarray(x_rows)))


def reformer_residual(cols, plant) -> np.ndarray:
    """R_e [mol] of C, H, O at every logged row (module docstring), shape (n, 3)."""
    bundle = plant.components["reformer"]
    x = np.stack([np.asarray(cols[f"reformer.{v.label}"]) for v in bundle.states], axis=-1)
    held = hold_up_atoms(bundle, x)
    feed = np.outer(cols["ethanol used [mol]"], [2.0, 6.0, 1.0]) + np.outer(cols["water used [mol]"], [0.0, 2.0, 1.0])
    names = {"H2": "H2 produced [mol]"}
    species = ("H2", "CO", "CO2", "CH4", "H2O", "EtOH", "AcH")
    atoms = {"H2": (0, 2, 0), "CO": (1, 0, 1), "CO2": (1, 0, 2), "CH4": (1, 4, 0), "H2O": (0, 2, 1),
             "EtOH": (2, 6, 1), "AcH": (2, 4, 1)}
    out = sum(np.outer(cols[names.get(s, f"outlet.{s} produced [mol]")], atoms[s]) for s in species)
    return feed - out - (held - held[0])
