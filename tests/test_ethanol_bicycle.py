"""The ethanol-to-wheel chain (chain spec): initial steady state, trajectory columns and balances.

Oracles: the spec's §6 reference steady state (z, feeds, outlet flows, PrOx air, buffer moles, P_H2), computed by
an independent implementation of the same algorithm; conservation laws (§8): C, H, O, N atoms from the reformer
outlet onward (outlet + PrOx air = purge + condensate + stack uptake + Δn_B) and the H2 ledger (produced =
oxidised + consumed + purged + Δn_H2,B), each closing to 1e-12 relative on a short ride.
"""

import numpy as np
import pytest

from h2loop import params, systems
from h2loop.core import Scenario, SolverOptions
from h2loop.sim import simulate
from h2loop.systems.ethanol_bicycle_init import steady_chain
from h2loop.systems.ethanol_bicycle_report import balances

PS = params.load("ethanol_bicycle")
COLUMNS = ("time [s]", "ethanol feed [mol/s]", "water feed [mol/s]", "reformer H2 [mol/s]", "reformer CO [mol/s]",
           "anode CO [ppm]", "buffer pressure [bar]", "buffer H2 [mol]", "stack H2 [mol/s]", "stack power [W]",
           "speed [m/s]", "distance [m]", "ethanol used [mol]", "H2 produced [mol]", "H2 oxidised [mol]",
           "H2 consumed [mol]", "H2 purged [mol]", "water used [mol]", "air to PrOx [mol/s]", "PrOx lambda [-]",
           "PrOx CO [ppm dry]", "anode H2 fraction [-]", "anode H2 pressure [bar]", "purge opening [-]",
           "H2 setpoint [mol/s]", "PAS derate [-]", "stack energy [J]", "wheel energy [J]", "condensate [mol]")


def test_initial_steady_state_matches_spec_reference():
    s = steady_chain(PS)
    sigma = PS["plant.reformer.scale"]
    assert s["z"] == pytest.approx([0.356315, 0.320049], rel=2e-6)
    assert sigma * s["tube inputs"][:2] == pytest.approx([7.6394e-4, 4.2042e-3], rel=1e-4)
    assert s["reformer outlet"][0] == pytest.approx(3.55844e-3, rel=2e-6)
    assert s["reformer outlet"][1] == pytest.approx(7.4621e-5, rel=2e-5)
    assert s["air"] == pytest.approx(4.4418e-4, rel=2e-5)
    assert PS["controller.stack_h2"] / s["reformer outlet"][0] == pytest.approx(0.64495, rel=2e-5)
    n = s["buffer"]
    assert n.sum() == pytest.approx(0.733033, rel=1e-6) and n[0] == pytest.approx(0.256621, rel=2e-6)
    assert n[5] == pytest.approx(0.057713, rel=1e-5)


@pytest.fixture(scope="module")
def ride():
    system = systems.build(PS)
    sc = Scenario(6.0, signals=dict(system.signals), initial_state=dict(system.initial_state),
                  solver=SolverOptions("rk4", 1e-3), log_interval=1.0)
    return system.postprocess(simulate(system.plant, system.controllers, sc))


def test_trajectory_columns_and_start(ride):
    c = ride.columns
    missing = [k for k in COLUMNS if k not in c]
    assert not missing
    assert np.asarray(c["time [s]"]).tolist() == [0, 1, 2, 3, 4, 5, 6]
    assert c["buffer pressure [bar]"][0] == pytest.approx(2.0, rel=1e-12)
    assert c["anode H2 pressure [bar]"][0] == pytest.approx(0.70016, rel=1e-5)
    assert c["anode CO [ppm]"][0] == pytest.approx(0.078, abs=0.001)
    assert c["PrOx lambda [-]"][0] == pytest.approx(2.5, rel=1e-12)
    assert np.all(np.diff(c["distance [m]"]) > 0) and c["speed [m/s]"][-1] > 3.0


def test_downstream_atoms_and_hydrogen_ledger_close(ride):
    b = balances(ride.columns, PS)
    scale = np.max(np.abs(b["atoms in"]), axis=0)
    assert np.all(np.max(np.abs(b["atoms"]), axis=0) <= 1e-12 * scale)
    assert np.max(np.abs(b["H2 ledger"])) <= 1e-12 * b["H2 produced"][-1]
    assert b["H2 produced"][-1] > 0.02


def test_supervisor_tick_by_hand():
    """Oracle: the §5 formulas evaluated by hand at one tick (first tick: integrators 0)."""
    import jax.numpy as jnp

    from h2loop.systems.ethanol_bicycle import controllers

    s = steady_chain(PS)
    sup, _ = controllers(PS, s)
    f = s["reformer outlet"]
    y = {"reformer H2": f[0] * 1.01, "reformer CO": f[1], "reformer CO2": f[2], "reformer CH4": f[3],
         "reformer EtOH": f[6], "reformer AcH": f[7], "buffer pressure": 1.4, "anode H2O fraction": 0.1}
    out, _ = sup.step(0.0, {k: jnp.asarray(v) for k, v in y.items()}, {}, sup.init(sup.params), sup.params)
    air = 2.5 * f[1] / 0.42
    inert = f[1] + f[2] + f[3] + f[6] + f[7] + 0.79 * air
    u_ratio = inert / (0.62 * 0.9 * 0.02 * (1.4 - 1.01325))
    f_e0, f_w0 = 1.6 * s["tube inputs"][0], 1.6 * s["tube inputs"][1]
    h2_ref = f[0] + 6.3e-3 * (2.0 - 1.4)
    e_ff = h2_ref / (f[0] / f_e0)
    f_e = e_ff + 0.020 * (h2_ref - y["reformer H2"])
    f_w = e_ff * f_w0 / f_e0 - 3.2 * (0.0209703 * y["reformer H2"] - f[1])
    want = {"air to PrOx": air, "purge opening": min(u_ratio, 1.0), "H2 setpoint": h2_ref, "ethanol feed": f_e,
            "water feed": f_w, "PAS derate": 0.5}
    for k, v in want.items():
        assert float(out[k]) == pytest.approx(v, rel=1e-12), k
