"""A Mamdani fuzzy inference system, vectorised with ``jax.numpy`` (works under ``jit`` and ``vmap``).

For inputs ``x_i`` with term memberships ``mu_ij``, rule ``r`` ("IF x1 IS A AND x2 IS B THEN y IS C") fires
with

    w_r = weight_r · AND_i mu_{i, A_ri}(x_i)          AND = min | prod;  OR = max | probor

(a term index 0 in a rule means "don't care"; a negative index means "IS NOT", ``1 - mu``). Implication
clips (``min``) or scales (``prod``) the consequent, aggregation is ``max``; grouping rules by consequent,
``W_c = max{w_r : C_r = c}``, is exact for both, so the aggregated set on the output samples ``y_k`` is

    A_k = max_c imp(W_c, mu_c(y_k))                                                       (1)

and the output is its defuzzified value:

- ``"centroid"``: ``Σ y_k A_k / Σ A_k`` with plain sums (MATLAB ``defuzz(..., 'centroid')``); with
  ``centroid="trapezoid"`` the centroid of the piecewise-linear interpolant of (y_k, A_k) (scikit-fuzzy);
- ``"bisector"``: the first sample where the running sum of A_k reaches half the total (MATLAB);
- ``"mom"``: the mean of the samples where A_k is maximal (MATLAB and scikit-fuzzy).

The output samples are ``y_k = lo + (hi - lo) k/(n - 1)`` computed as ``(n-1-k)/(n-1)·lo + k/(n-1)·hi``; for
a [0, 1] universe that is ``k/(n-1)`` exactly. The membership tables ``mu_c(y_k)`` are computed once, so an
evaluation is a (batch × terms) → (batch × samples) reduction. Where no rule fires (``Σ A_k = 0``) the
output is ``default`` (documented per system), never NaN.

Rules are text (:func:`parse_rule`) or index tuples; MATLAB ``.fis`` files are read and written by
:mod:`h2loop.controllers.fuzzy_fis` (``MamdaniFIS.from_fis`` / ``to_fis``).
"""

from __future__ import annotations

import math
import re

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np

from ..core.errors import ParameterError, UnknownNameError
from .fuzzy_fast import chain_plan, chain_sums
from .fuzzy_membership import check_mf, membership

__all__ = ["FuzzyVariable", "MamdaniFIS", "parse_rule", "DEFUZZ"]

DEFUZZ = ("centroid", "bisector", "mom")
_METHODS = {"and_method": ("min", "prod"), "or_method": ("max", "probor"), "imp_method": ("min", "prod"),
            "agg_method": ("max",), "defuzz": DEFUZZ, "centroid": ("samples", "trapezoid")}


class FuzzyVariable(eqx.Module):
    """A linguistic variable: a name, a universe ``[lo, hi]`` and named terms ``(name, kind, params)``."""

    name: str = eqx.field(static=True)
    lo: float = eqx.field(static=True)
    hi: float = eqx.field(static=True)
    terms: tuple = eqx.field(static=True)

    def __init__(self, name, universe, terms):
        lo, hi = (float(v) for v in universe)
        if not lo < hi:
            raise ParameterError(f"{name} range", [lo, hi], "lo < hi")
        ts = []
        for t in terms:
            tname, kind, params = t
            ts.append((str(tname), str(kind), check_mf(kind, params, f"{name}.{tname}")))
        if len({t[0] for t in ts}) != len(ts):
            raise ParameterError(f"{name} terms", [t[0] for t in ts], "distinct term names")
        self.name, self.lo, self.hi, self.terms = str(name), lo, hi, tuple(ts)

    @property
    def term_names(self) -> tuple[str, ...]:
        return tuple(t[0] for t in self.terms)

    def term_index(self, term: str) -> int:
        """1-based index of ``term`` (the convention of .fis rule lines)."""
        names = self.term_names
        if term not in names:
            raise UnknownNameError(f"term of {self.name!r}", term, names)
        return names.index(term) + 1

    def memberships(self, x):
        """``(..., n_terms)`` degrees of ``x`` in every term."""
        return jnp.stack([membership(k, p, x) for _, k, p in self.terms], axis=-1)


