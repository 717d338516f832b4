"""hung2020_fit: the hung2020 bicycle fitted to the published numbers of Figs. 4-10 (h2loop.fitting.published).

Oracles: the reference values of an independent implementation of the specification (docs/studies/hung2020.md
section 6: window means of the stack power and the peak propulsion force) for the metrics of set ``hung2020``
computed the fit's way; the published-number file (one column entry per number of Figs. 4-10, counted from its
sources); the fit file and the scenario files, which must state the same targets and scenarios as the module.
"""

import dataclasses
import re
import tomllib

import numpy as np
import pytest

from h2loop import params as registry
from h2loop.fitting import published
from h2loop.fitting.spec import load_fit

FIT_FILE = "examples/fit/hung2020_fit.toml"
FIGS_4_10 = re.compile(r"Fig\. (4|5|6|7|8|9|10)(?![0-9])")


def _figs_4_10(pub):
    return [k for k, e in pub.items() if FIGS_4_10.search(e["source"])]


def test_fit_file_states_the_module_targets():
    spec = load_fit(FIT_FILE)
    expected = published.targets()
    assert set(spec.targets) == set(expected)
    assert set(expected) | set(published.DERIVED) == set(_figs_4_10(published.load_published()))
    for key, t in expected.items():
        got = spec.targets[key]
        if got.relative_to is not None and got.relative_to.scenario is None:  # the target's own, by default
            got = dataclasses.replace(got, relative_to=dataclasses.replace(got.relative_to,
                                                                           scenario=got.stat.scenario))
        assert (got.stat, got.relative_to, got.value) == (t.stat, t.relative_to, t.value), key
        assert got.weight == pytest.approx(t.weight, rel=1e-5), key
    assert {label: (c.path.name, c.overrides) for label, c in spec.cases.items()} == {
        label: (f"hung2020_{s}.toml", fixed) for label, (s, fixed) in published.CASES.items()}


@pytest.mark.parametrize("name", ["flat", "slope"])
def test_scenarios_are_the_scenario_files(name):
    with open(f"scenarios/hung2020_{name}.toml", "rb") as f:
        data = tomllib.load(f)
    assert data.pop("params") == "hung2020"
    data.pop("description")
    assert data == published.SCENARIOS[name]


def test_fitted_set_is_tagged_and_loads_in_a_scenario(tmp_path):
    ps = registry.load("hung2020_fit")
    base = registry.load("hung2020")
    free = load_fit(FIT_FILE).free
    for key, (_, lo, hi) in free.items():
        p = ps.parameter(key)
        assert p.tag == "C" and "examples/fit/hung2020_fit.toml" in p.source, key
        assert lo <= p.value <= hi, key  # within the physical bounds of the fit
    unchanged = [k for k in base.parameters if k not in free]
    assert all(ps[k] == base[k] for k in unchanged)
    from h2loop.io.scenario_file import load_scenario

    (tmp_path / "s.toml").write_text(open("scenarios/hung2020_flat.toml").read().replace(
        'params = "hung2020"', 'params = "hung2020_fit"'))
    assert load_scenario(tmp_path / "s.toml").params.name == "hung2020_fit"


@pytest.mark.slow  # seven 120 s scenarios for each of two sets
def test_comparison_column_against_the_reference_implementation():
    col = published.comparison_column()
    pub = published.load_published()
    assert list(col) == [k for k in pub if k in set(_figs_4_10(pub)) | {"nominal_efficiency"}]
    ref = {"power_k40": 346.089215, "force_k40": 74.1194851, "power_pi_flat": 346.183706,
           "power_pi_g17": 608.060649, "power_pi_g26": 763.014340}  # spec section 6, [110, 120) and stage means
    for key, value in ref.items():
        assert col[key]["hung2020"] == pytest.approx(value, rel=1e-6), key
    assert col["nominal_efficiency"]["hung2020"] == pytest.approx(48.0, abs=0.05)
    for key, c in col.items():
        assert c["published"] == pub[key]["value"]
        assert c["hung2020_fit"] is None or np.isfinite(c["hung2020_fit"]), key
