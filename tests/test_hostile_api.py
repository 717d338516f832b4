"""The Python API checks what it is given: parameter pytrees passed to ``simulate``/``batch`` must have the
keys of the defaults and hold numbers, and every scenario signal must drive a plant input or be read by a
controller; each mistake is an h2loop error naming the key and what is valid.

Oracle: the defaults' pytrees (``plant.params``, ``controller.params``) define the valid keys; a correct
override still changes the result (kp = 3 differs from the default kp = 1.5), so the checks reject only
mistakes.
"""

import dataclasses
from pathlib import Path

import numpy as np
import pytest

import h2loop
from h2loop.core.errors import H2loopError, UnknownNameError
from h2loop.core.signal import Constant
from h2loop.io import load_scenario
from h2loop.run import prepare
from h2loop.sim import stack

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def loop():
    spec = load_scenario(ROOT / "scenarios" / "first_order_pi.toml", {"simulation.duration": 5.0})
    return prepare(spec)


def _ctrl(loop, **change):
    params = dict(loop[0].controllers[0].params)
    for k, v in change.items():
        if v is None:
            params.pop(k)
        else:
            params[k] = v
    return params


CASES = [
    ("unknown controller key", lambda s: {"controller_params": _ctrl(s, kpp=3.0)}, UnknownNameError,
     "unknown key in controller_params (PID) 'kpp'; did you mean 'kp'?"),
    ("missing controller key", lambda s: {"controller_params": _ctrl(s, kp=None)}, H2loopError,
     "controller_params (PID) lacks the key 'kp'; it needs every key of the default: kd, ki, kp"),
    ("string value", lambda s: {"controller_params": _ctrl(s, kp="abc")}, H2loopError,
     "controller_params (PID)['kp'] = 'abc' is not a number"),
    ("None value", lambda s: {"controller_params": _ctrl(s, kp=object())}, H2loopError, "is not a number"),
    ("bool value", lambda s: {"controller_params": _ctrl(s, kp=True)}, H2loopError,
     "controller_params (PID)['kp'] = True is not a number"),
    ("list for one number", lambda s: {"controller_params": _ctrl(s, kp=[1.0, 2.0])}, H2loopError,
     "controller_params (PID)['kp'] = [1.0, 2.0] is not a number: valid is one number"),
    ("list for the dict", lambda s: {"controller_params": [1.0, 2.0]}, H2loopError,
     "controller_params (PID) = [1.0, 2.0] is not a dict: valid is a dict with the keys of the default: kd"),
    ("unknown plant key", lambda s: {"plant_params": dict(s[0].plant.params, E=1.0)}, UnknownNameError,
     "unknown key in plant_params (FirstOrderLag) 'E'; known: gain, time_constant"),
    ("plant params not a dict", lambda s: {"plant_params": 3.0}, H2loopError, "plant_params (FirstOrderLag)"),
    ("too many controller entries", lambda s: {"controller_params": (_ctrl(s), _ctrl(s))}, H2loopError,
     "controller_params has 2 entries for 1 controllers"),
]


@pytest.mark.parametrize("name,kwargs,exc,hint", CASES, ids=[c[0] for c in CASES])
@pytest.mark.parametrize("fn", ["simulate", "batch"])
def test_bad_parameter_pytrees_are_named(loop, name, kwargs, exc, hint, fn):
    system, scenario = loop
    kw = kwargs(loop)
    with pytest.raises(exc) as e:
        if fn == "batch":  # a batch of two identical designs (stack() checks the leaves)
            kw = {k: stack([v, v]) if isinstance(v, dict) else v for k, v in kw.items()}
        getattr(h2loop, fn)(system.plant, system.controllers, scenario, **kw)
    if fn == "batch" and "is not a number" in hint:
        hint = "['kp'] = "
    assert hint in str(e.value)


def test_a_correct_override_still_changes_the_result(loop):
    system, scenario = loop
    base = h2loop.simulate(system.plant, system.controllers, scenario)
    faster = h2loop.simulate(system.plant, system.controllers, scenario, controller_params=_ctrl(loop, kp=3.0))
    assert not np.allclose(base["control input [-]"], faster["control input [-]"])
    both = h2loop.batch(system.plant, system.controllers, scenario,
                        controller_params=stack([_ctrl(loop), _ctrl(loop, kp=3.0)]))
    np.testing.assert_array_equal(both["control input [-]"][1], faster["control input [-]"])


def _signals(scenario, drop=(), **add):
    return {k: v for k, v in scenario.signals.items() if k not in drop} | {k: Constant(v) for k, v in add.items()}


