"""The designs of a sweep: grids (cartesian products), Latin hypercube and random samples, and their keys.

Each design is a dict ``{key: value}`` of the varied parameters, keyed by the hash of those values and of the
scenario (``SweepSpec.fingerprint``), so a re-run recognises what is already done.
"""

from __future__ import annotations

import hashlib
import itertools
import json

import numpy as np
from scipy.stats import qmc

__all__ = ["designs", "design_key", "sweep_fingerprint"]


def _grid_values(rng):
    if rng.values is not None:
        return list(rng.values)
    if rng.log:
        vals = np.geomspace(rng.start, rng.stop, rng.num)
    else:
        vals = np.linspace(rng.start, rng.stop, rng.num)
    vals = [float(v) for v in vals]
    return [round(v) for v in vals] if rng.integer else vals


def designs(spec) -> list[dict]:
    """All designs of ``spec`` in a deterministic order."""
    keys = list(spec.vary)
    if spec.method == "grid":
        axes = [_grid_values(spec.vary[k]) for k in keys]
        return [dict(zip(keys, combo, strict=True)) for combo in itertools.product(*axes)]
    n, d = spec.samples, len(keys)
    if spec.method == "lhs":
        u = qmc.LatinHypercube(d=d, seed=spec.seed).random(n)
    else:
        u = np.random.default_rng(spec.seed).random((n, d))
    out = []
    for row in u:
        design = {}
        for k, x in zip(keys, row, strict=True):
            r = spec.vary[k]
            v = float(np.exp(np.log(r.low) + x * (np.log(r.high) - np.log(r.low)))) if r.log else \
                float(r.low + x * (r.high - r.low))
            design[k] = round(v) if r.integer else v
        out.append(design)
    return out


def design_key(fingerprint: str, design: dict) -> str:
    """Stable key of a design under a scenario fingerprint."""
    payload = json.dumps({"scenario": fingerprint, "design": design}, sort_keys=True)
    return hashlib.sha256(payload.encode()).hexdigest()[:20]


def sweep_fingerprint(spec) -> str:
    """Hash of what decides a sweep's rows and columns: scenario, method, ranges, seed, samples, keep."""
    payload = {"scenario": spec.fingerprint, "method": spec.method, "samples": spec.samples, "seed": spec.seed,
               "vary": {k: v.model_dump() for k, v in spec.vary.items()}, "keep": spec.keep.model_dump()}
    return hashlib.sha256(json.dumps(payload, sort_keys=True, default=repr).encode()).hexdigest()[:16]