_RULE = re.compile(r"^\s*IF\s+(?P<ante>.+?)\s+THEN\s+(?P<cons>.+?)(\s+WITH\s+(?P<w>[-+0-9.eE]+))?\s*$",
                   re.IGNORECASE)
_CLAUSE = re.compile(r"^\s*(?P<var>\w+)\s+IS\s+(?P<neg>NOT\s+)?(?P<term>\w+)\s*$", re.IGNORECASE)


def parse_rule(text: str, inputs, output) -> tuple[tuple[int, ...], int, float, str]:
    """Parse ``"IF error IS NB AND power IS VMN THEN kp IS VSM [WITH 0.5]"``.

    Returns ``(antecedent indices (1-based, 0 don't care, negative NOT), consequent index, weight,
    connective "and" | "or")``.
    """
    m = _RULE.match(text)
    if not m:
        raise ParameterError("rule", text,
                             "'IF <var> IS <term> [AND|OR ...] THEN <output> IS <term> [WITH w]'")
    ante = m.group("ante")
    has_and = re.search(r"\s+AND\s+", ante, re.IGNORECASE)
    has_or = re.search(r"\s+OR\s+", ante, re.IGNORECASE)
    if has_and and has_or:
        raise ParameterError("rule", text, "one connective per rule (AND or OR, not both)")
    conn = "or" if has_or else "and"
    idx = [0] * len(inputs)
    names = [v.name for v in inputs]
    for clause in re.split(r"\s+(?:AND|OR)\s+", ante, flags=re.IGNORECASE):
        c = _CLAUSE.match(clause)
        if not c:
            raise ParameterError("rule clause", clause, "'<variable> IS [NOT] <term>'")
        if c.group("var") not in names:
            raise UnknownNameError("input variable", c.group("var"), names)
        i = names.index(c.group("var"))
        k = inputs[i].term_index(c.group("term"))
        idx[i] = -k if c.group("neg") else k
    c = _CLAUSE.match(m.group("cons"))
    if not c or c.group("neg") or c.group("var") != output.name:
        raise ParameterError("rule consequent", m.group("cons"), f"'{output.name} IS <term>'")
    w = 1.0 if m.group("w") is None else float(m.group("w"))
    if not 0.0 <= w <= 1.0:
        raise ParameterError("rule weight", w, "[0, 1]")
    return tuple(idx), output.term_index(c.group("term")), w, conn


@eqx.filter_jit
def _jit_call(fis, *xs):  # compiled once per system and input shape; inlined when called under jit
    return fis._call(*xs)


