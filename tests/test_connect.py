"""``h2loop.connect``: composite plants, their errors, and multirate co-simulation.

Oracles: the analytic response of two cascaded first-order lags; their linearisation by hand; a first-order
convergence of the multirate coupling error (regression over the tick); the e-bike's four components against
the spec's reference values (tests/test_bicycle.py) and bitwise against the same components in one group.
"""

import numpy as np
import pytest

import h2loop
from h2loop.analysis import find_operating_point, linearize
from h2loop.core import H2loopError, Scenario, SolverOptions, Step
from h2loop.core.composite_blocks import composite_blocks
from h2loop.io.scenario_file import scenario_from_dict
from h2loop.models import LinearPlant
from h2loop.sim.solvers import RK4, ROS3, Multirate, from_options


def _ab():
    a = LinearPlant([[-1.0]], [[1.0]], states=[("x", "-")], inputs=[("u", "-")])
    b = LinearPlant([[-2.0]], [[2.0]], states=[("z", "-")], inputs=[("w", "-")])
    return h2loop.connect({"a": a, "b": b}, [("a.x", "b.w")])


def _exact(t):
    return 1.0 - 2.0 * np.exp(-t) + np.exp(-2.0 * t)


def test_cascade_of_lags_matches_the_analytic_step_response():
    """Oracle: x' = -x + u, z' = -2z + 2x with a unit step on a.u gives z = 1 - 2e^-t + e^-2t."""
    ab = _ab()
    assert [v.name for v in ab.states] == ["a.x", "b.z"]
    assert [v.name for v in ab.inputs] == ["a.u"]
    assert [v.name for v in ab.outputs] == ["a.y1", "b.y1"]
    sc = Scenario(5.0, {"a.u": Step(0.0, 0.0, 1.0)}, solver=SolverOptions("rk4", step=1e-3))
    tr = h2loop.simulate(ab, None, sc)
    np.testing.assert_allclose(tr["b.z [-]"], _exact(tr.t), atol=1e-12)


def test_composite_linearises_and_finds_its_operating_point():
    """Oracle: A = [[-1, 0], [2, -2]], B = [[1], [0]] by hand; the equilibrium of u = 1 is x = z = 1."""
    ab = _ab()
    lin = linearize(ab, [0.0, 0.0], [0.0])
    np.testing.assert_allclose(np.asarray(lin.A), [[-1.0, 0.0], [2.0, -2.0]], atol=1e-14)
    np.testing.assert_allclose(np.asarray(lin.B), [[1.0], [0.0]], atol=1e-14)
    op = find_operating_point(ab, [1.0])
    np.testing.assert_allclose(np.asarray(op.x), [1.0, 1.0], atol=1e-10)


def test_batch_over_component_parameters():
    """Oracle: the single runs of each design (vmap over a composite's params must not change a number)."""
    ab = _ab()
    sc = Scenario(2.0, {"a.u": Step(0.0, 0.0, 1.0)}, solver=SolverOptions("rk4", step=1e-3))
    designs = []
    for k in (0.5, 1.0, 2.0):
        p = {"a": dict(ab.params["a"]), "b": dict(ab.params["b"])}
        p["b"]["B"] = np.asarray(ab.params["b"]["B"]) * k
        designs.append(p)
    tr = h2loop.batch(ab, None, sc, plant_params=h2loop.sim.stack(designs))
    for i, p in enumerate(designs):
        single = h2loop.simulate(ab, None, sc, plant_params=p)
        np.testing.assert_allclose(tr["b.z [-]"][i], single["b.z [-]"], rtol=1e-13, atol=1e-15)


def test_connection_errors_name_what_is_wrong():
    """Oracle: the rules of connect (unknown names with the close match, units, one source per input, loops)."""
    a = LinearPlant([[-1.0]], [[1.0]], states=[("x", "m")], inputs=[("u", "m")])
    b = LinearPlant([[-2.0]], [[2.0]], states=[("z", "-")], inputs=[("w", "-")])
    with pytest.raises(H2loopError, match=r"unknown component.*'aa'.*did you mean 'a'"):
        h2loop.connect({"a": a, "b": b}, [("aa.x", "b.w")])
    with pytest.raises(H2loopError, match=r"unknown state or output.*'xx'"):
        h2loop.connect({"a": a, "b": b}, [("a.xx", "b.w")])
    with pytest.raises(H2loopError, match=r"a\.x is in \[m\] but b\.w expects \[-\]"):
        h2loop.connect({"a": a, "b": b}, [("a.x", "b.w")])
    c = LinearPlant([[-2.0]], [[2.0]], states=[("z", "m")], inputs=[("w", "m")])
    with pytest.raises(H2loopError, match=r"b\.w is connected twice"):
        h2loop.connect({"a": a, "b": c}, [("a.x", "b.w"), ("b.z", "b.w")])
    # direct feedthrough both ways: y_a = x + u reads u, y_b = z + w reads w, wired in a ring
    fa = LinearPlant([[-1.0]], [[1.0]], [[1.0]], [[1.0]], states=[("x", "-")], inputs=[("u", "-")],
                     outputs=[("y", "-")])
    fb = LinearPlant([[-1.0]], [[1.0]], [[1.0]], [[1.0]], states=[("z", "-")], inputs=[("w", "-")],
                     outputs=[("v", "-")])
    with pytest.raises(H2loopError, match=r"algebraic loop"):
        h2loop.connect({"a": fa, "b": fb}, [("a.y", "b.w"), ("b.v", "a.u")])


