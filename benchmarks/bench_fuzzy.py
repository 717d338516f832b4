"""Fuzzy inference throughput and the fuzzy-PID design sweep (seed 001).

Workloads:

0. the public ``MamdaniFIS.evaluate`` on 10^6 random points (numpy arrays in, as a user calls it; chunked and
   split over the cores inside), wall time with its CPU time beside it;
1. the 25-rule Kp scheduler (``params/maghfiroh2020_kp.fis``) with the 1001-sample centroid, batched over
   2^20 random inputs: h2loop's exact prefix-sum path, its dense (batch × samples) path, and scikit-fuzzy's
   functions (baseline: memberships, fmin/fmax, defuzz point by point; a few hundred evaluations, same
   process);
2. 10,648 fuzzy-PID designs (kp_max × e_scale × p_scale, 22³) through the 60 s speed-variation test with
   ``sim.batch`` (one vmapped run; compile time measured apart).

Targets: >= 3 M evaluations/s through ``evaluate`` on 10^6 points (2 cores, issue 15); 10,000 designs in <= 5 s
after compile.
"""

from __future__ import annotations

import time

import jax
import jax.numpy as jnp
import numpy as np

import h2loop
import h2loop.params
from h2loop.controllers import MamdaniFIS

try:
    from .common import print_table, record, timed
except ImportError:  # run as a script
    from common import print_table, record, timed


def _chunked(f, chunk):
    return jax.jit(lambda e, p: jax.lax.map(lambda ab: f(*ab), (e.reshape(-1, chunk), p.reshape(-1, chunk)))
                   .reshape(-1))


def _skfuzzy_eval(fis, e, p):
    """Baseline: scikit-fuzzy's functions (memberships, fmin/fmax, defuzz centroid) point by point.

    (scikit-fuzzy's control API needs networkx, which is not a dependency of h2loop.)
    """
    import skfuzzy as fuzz

    def mfs(v, u):
        out = []
        for _, mf, prm in v.terms:
            if mf == "trimf":
                out.append(fuzz.trimf(u, list(prm)))
            elif mf == "linzmf":
                out.append(fuzz.trapmf(u, [u[0] - 1, u[0] - 1, prm[0], prm[1]]))
            else:
                out.append(fuzz.trapmf(u, [prm[0], prm[1], u[-1] + 1, u[-1] + 1]))
        return out

    ue, up, uk = (np.linspace(v.lo, v.hi, 1001) for v in (*fis.inputs, fis.output))
    me, mp, mk = mfs(fis.inputs[0], ue), mfs(fis.inputs[1], up), mfs(fis.output, uk)
    out = []
    for a, b in zip(e, p, strict=False):
        de = [fuzz.interp_membership(ue, m, a) for m in me]
        dp = [fuzz.interp_membership(up, m, b) for m in mp]
        agg = np.zeros_like(uk)
        for (i, j), c, _, _ in fis.rules:
            agg = np.fmax(agg, np.fmin(np.fmin(de[i - 1], dp[j - 1]), mk[c - 1]))
        out.append(fuzz.defuzz(uk, agg, "centroid"))
    return np.array(out)


def _evaluate_record(fis, rng, n: int = 10**6):
    import os

    e, p = rng.uniform(-1, 1, n), rng.uniform(0, 1, n)
    t0 = time.perf_counter()
    fis.evaluate(error=e, power=p).block_until_ready()
    first = time.perf_counter() - t0
    best, cpu = float("inf"), None
    for _ in range(3):
        t0, c0 = time.perf_counter(), time.process_time()
        fis.evaluate(error=e, power=p).block_until_ready()
        if time.perf_counter() - t0 < best:
            best, cpu = time.perf_counter() - t0, time.process_time() - c0
    return record("fuzzy: MamdaniFIS.evaluate, 10^6 points", "h2loop evaluate (public)", best, first - best,
                  designs=n, evals_per_s=n / best, cpu_s=cpu, load=os.getloadavg()[0])


def main(n_eval: int = 1 << 20, chunk: int = 16384, n_side: int = 22):
    fis = MamdaniFIS.from_fis(h2loop.params.path("maghfiroh2020_kp.fis"))
    rng = np.random.default_rng(0)
    e, p = jnp.asarray(rng.uniform(-1, 1, n_eval)), jnp.asarray(rng.uniform(0, 1, n_eval))
    recs = [_evaluate_record(fis, rng)]
    fast = _chunked(fis, chunk)
    first, best, kp = timed(lambda: fast(e, p).block_until_ready(), repeat=3)
    recs.append(record("fuzzy: 25 rules, 1001-pt centroid", "h2loop (prefix sums, jit)", best, first - best,
                       designs=n_eval, evals_per_s=n_eval / best))
    n_dense = n_eval // 8
    dense = _chunked(fis.dense, 4096)
    first_d, best_d, kd = timed(lambda: dense(e[:n_dense], p[:n_dense]).block_until_ready(), repeat=1)
    np.testing.assert_allclose(np.asarray(kp[:n_dense]), np.asarray(kd), atol=1e-13)
    recs.append(record("fuzzy: 25 rules, 1001-pt centroid", "h2loop (dense, jit)", best_d, first_d - best_d,
                       designs=n_dense, evals_per_s=n_dense / best_d))
    n_sk = 200
    t0 = time.perf_counter()
    ks = _skfuzzy_eval(fis, np.asarray(e[:n_sk]), np.asarray(p[:n_sk]))
    w_sk = time.perf_counter() - t0
    recs.append(record("fuzzy: 25 rules, 1001-pt centroid", "scikit-fuzzy functions (baseline)", w_sk,
                       designs=n_sk, evals_per_s=n_sk / w_sk,
                       max_diff=float(np.max(np.abs(ks - np.asarray(kp[:n_sk]))))))

    from h2loop.studies import maghfiroh2020 as study
    from h2loop.studies.maghfiroh2020.pareto import fuzzy_designs
    from h2loop.systems.conveyor import build

    s = build(h2loop.params.load("maghfiroh2020").with_overrides({"controller.type": "fuzzy_pid"}))
    designs, grid = fuzzy_designs(s.controllers[0].params, n_side)
    sc = study.scenario("var")
    first_s, best_s, _ = timed(lambda: h2loop.batch(s.plant, s.controllers, sc, controller_params=designs),
                               repeat=2)
    recs.append(record(f"fuzzy-PID sweep: {len(grid)} designs, 60 s test", "h2loop batch (vmap)", best_s,
                       first_s - best_s, designs=len(grid)))
    print_table(recs)
    ev, fast_r, dense_r, sk = recs[:4]
    print(f"evaluate {ev['evals_per_s'] / 1e6:.2f} M evaluations/s on 10^6 points (CPU {ev['cpu_s']:.2f} s in "
          f"{ev['wall_s']:.2f} s, load {ev['load']:.1f}); "
          f"prefix-sum path {fast_r['evals_per_s'] / 1e6:.2f} M evaluations/s, "
          f"{fast_r['evals_per_s'] / dense_r['evals_per_s']:.0f}x the dense path, "
          f"{fast_r['evals_per_s'] / sk['evals_per_s']:.0f}x scikit-fuzzy "
          f"(which differs by up to {sk['max_diff']:.1e}: its centroid integrates the interpolant); "
          f"sweep {len(grid)} designs in {best_s:.2f} s after {first_s - best_s:.1f} s compile")
    return recs


if __name__ == "__main__":
    main()
