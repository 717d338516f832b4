"""The public API's docstring examples run as doctests.

Oracle: each example states its expected output (derived by hand in the docstring: the analytic response of a
lag, the Jacobian of two cascaded lags, their equilibrium, the scalar Riccati solutions of lqr and dlqr, the
2×2 RGA in closed form, the centroid of a symmetric fuzzy set, a fit that recovers the time constant its data
were made with, a study of a lag against its analytic step response), and doctest compares it with what the code
prints.
The list below is what must carry an ``Examples`` section (issue 17.3).
"""

import doctest
import importlib

import pytest

import h2loop
from h2loop.analysis import find_operating_point, linearize, rga
from h2loop.controllers.fuzzy import MamdaniFIS
from h2loop.controllers.lqr import dlqr, lqr
from h2loop.studies import Study

DOCUMENTED = {"simulate": h2loop.simulate, "batch": h2loop.batch, "connect": h2loop.connect,
              "linearize": linearize, "find_operating_point": find_operating_point, "fit": h2loop.fit,
              "lqr": lqr, "dlqr": dlqr, "MamdaniFIS": MamdaniFIS, "rga": rga, "Study": Study}


@pytest.mark.parametrize("name", sorted(DOCUMENTED))
def test_docstring_examples_run(name):
    func = DOCUMENTED[name]
    assert "\n    Examples\n    --------\n" in func.__doc__, f"{name} has no Examples section"
    globs = dict(vars(importlib.import_module(func.__module__)))
    tests = doctest.DocTestFinder(recurse=False).find(func, name, globs=globs)
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    for t in tests:
        runner.run(t)
    result = runner.summarize(verbose=False)
    assert result.attempted >= 3, f"{name}: only {result.attempted} example lines"
    assert result.failed == 0, f"{name}: {result.failed} of {result.attempted} examples failed (output above)"