def test_multirate_coupling_error_is_first_order_in_the_tick():
    """Oracle: the analytic response; each group sees the other's tick-start state (Jacobi), so the coupling
    error falls linearly with the tick (order 1 ± 0.1 by regression), and vanishes when one group holds
    everything."""
    ab = _ab()
    ticks = np.array([0.1, 0.05, 0.025, 0.0125])
    errs = []
    for tick in ticks:
        opts = SolverOptions("rk4", step=1e-3, groups=((("b",), SolverOptions("rk4", step=5e-4)),))
        tr = h2loop.simulate(ab, None, Scenario(5.0, {"a.u": Step(0.0, 0.0, 1.0)}, tick=float(tick), solver=opts))
        errs.append(np.max(np.abs(tr["b.z [-]"] - _exact(tr.t))))
    order = np.polyfit(np.log(ticks), np.log(errs), 1)[0]
    assert abs(order - 1.0) < 0.1, (order, errs)
    one = SolverOptions("rk4", step=1e-3, groups=((("a", "b"), SolverOptions("rk4", step=1e-3)),))
    tr = h2loop.simulate(ab, None, Scenario(5.0, {"a.u": Step(0.0, 0.0, 1.0)}, tick=0.1, solver=one))
    np.testing.assert_allclose(tr["b.z [-]"], _exact(tr.t), atol=1e-12)


def test_multirate_is_a_solver_object():
    """Oracle: the same Jacobi scheme with a fine RK4 in the group (the held-input problem solved to 1e-12),
    to ROS3's tolerance; the options' route: SolverOptions with groups builds the same Multirate object and
    the same numbers, bitwise. A group may carry a stiff solver's state (ROS3) while the rest takes RK4 steps."""
    ab = _ab()
    opts = SolverOptions("rk4", step=1e-3, groups=((("b",), SolverOptions("rosenbrock", rtol=1e-8, atol=1e-12)),))
    direct = Multirate(((("b",), ROS3(1e-8, 1e-12, 4096)),), rest=RK4(1e-3))
    assert from_options(opts) == direct
    fine = Multirate(((("b",), RK4(1e-4)),), rest=RK4(1e-3))
    runs = [h2loop.simulate(ab, None, Scenario(5.0, {"a.u": Step(0.0, 0.0, 1.0)}, tick=0.05, solver=s))
            for s in (opts, direct, fine)]
    np.testing.assert_array_equal(runs[0]["b.z [-]"], runs[1]["b.z [-]"])
    np.testing.assert_allclose(runs[1]["b.z [-]"], runs[2]["b.z [-]"], atol=1e-7)
    with pytest.raises(H2loopError, match=r"in no group.*rest="):
        h2loop.simulate(ab, None, Scenario(1.0, {"a.u": 1.0}, tick=0.1, solver=Multirate(((("b",), RK4()),))))


def test_groups_are_validated():
    """Oracle: the rules of simulation.groups (known components, each in one group)."""
    ab = _ab()
    bad = SolverOptions("rk4", groups=((("c",), SolverOptions("rk4")),))
    with pytest.raises(H2loopError, match=r"unknown component.*'c'"):
        h2loop.simulate(ab, None, Scenario(1.0, {"a.u": 1.0}, tick=0.1, solver=bad))
    twice = SolverOptions("rk4", groups=((("a",), SolverOptions("rk4")), (("a", "b"), SolverOptions("rk4"))))
    with pytest.raises(H2loopError, match=r"more than one group"):
        h2loop.simulate(ab, None, Scenario(1.0, {"a.u": 1.0}, tick=0.1, solver=twice))


def test_scenario_file_groups():
    """Oracle: the file's [[simulation.groups]] tables become the solver options' groups."""
    spec = scenario_from_dict({"params": "textbook_first_order", "simulation": {
        "duration": 2.0, "groups": [{"components": ["reformer"], "solver": "rosenbrock", "rtol": 1e-6}]}})
    (names, opts), = spec.scenario.solver.groups
    assert names == ("reformer",) and opts.method == "rosenbrock" and opts.rtol == 1e-6


def test_block_structure_of_a_composite():
    """Oracle: the concatenation rule of core/composite_blocks.py: a dense component after a block-structured one
    reads its last block; an upstream connection gives no structure."""
    class Chain(LinearPlant):
        def block_structure(self):
            return (1, 1, 1), (-1, -1, -1)

    A = np.diag([-1.0, -1.0, -1.0]) + np.diag([1.0, 1.0], -1)
    r = Chain(A, np.eye(3)[:, :1], states=[("n1", "-"), ("n2", "-"), ("n3", "-")], inputs=[("feed", "-")])
    tank = LinearPlant([[-1.0], ], [[1.0]], states=[("level", "-")], inputs=[("in", "-")])
    down = h2loop.connect({"r": r, "tank": tank}, [("r.n3", "tank.in")])
    assert composite_blocks(down) == ((1, 1, 1, 1), (-1, -1, -1, -1))
    up = h2loop.connect({"tank": tank, "r": r}, [("r.n3", "tank.in")])
    assert composite_blocks(up) is None