class MamdaniFIS(eqx.Module):
    """A Mamdani FIS with any number of inputs and one output (equations in the module docstring).

    Parameters
    ----------
    inputs : sequence of FuzzyVariable or (name, (lo, hi), terms)
        Input variables in order.
    output : FuzzyVariable or (name, (lo, hi), terms)
        The output variable.
    rules : sequence of str or (antecedent indices, consequent index[, weight[, "and"|"or"]])
        Rule text (see :func:`parse_rule`) or 1-based index tuples as in a .fis file.
    and_method, or_method, imp_method, agg_method : str
        ``"min"``/``"prod"``, ``"max"``/``"probor"``, ``"min"``/``"prod"``, ``"max"``.
    defuzz : {"centroid", "bisector", "mom"}
    n_samples : int
        Number of output samples (default 1001).
    centroid : {"samples", "trapezoid"}
        Plain sample sums (MATLAB) or the area of the linear interpolant (scikit-fuzzy).
    default : float
        Output where no rule fires (default: the middle of the output universe).
    name : str

    See Also
    --------
    parse_rule : the rule text.
    h2loop.controllers.fuzzy_pid : a fuzzy-tuned PID built on it.

    Examples
    --------
    One input ``e`` on [-1, 1] with terms N and P crossing at 0, and two rules onto an output ``u`` on [0, 1]
    whose terms LO and HI are triangles symmetric about 0.2 and 0.8. At ``e = 1`` only HI fires, so the
    centroid is HI's centre 0.8; at ``e = 0`` both fire at one half and the aggregate is symmetric about 0.5:

    >>> import numpy as np
    >>> from h2loop.controllers.fuzzy import MamdaniFIS
    >>> fis = MamdaniFIS(
    ...     [("e", (-1.0, 1.0), [("N", "trimf", [-3.0, -1.0, 1.0]), ("P", "trimf", [-1.0, 1.0, 3.0])])],
    ...     ("u", (0.0, 1.0), [("LO", "trimf", [0.0, 0.2, 0.4]), ("HI", "trimf", [0.6, 0.8, 1.0])]),
    ...     ["IF e IS N THEN u IS LO", "IF e IS P THEN u IS HI"])
    >>> fis.firing(np.array(1.0)).tolist(), fis.firing(np.array(0.0)).tolist()
    ([0.0, 1.0], [0.5, 0.5])
    >>> np.round(fis(np.array([1.0, 0.0, -1.0])), 9).tolist()
    [0.8, 0.5, 0.2]
    """

    inputs: tuple = eqx.field(static=True)
    output: FuzzyVariable = eqx.field(static=True)
    rules: tuple = eqx.field(static=True)
    and_method: str = eqx.field(static=True)
    or_method: str = eqx.field(static=True)
    imp_method: str = eqx.field(static=True)
    agg_method: str = eqx.field(static=True)
    defuzz: str = eqx.field(static=True)
    n_samples: int = eqx.field(static=True)
    centroid: str = eqx.field(static=True)
    default: float = eqx.field(static=True)
    name: str = eqx.field(static=True)

    def __init__(self, inputs, output, rules, *, and_method="min", or_method="max", imp_method="min",
                 agg_method="max", defuzz="centroid", n_samples=1001, centroid="samples", default=None,
                 name="fis"):
        self.inputs = tuple(v if isinstance(v, FuzzyVariable) else FuzzyVariable(*v) for v in inputs)
        self.output = output if isinstance(output, FuzzyVariable) else FuzzyVariable(*output)
        if not self.inputs:
            raise ParameterError("inputs", [], "at least one input variable")
        for key, val in (("and_method", and_method), ("or_method", or_method), ("imp_method", imp_method),
                         ("agg_method", agg_method), ("defuzz", defuzz), ("centroid", centroid)):
            if val not in _METHODS[key]:
                raise ParameterError(key, val, "one of " + ", ".join(_METHODS[key]))
        if not (isinstance(n_samples, int) and n_samples >= 2):
            raise ParameterError("n_samples", n_samples, "an integer >= 2")
        parsed = []
        for r in rules:
            if isinstance(r, str):
                parsed.append(parse_rule(r, self.inputs, self.output))
                continue
            ante, cons = tuple(int(i) for i in r[0]), int(r[1])
            w = float(r[2]) if len(r) > 2 else 1.0
            conn = r[3] if len(r) > 3 else "and"
            if len(ante) != len(self.inputs) or any(abs(i) > len(v.terms)
                                                    for i, v in zip(ante, self.inputs, strict=False)):
                raise ParameterError("rule", list(r), f"{len(self.inputs)} term indices within the terms")
            if not 1 <= cons <= len(self.output.terms):
                raise ParameterError("rule consequent", cons, f"[1, {len(self.output.terms)}]")
            if conn not in ("and", "or"):
                raise ParameterError("rule connective", conn, "'and' or 'or'")
            parsed.append((ante, cons, w, conn))
        if not parsed:
            raise ParameterError("rules", [], "at least one rule")
        self.rules = tuple(parsed)
        self.and_method, self.or_method, self.imp_method = and_method, or_method, imp_method
        self.agg_method, self.defuzz, self.n_samples, self.centroid = agg_method, defuzz, n_samples, centroid
        lo, hi = self.output.lo, self.output.hi
        self.default = float(0.5 * (lo + hi) if default is None else default)
        self.name = str(name)

    # -- precomputed tables ---------------------------------------------------------------------------
    def samples(self) -> np.ndarray:
        """The output samples ``y_k`` (``k/(n-1)`` exactly on a [0, 1] universe)."""
        n = self.n_samples - 1
        k = np.arange(n + 1, dtype=float)
        lo, hi = self.output.lo, self.output.hi
        if lo == 0.0:
            return k / n * hi if hi != 1.0 else k / n
        return (n - k) / n * lo + k / n * hi

    def table(self) -> np.ndarray:
        """``(n_terms, n_samples)`` memberships of the output terms at the samples."""
        y = self.samples()
        with jax.ensure_compile_time_eval():  # a constant of the traced program, not a traced value
            return np.stack([np.asarray(membership(k, p, y)) for _, k, p in self.output.terms])

    # -- inference ------------------------------------------------------------------------------------
    def firing(self, *xs):
        """``(batch..., n_rules)`` rule strengths (weights included)."""
        mus = [v.memberships(x) for v, x in zip(self.inputs, xs, strict=True)]
        ws = []
        for ante, _, w, conn in self.rules:
            parts = []
            for mu, i in zip(mus, ante, strict=False):
                if i == 0:
                    continue
                m = mu[..., abs(i) - 1]
                parts.append(1.0 - m if i < 0 else m)
            if not parts:
                ws.append(jnp.full(mus[0].shape[:-1], w))
                continue
            acc = parts[0]
            for p_ in parts[1:]:
                if conn == "and":
                    acc = jnp.minimum(acc, p_) if self.and_method == "min" else acc * p_
                else:
                    acc = jnp.maximum(acc, p_) if self.or_method == "max" else acc + p_ - acc * p_
            ws.append(acc * w if w != 1.0 else acc)
        return jnp.stack(ws, axis=-1)

    def consequent_levels(self, *xs):
        """``(batch..., n_out_terms)``: ``W_c = max{w_r : C_r = c}`` (0 where no rule has consequent c)."""
        w = self.firing(*xs)
        levels = []
        for c in range(1, len(self.output.terms) + 1):
            # a chain of maxima over static columns: a max over w[..., index array] is a gather, which XLA
            # does not fuse (it cost 40 % of an evaluation)
            cols = [w[..., r] for r, rule in enumerate(self.rules) if rule[1] == c]
            level = cols[0] if cols else jnp.zeros(w.shape[:-1])
            for col in cols[1:]:
                level = jnp.maximum(level, col)
            levels.append(level)
        return jnp.stack(levels, axis=-1)

    def aggregate(self, *xs):
        """``(batch..., n_samples)``: the aggregated output set A_k of eq. (1)."""
        W = self.consequent_levels(*xs)[..., :, None]
        T = jnp.asarray(self.table())
        clipped = jnp.minimum(W, T) if self.imp_method == "min" else W * T
        return jnp.max(clipped, axis=-2)

    def _crisp(self, A):
        y = jnp.asarray(self.samples())
        total = jnp.sum(A, axis=-1)
        empty = total <= 0
        if self.defuzz == "centroid" and self.centroid == "samples":
            out = jnp.sum(y * A, axis=-1) / jnp.where(empty, 1.0, total)
        elif self.defuzz == "centroid":
            y1, y2, a1, a2 = y[:-1], y[1:], A[..., :-1], A[..., 1:]
            dy = y2 - y1
            area = jnp.sum(0.5 * dy * (a1 + a2), axis=-1)
            moment = jnp.sum(dy / 6.0 * (a1 * (2 * y1 + y2) + a2 * (y1 + 2 * y2)), axis=-1)
            empty = area <= 0
            out = moment / jnp.where(empty, 1.0, area)
        elif self.defuzz == "bisector":
            k = jnp.argmax(jnp.cumsum(A, axis=-1) >= 0.5 * total[..., None], axis=-1)
            out = y[k]
        else:
            top = A >= jnp.max(A, axis=-1, keepdims=True)
            out = jnp.sum(jnp.where(top, y, 0.0), axis=-1) / jnp.maximum(jnp.sum(top, axis=-1), 1)
        return jnp.where(empty, self.default, out)

    def __call__(self, *xs):
        """Crisp output for inputs given positionally (arrays broadcast against each other)."""
        if len(xs) != len(self.inputs):
            raise ParameterError("inputs", len(xs), f"{len(self.inputs)} arrays ({self.input_names})")
        if not any(isinstance(x, jax.core.Tracer) for x in xs):
            from .fuzzy_batch import CHUNK, evaluate_chunked

            if math.prod(np.broadcast_shapes(*(np.shape(x) for x in xs))) >= 4 * CHUNK:
                return evaluate_chunked(self, xs)  # large batches: in chunks, over the cores
        return _jit_call(self, *(jnp.asarray(x, dtype=float) for x in xs))

    def _call(self, *xs):
        xs = jnp.broadcast_arrays(*xs)
        plan = self.chain() if self.imp_method == "min" and self.defuzz == "centroid" and \
            self.centroid == "samples" else None
        if plan is None:
            return self._crisp(self.aggregate(*xs))
        with jax.ensure_compile_time_eval():
            table, y = self.table(), self.samples()
        total, moment = chain_sums(table, y, plan, self.consequent_levels(*xs))
        return jnp.where(total > 0, moment / jnp.where(total > 0, total, 1.0), self.default)

    def dense(self, *xs):
        """The crisp output by the dense (batch × samples) evaluation of eq. (1) (reference path)."""
        xs = jnp.broadcast_arrays(*(jnp.asarray(x, dtype=float) for x in xs))
        return self._crisp(self.aggregate(*xs))

    def chain(self):
        """The fast-centroid plan of :mod:`~h2loop.controllers.fuzzy_fast`, or None (dense evaluation)."""
        with jax.ensure_compile_time_eval():
            return chain_plan(self.table())

    @property
    def input_names(self) -> tuple[str, ...]:
        return tuple(v.name for v in self.inputs)

    def evaluate(self, **inputs):
        """Crisp output for inputs given by name, e.g. ``fis.evaluate(error=e, power=p)``."""
        unknown = set(inputs) - set(self.input_names)
        if unknown:
            raise UnknownNameError("input variable", sorted(unknown)[0], self.input_names)
        missing = [n for n in self.input_names if n not in inputs]
        if missing:
            raise ParameterError("inputs", sorted(inputs), f"values for {self.input_names}")
        return self(*(inputs[n] for n in self.input_names))

    def rule_text(self) -> list[str]:
        """The rules as text."""
        out = []
        for ante, cons, w, conn in self.rules:
            parts = [f"{v.name} IS {'NOT ' if i < 0 else ''}{v.terms[abs(i) - 1][0]}"
                     for v, i in zip(self.inputs, ante, strict=False) if i != 0]
            then = f"{self.output.name} IS {self.output.terms[cons - 1][0]}"
            s = f"IF {f' {conn.upper()} '.join(parts)} THEN {then}"
            out.append(s + ("" if w == 1.0 else f" WITH {w:g}"))
        return out

    # -- files ----------------------------------------------------------------------------------------
    @classmethod
    def from_fis(cls, path, **options) -> MamdaniFIS:
        """Read a MATLAB ``.fis`` file (options such as ``n_samples`` as keywords; default 1001 samples)."""
        from .fuzzy_fis import read_fis

        return read_fis(path, cls, **options)

    def to_fis(self, path):
        """Write a MATLAB ``.fis`` file (numbers as ``%.17g``)."""
        from .fuzzy_fis import write_fis

        return write_fis(self, path)