SIGNAL_CASES = [  # (name, signals from the scenario, error type, message)
    ("shadowed by a state", lambda sc: _signals(sc, output=1.0), H2loopError,
     "signal 'output' of the scenario would be ignored"),
    ("misspelt, the PI's reference missing", lambda sc: _signals(sc, drop=("reference",), refrence=1.0),
     UnknownNameError, "did you mean 'refrence'"),
    ("unknown extra name", lambda sc: _signals(sc, wind=2.0), UnknownNameError,
     "unknown signal of the scenario (no plant input has that name and no controller reads it) 'wind'; "
     "valid: disturbance, reference"),
    ("misspelt extra beside the right one", lambda sc: _signals(sc, refernce=1.0), UnknownNameError,
     "'refernce'; did you mean 'reference'? Valid: disturbance, reference"),
    ("a controller's output given as a signal", lambda sc: _signals(sc, **{"control input": 1.0}), H2loopError,
     "signal 'control input' of the scenario would be ignored: controller PID writes that name"),
]


@pytest.mark.parametrize("name,signals,exc,hint", SIGNAL_CASES, ids=[c[0] for c in SIGNAL_CASES])
@pytest.mark.parametrize("fn", ["simulate", "batch"])
def test_a_signal_that_would_do_nothing_is_refused(loop, name, signals, exc, hint, fn):
    """Oracle: the valid signals are the plant inputs no controller writes (``disturbance``) and what the PI
    reads (``reference``); the CLI refuses the same names (:func:`h2loop.run.prepare`)."""
    system, scenario = loop
    bad = dataclasses.replace(scenario, signals=signals(scenario))
    kw = {"controller_params": stack([_ctrl(loop), _ctrl(loop)])} if fn == "batch" else {}
    with pytest.raises(exc) as e:
        getattr(h2loop, fn)(system.plant, system.controllers, bad, **kw)
    assert hint in str(e.value)


def test_a_signal_a_controller_reads_is_logged(loop):
    system, scenario = loop
    tr = h2loop.simulate(system.plant, system.controllers, scenario)
    np.testing.assert_array_equal(tr["reference [-]"], scenario.signals["reference"](tr.t))


def test_a_run_too_long_to_hold_is_refused_before_anything_is_allocated(loop):
    """Oracle: the documented limits (:data:`h2loop.sim.plan.MAX_TICKS`, :data:`~h2loop.sim.plan.MAX_VALUES`);
    without them 1e9 s at a 0.1 s tick asked XLA for 480 GB and died with RESOURCE_EXHAUSTED."""
    from h2loop.core.errors import ParameterError
    from h2loop.sim.plan import MAX_TICKS, MAX_VALUES

    system, scenario = loop
    tick = system.controllers[0].sample_time
    long = dataclasses.replace(scenario, duration=tick * MAX_TICKS * 10, log_interval=tick * MAX_TICKS)
    with pytest.raises(ParameterError, match=r"simulation\.duration = .* at most 1e\+09 base ticks"):
        h2loop.simulate(system.plant, system.controllers, long)
    rows = MAX_VALUES // 6 + 10  # six columns: time, output, input, disturbance, measured output, reference
    dense = dataclasses.replace(scenario, duration=tick * rows, log_interval=tick)
    with pytest.raises(ParameterError, match=r"simulation\.log_interval = .* at most 1e\+08 values"):
        h2loop.simulate(system.plant, system.controllers, dense)


def test_what_a_controller_reads_is_found_again_for_another_controller(loop):
    """The names read are cached by the controllers' structure: a PI reading ``setpoint`` instead of
    ``reference`` (a static field) is traced anew, so the same signals are now refused for ``reference``."""
    import copy

    system, scenario = loop
    both = dataclasses.replace(scenario, signals=_signals(scenario, setpoint=1.0))
    with pytest.raises(UnknownNameError, match="'setpoint'; valid: disturbance, reference"):
        h2loop.simulate(system.plant, system.controllers, both)  # the default PI's reads are now cached
    renamed = copy.copy(system.controllers[0])
    object.__setattr__(renamed, "reference", "setpoint")  # a static field: the same PI reading another name
    with pytest.raises(UnknownNameError, match="'reference'; valid: disturbance, setpoint"):
        h2loop.simulate(system.plant, (renamed,), both)
    tr = h2loop.simulate(system.plant, (renamed,), dataclasses.replace(both, signals=_signals(
        scenario, drop=("reference",), setpoint=1.0)))
    assert np.all(tr["setpoint [-]"] == 1.0)
