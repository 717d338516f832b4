"""Gas streams of the ethanol-to-wheel chain: species order, atoms, water saturation pressure.

A stream is a molar-flow vector [mol/s] in the fixed order :data:`SPECIES` = (H2, CO, CO2, CH4, N2, H2O, EtOH,
AcH) (chain spec §2). "Dry" means without H2O; "inert" means everything except H2 and H2O. The water vapour
pressure is the Antoine equation of the NIST Chemistry WebBook (Bridgeman & Aldrich 1964, valid 304-333 K)::

    p_sat [bar] = 10^(5.20389 − 1733.926 / (T − 39.485))          p_sat(328.15 K) = 0.157465 bar
"""

from __future__ import annotations

import numpy as np

from ..core.variable import Variable

__all__ = ["SPECIES", "ATOMS", "ELEMENTS", "H2", "CO", "CO2", "CH4", "N2", "H2O", "ETOH", "ACH", "INERT",
           "saturation_pressure", "stream_variables", "O2_ATOMS"]

SPECIES = ("H2", "CO", "CO2", "CH4", "N2", "H2O", "EtOH", "AcH")
"""The species of every chain stream, in vector order."""
H2, CO, CO2, CH4, N2, H2O, ETOH, ACH = range(8)
INERT = (CO, CO2, CH4, N2, ETOH, ACH)
"""Indices of the inert species (all but H2 and H2O)."""
ELEMENTS = ("C", "H", "O", "N")
ATOMS = np.array([[0, 2, 0, 0], [1, 0, 1, 0], [1, 0, 2, 0], [1, 4, 0, 0], [0, 0, 0, 2], [0, 2, 1, 0],
                  [2, 6, 1, 0], [2, 4, 1, 0]], dtype=float)
"""``ATOMS[i, e]``: atoms of element ``ELEMENTS[e]`` in one molecule of ``SPECIES[i]``."""
O2_ATOMS = np.array([0.0, 0.0, 2.0, 0.0])
"""Atoms of one O2 molecule (C, H, O, N)."""


def saturation_pressure(temperature):
    """Water vapour pressure p_sat [bar] at ``temperature`` [K] (Antoine, NIST, 304-333 K)."""
    return 10.0 ** (5.20389 - 1733.926 / (temperature - 39.485))


def stream_variables(unit: str = "mol/s", suffix: str = "", what: str = "flow") -> tuple[Variable, ...]:
    """One :class:`Variable` per species, named ``"<species><suffix>"``."""
    return tuple(Variable(f"{s}{suffix}", unit, f"{s} {what}") for s in SPECIES)
