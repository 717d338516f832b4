"""The Mamdani engine, its membership functions and .fis I/O.

Oracles: scikit-fuzzy (membership functions, rule evaluation with np.fmin/np.fmax, ``defuzz`` centroid / mom)
on
random rule bases with the same output sampling; an independent scalar implementation of the reference
specification of the Kp scheduler (plain Python sums over x_k = k/1000, breakpoints m/6.0) at the breakpoint
lattice, the midpoints and random points; the Ruspini property of the specified partitions.
"""

import math

import jax
import numpy as np
import pytest

from h2loop.controllers import MamdaniFIS, kp_scheduler
from h2loop.controllers.fuzzy_membership import membership
from h2loop.core.errors import ParameterError, UnknownNameError
from h2loop.params import path as param_path

fuzz = pytest.importorskip("skfuzzy")


# ---------------------------------------------------------------- the spec's system, written out independent
def _ref_trap(x, a, b, c, d):
    up = 1.0 if x >= b else 0.0 if x <= a else (x - a) / (b - a)
    down = 1.0 if x <= c else 0.0 if x >= d else (d - x) / (d - c)
    return min(up, down)


def _ref_terms(lo, hi):
    u = [(6 * lo + k * (hi - lo)) / 6.0 for k in range(7)]
    inf = math.inf
    return [(-inf, -inf, u[1], u[2]), (u[1], u[2], u[2], u[3]), (u[2], u[3], u[3], u[4]),
            (u[3], u[4], u[4], u[5]), (u[4], u[5], inf, inf)]


_REF_RULES = [["VSM", "VSM", "MDM", "B", "VB"], ["SM", "SM", "MDM", "B", "B"],
              ["VSM", "SM", "MDM", "SM", "VB"], ["SM", "SM", "MDM", "SM", "SM"],
              ["VSM", "SM", "MDM", "SM", "VSM"]]
_KP = ["VSM", "SM", "MDM", "B", "VB"]


def _reference_kp(E, P):
    te, tp, tk = _ref_terms(-1, 1), _ref_terms(0, 1), _ref_terms(0, 1)
    W = [0.0] * 5
    for i in range(5):
        for j in range(5):
            w = min(_ref_trap(E, *te[j]), _ref_trap(P, *tp[i]))
            c = _KP.index(_REF_RULES[i][j])
            W[c] = max(W[c], w)
    num = den = 0.0
    for k in range(1001):
        x = k / 1000
        a = max(min(W[c], _ref_trap(x, *tk[c])) for c in range(5))
        num += x * a
        den += a
    return num / den


def _check_points():
    e_lat = [m / 6.0 for m in range(-6, 7)]
    p_lat = [m / 6.0 for m in range(0, 7)]
    e_mid = [(2 * m + 1) / 12.0 for m in range(-6, 6)]
    p_mid = [(2 * m + 1) / 12.0 for m in range(0, 6)]
    pts = [(e, p) for e in e_lat + e_mid for p in p_lat + p_mid]
    rng = np.random.default_rng(7)
    pts += list(zip(rng.uniform(-1, 1, 120), rng.uniform(0, 1, 120), strict=True))
    return np.array(pts)


@pytest.fixture(scope="module")
def spec_fis():
    return MamdaniFIS.from_fis(param_path("maghfiroh2020_kp.fis"))


def test_shipped_fis_matches_spec_reference(spec_fis):
    """Oracle: independent scalar implementation of the reference spec (1001-point centroid) to 1e-12."""
    pts = _check_points()
    got = np.asarray(jax.jit(spec_fis)(pts[:, 0], pts[:, 1]))
    ref = np.array([_reference_kp(e, p) for e, p in pts])
    np.testing.assert_allclose(got, ref, rtol=0, atol=1e-12)
    assert ref.min() == pytest.approx(0.12937067, abs=1e-8)
    assert ref.max() == pytest.approx(0.87062933, abs=1e-8)


