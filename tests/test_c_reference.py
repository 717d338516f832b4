"""h2loop's bicycle batch against the C reference implementation of the specification (benchmarks/ebike_flat.c).

Oracles: the specification's reference table (ebike.md §6, an independent implementation, RK4 at 1 ms: the C
program must reproduce it to 1e-9) and the C program itself on designs the table does not list — the diode
regime at k = 10, a fractional cell count, the highest pressure — where h2loop's vmapped batch, an RK4 at 1 ms of
the same equations, must agree to 1e-9 relative (the spec's bound for RK4 implementations).
"""

import numpy as np
import pytest
from benchmarks import c_reference

import h2loop
from h2loop import params
from h2loop.core import Scenario, SolverOptions
from h2loop.systems import bicycle as bike

pytestmark = pytest.mark.skipif(c_reference.compiler() is None, reason="no C compiler on this machine")

# ebike.md §6, k = 40, 1.5 bar, flat, no PI: x(120), v(120), E_fc(120), n_H2(120)
SPEC_ROW = (1123.60022801, 10.1890791548, 45238.5702491, 0.296194785588)
DESIGNS = [(40.0, 1.5), (10.0, 1.5), (10 + 30 * 17 / 39, 1 + 2.5 * 7 / 24), (40.0, 3.5)]


@pytest.fixture(scope="module")
def c_out(tmp_path_factory):
    exe = c_reference.build(tmp_path_factory.mktemp("cref"))
    return c_reference.ride(exe, DESIGNS, 120.0)[0]


def test_c_reference_reproduces_the_spec_table(c_out):
    """The C program is an implementation of the spec: its k = 40 row equals the spec's table to 1e-9."""
    np.testing.assert_allclose(c_out[0, :4], SPEC_ROW, rtol=1e-9)


def test_h2loop_batch_agrees_with_the_c_reference(c_out):
    """h2loop's vmapped batch and the C program: x, v, E_fc, n_H2 at 120 s within 1e-9 on four designs."""
    system = bike.build(params.load("hung2020"))
    pp = h2loop.sim.stack([system.values_for({"plant.stack.cells": k, "plant.stack.fuel_pressure": p})[0]
                           for k, p in DESIGNS])
    sc = Scenario(120.0, {"grade": system.signals["grade"]}, solver=SolverOptions("rk4", 1e-3), log_interval=1.0)
    tr = h2loop.batch(system.plant, system.controllers, sc, plant_params=pp)
    got = np.stack([tr["distance [m]"][:, -1], tr["speed [m/s]"][:, -1], tr["stack energy [J]"][:, -1],
                    tr["hydrogen used [mol]"][:, -1]], axis=1)
    np.testing.assert_allclose(got, c_out[:, :4], rtol=1e-9)
