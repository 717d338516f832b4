"""A chunk of bound numbers stacked in one pass (sweep/bound.py) equals the design-by-design path.

Oracle: the per-design path (``ParameterSet.with_overrides`` + ``System.values_for`` for every design, then
``sim.stack`` of the trees): same rows, same batched pytree (structure, dtypes, shapes, values bit for bit).
No simulation runs here.
"""

from pathlib import Path

import jax
import numpy as np
import pytest

from h2loop.run import prepare
from h2loop.sweep import load_sweep
from h2loop.sweep.bound import all_bound, bound_chunk
from h2loop.sweep.runner import _built_chunk

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def spec_ref(tmp_path_factory):
    p = tmp_path_factory.mktemp("bound") / "s.toml"
    p.write_text(f'scenario = "{ROOT / "scenarios" / "hung2020_flat.toml"}"\nmethod = "random"\nsamples = 6\n'
                 'chunk_size = 8\n[vary."plant.stack.cells"]\nlow = 10.0\nhigh = 40.0\n'
                 '[vary."plant.stack.fuel_pressure"]\nlow = 1.0\nhigh = 3.5\n')
    spec = load_sweep(p)
    return spec, prepare(spec.base)


def _chunk():
    # the fourth design is out of range (a negative pressure): invalid alone, the others still run
    return [{"plant.stack.cells": 10.0 + 5 * i, "plant.stack.fuel_pressure": -1.0 if i == 3 else 1.0 + 0.4 * i}
            for i in range(6)]


def test_bound_chunk_equals_design_by_design(spec_ref):
    spec, ref = spec_ref
    chunk = _chunk()
    assert all_bound(ref[0], chunk)
    rows_b, valid_b, trees_b = bound_chunk(spec, ref[0], chunk, spec.fingerprint)
    rows_d, valid_d, trees_d = _built_chunk(spec, ref, chunk, spec.fingerprint)
    assert rows_b == rows_d and valid_b == valid_d == [0, 1, 2, 4, 5]
    assert rows_b[3]["status"] == "invalid" and "fuel_pressure" in rows_b[3]["message"]
    assert jax.tree_util.tree_structure(trees_b) == jax.tree_util.tree_structure(trees_d)
    for a, b in zip(jax.tree_util.tree_leaves(trees_b), jax.tree_util.tree_leaves(trees_d), strict=True):
        assert a.shape == b.shape and a.dtype == b.dtype
        np.testing.assert_array_equal(np.asarray(a), np.asarray(b))
    assert jax.tree_util.tree_leaves(trees_b)[0].shape[0] == spec.chunk_size  # padded


def test_mixed_or_structural_keys_take_the_design_by_design_path(spec_ref):
    _, (system, _) = spec_ref
    assert not all_bound(system, [{"plant.stack.cells": 20.0}, {"plant.stack.fuel_pressure": 2.0}])
    assert not all_bound(system, [{"no such key": 1.0}])
    assert not all_bound(system, [])