def test_shipped_fis_is_the_builder_and_round_trips(spec_fis, tmp_path):
    """Oracle: the spec's text (17-digit numbers, linzmf/linsmf shoulders); write + read is the identity."""
    assert spec_fis == kp_scheduler()
    text = param_path("maghfiroh2020_kp.fis").read_text()
    assert "MF1='NB':'linzmf',[-0.66666666666666663 -0.33333333333333331]" in text
    assert "MF5='VB':'linsmf',[0.66666666666666663 0.83333333333333337]" in text
    assert text.count(" (1) : 1") == 25
    spec_fis.to_fis(tmp_path / "x.fis")
    assert MamdaniFIS.from_fis(tmp_path / "x.fis") == spec_fis


def test_partitions_are_ruspini_and_open(spec_fis):
    """Oracle: spec section 2, memberships add to 1 on the universe; outside it the nearest end's values."""
    for v in spec_fis.inputs + (spec_fis.output,):
        x = np.linspace(v.lo, v.hi, 997)
        np.testing.assert_allclose(np.asarray(v.memberships(x)).sum(axis=-1), 1.0, atol=1e-15)
        far = np.asarray(v.memberships(np.array([v.lo - 5.0, v.hi + 5.0])))
        np.testing.assert_array_equal(far, np.asarray(v.memberships(np.array([v.lo, v.hi]))))


def test_evaluate_by_name_vmap_and_errors(spec_fis):
    """Oracle: the same numbers through evaluate(), vmap and the positional call; errors name the input."""
    e, p = np.array([0.2, -0.7]), np.array([0.9, 0.1])
    a = np.asarray(spec_fis.evaluate(error=e, power=p))
    b = np.asarray(jax.vmap(spec_fis)(e, p))
    np.testing.assert_array_equal(a, b)
    assert a[0] == pytest.approx(_reference_kp(0.2, 0.9), abs=1e-12)
    with pytest.raises(UnknownNameError, match="eror"):
        spec_fis.evaluate(eror=e, power=p)
    with pytest.raises(UnknownNameError, match="XX"):
        MamdaniFIS(spec_fis.inputs, spec_fis.output, ["IF error IS XX THEN kp IS VSM"])
    with pytest.raises(ParameterError, match="defuzz"):
        MamdaniFIS(spec_fis.inputs, spec_fis.output, spec_fis.rules, defuzz="lom")


def test_uncovered_input_returns_default():
    """Oracle: the definition of the declared default (no rule fires → default, never NaN)."""
    fis = MamdaniFIS([("x", (0, 1), [("lo", "trimf", (0, 0.1, 0.2)), ("hi", "trimf", (0.8, 0.9, 1.0))])],
                     ("y", (0, 1), [("a", "trimf", (0, 0.2, 0.4)), ("b", "trimf", (0.6, 0.8, 1.0))]),
                     ["IF x IS lo THEN y IS a", "IF x IS hi THEN y IS b"], default=0.37)
    out = np.asarray(fis(np.array([0.5, 0.1])))
    assert out[0] == 0.37 and out[1] == pytest.approx(0.2, abs=1e-12)


# ---------------------------------------------------------------- random rule bases against scikit-fuzzy
_SK = {"trimf": fuzz.trimf, "trapmf": fuzz.trapmf}


def _random_mf(rng, lo, hi):
    kind = rng.choice(["trimf", "trapmf", "gaussmf"])
    if kind == "gaussmf":
        return kind, (float(rng.uniform(0.05, 0.4) * (hi - lo)), float(rng.uniform(lo, hi)))
    n = 3 if kind == "trimf" else 4
    pts = np.sort(rng.uniform(lo - 0.2 * (hi - lo), hi + 0.2 * (hi - lo), n))
    return kind, tuple(float(v) for v in pts)


def _sk_mf(kind, params, x):
    x = np.atleast_1d(np.asarray(x, dtype=float))
    if kind == "gaussmf":
        return fuzz.gaussmf(x, params[1], params[0])
    return _SK[kind](x, list(params))


def _random_fis(rng, and_method, imp_method, defuzz):
    inputs = []
    for i in range(int(rng.integers(1, 4))):
        lo, hi = sorted(rng.uniform(-3, 3, 2))
        terms = [(f"t{j}", *_random_mf(rng, lo, hi)) for j in range(int(rng.integers(2, 5)))]
        inputs.append((f"x{i}", (lo, hi), terms))
    out_terms = [(f"o{j}", *_random_mf(rng, 0.0, 1.0)) for j in range(int(rng.integers(2, 6)))]
    rules = []
    for _ in range(int(rng.integers(3, 12))):
        ante = [int(rng.integers(0, len(v[2]) + 1)) for v in inputs]
        if not any(ante):
            ante[0] = 1
        rules.append((ante, int(rng.integers(1, len(out_terms) + 1)), 1.0, str(rng.choice(["and", "or"]))))
    return MamdaniFIS(inputs, ("y", (0.0, 1.0), out_terms), rules, and_method=and_method,
                      imp_method=imp_method, defuzz=defuzz, centroid="trapezoid", n_samples=201)


def _sk_eval(fis, xs):
    y = np.linspace(0.0, 1.0, fis.n_samples)
    agg = np.zeros_like(y)
    for ante, cons, _, conn in fis.rules:
        mus = [float(_sk_mf(v.terms[i - 1][1], v.terms[i - 1][2], x)[0])
               for v, x, i in zip(fis.inputs, xs, ante, strict=True) if i]
        if conn == "and":
            w = mus[0]
            for m in mus[1:]:
                w = np.fmin(w, m) if fis.and_method == "min" else w * m
        else:
            w = mus[0]
            for m in mus[1:]:
                w = np.fmax(w, m)
        _, kind, params = fis.output.terms[cons - 1]
        mu_c = _sk_mf(kind, params, y)
        agg = np.fmax(agg, np.fmin(w, mu_c) if fis.imp_method == "min" else w * mu_c)
    if agg.sum() == 0:
        return None
    return fuzz.defuzz(y, agg, "centroid" if fis.defuzz == "centroid" else fis.defuzz)


@pytest.mark.parametrize("seed", range(8))
def test_random_rule_bases_match_scikit_fuzzy(seed):
    """Oracle: scikit-fuzzy membership functions, fmin/fmax inference and defuzz on the same 201 samples
    (1e-9)."""
    rng = np.random.default_rng(seed)
    and_m, imp_m = ["min", "prod"][seed % 2], ["min", "prod"][(seed // 2) % 2]
    fis = _random_fis(rng, and_m, imp_m, ["centroid", "mom"][(seed // 4) % 2])
    xs = np.stack([rng.uniform(v.lo, v.hi, 25) for v in fis.inputs])
    got = np.asarray(jax.jit(fis)(*xs))
    checked = 0
    for k in range(xs.shape[1]):
        ref = _sk_eval(fis, xs[:, k])
        if ref is None:
            assert got[k] == fis.default
            continue
        assert got[k] == pytest.approx(ref, abs=1e-9), (k, fis.rule_text())
        checked += 1
    assert checked > 0


@pytest.mark.parametrize("kind,params", [("trimf", (0.1, 0.4, 0.9)), ("trapmf", (-0.2, 0.1, 0.3, 0.8)),
                                         ("gaussmf", (0.2, 0.45)), ("trimf", (0.0, 0.0, 0.5))])
def test_membership_functions_match_scikit_fuzzy(kind, params):
    """Oracle: skfuzzy.trimf/trapmf/gaussmf, bit for bit up to 1e-15."""
    x = np.linspace(-0.5, 1.5, 801)
    np.testing.assert_allclose(np.asarray(membership(kind, params, x)), _sk_mf(kind, params, x), atol=1e-15)


def test_bisector_within_one_sample_of_scikit_fuzzy(spec_fis):
    """Oracle: scikit-fuzzy's bisector of area; the sampled (MATLAB) bisector lies within one sample of it."""
    fis = MamdaniFIS(spec_fis.inputs, spec_fis.output, spec_fis.rules, defuzz="bisector")
    y = fis.samples()
    e, p = np.array([0.2, -0.5, 0.9]), np.array([0.3, 0.8, 0.1])
    A = np.asarray(jax.jit(fis.aggregate)(e, p))
    got = np.asarray(fis(e, p))
    for k in range(3):
        assert abs(got[k] - fuzz.defuzz(y, A[k], "bisector")) <= 1.0 / 1000 + 1e-12


def test_fast_centroid_equals_dense_sums(spec_fis):
    """Oracle: the dense plain-sum evaluation of eq. (1) (the definition); the prefix-sum path agrees to
    1e-13,
    also for a random chain partition of trapezoids and off-universe inputs."""
    assert spec_fis.chain() is not None
    rng = np.random.default_rng(3)
    e, p = rng.uniform(-1.5, 1.5, 2000), rng.uniform(-0.3, 1.3, 2000)
    np.testing.assert_allclose(np.asarray(jax.jit(spec_fis)(e, p)), np.asarray(jax.jit(spec_fis.dense)(e, p)),
                               rtol=0, atol=1e-13)
    cuts = np.sort(rng.uniform(0.05, 0.95, 6))
    terms = [("t0", "linzmf", (cuts[0], cuts[1])), ("t1", "trapmf", (cuts[0], cuts[1], cuts[2], cuts[3])),
             ("t2", "trapmf", (cuts[2], cuts[3], cuts[4], cuts[5])), ("t3", "linsmf", (cuts[4], cuts[5]))]
    fis = MamdaniFIS(spec_fis.inputs, ("kp", (0.0, 1.0), terms),
                     [(r[0], 1 + (r[1] - 1) % 4, r[2], r[3]) for r in spec_fis.rules])
    assert fis.chain() is not None
    np.testing.assert_allclose(np.asarray(jax.jit(fis)(e, p)), np.asarray(jax.jit(fis.dense)(e, p)),
                               rtol=0, atol=1e-13)


def test_bucket_search_equals_searchsorted():
    """Oracle: numpy.searchsorted on the same tables, for levels on the bucket edges, on table values and at
    random (the index bounds per bucket are exact, so the search must be too)."""
    from h2loop.controllers.fuzzy_fast import _BUCKETS, _searcher

    rng = np.random.default_rng(5)
    ramp = np.minimum(1.0, np.maximum(0.0, (np.arange(300) - 40) / 170.0))  # a ramp with flat ends
    steep = np.exp(-((np.arange(300) - 299) / 25.0) ** 2)  # a Gaussian flank: several samples per bucket
    for table in (ramp, steep):
        W = np.concatenate([np.arange(_BUCKETS + 1) / _BUCKETS, table, rng.uniform(0, 1, 500), [0.0, 1.0]])
        for side in ("left", "right"):
            for arr, negate in ((table, False), (-table[::-1], True)):
                got = np.asarray(jax.jit(_searcher(arr, side, negate))(W))
                np.testing.assert_array_equal(got, np.searchsorted(arr, -W if negate else W, side=side))


def test_large_batches_are_chunked_with_the_same_numbers(spec_fis):
    """Oracle: the dense plain-sum evaluation (the definition) point by point; a batch above the chunking
    threshold (padded, split over threads, broadcast against a scalar) gives the unchunked numbers."""
    from h2loop.controllers.fuzzy_batch import CHUNK

    rng = np.random.default_rng(11)
    n = 4 * CHUNK + 123
    e = rng.uniform(-1.2, 1.2, n)
    got = np.asarray(spec_fis.evaluate(error=e, power=0.4))
    assert got.shape == (n,)
    np.testing.assert_allclose(got, np.asarray(jax.jit(spec_fis.dense)(e, np.full(n, 0.4))), rtol=0, atol=1e-13)
