"""Checks of what ``simulate`` and ``batch`` are given, before anything is traced.

Parameter pytrees must have the structure of the defaults (``plant.params``, each controller's ``params``):
the first key that is unknown or missing is named with the valid ones, and a leaf that is not a number is
named with its value. Every signal of the scenario must drive a plant input or be read by a controller (it is then
logged as a column too); a signal that would silently do nothing is refused, naming the valid signals. What the
controllers read is found by tracing their ``step`` once on abstract values (``jax.eval_shape``) with a bus that
records every name looked up.
"""

from __future__ import annotations

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np

from ..core.errors import H2loopError, UnknownNameError

__all__ = ["check_params", "check_signals"]


def _name(path) -> str:
    parts = []
    for k in path:
        if isinstance(k, jax.tree_util.DictKey):
            parts.append(str(k.key))
        elif isinstance(k, jax.tree_util.SequenceKey):
            parts.append(f"[{k.idx}]")
        elif isinstance(k, jax.tree_util.GetAttrKey):
            parts.append(k.name)
        else:
            parts.append(str(k))
    return ".".join(parts).replace(".[", "[") or "(the whole tree)"


def check_params(given, default, what: str):
    """Raise an h2loop error when pytree ``given`` differs from ``default`` in its keys or holds a non-number."""
    g_leaves, g_def = jax.tree_util.tree_flatten_with_path(given)
    d_leaves, d_def = jax.tree_util.tree_flatten_with_path(default)
    g_names = [_name(p) for p, _ in g_leaves]
    d_names = [_name(p) for p, _ in d_leaves]
    known = set(d_names)
    if isinstance(default, dict) and not isinstance(given, dict):
        raise H2loopError(f"{what} = {_short(given)} is not a dict: valid is a dict with the keys of the "
                          "default: " + ", ".join(d_names))
    for n in g_names:
        if n not in known:
            inside = next((k for k in d_names if n.startswith((f"{k}[", f"{k}."))), None)
            if inside is not None:  # a list or table where the default holds one number
                d = d_leaves[d_names.index(inside)][1]
                want = "one number" if np.ndim(d) == 0 else f"an array of shape {np.shape(d)} (numpy.asarray)"
                raise H2loopError(f"{what}[{inside!r}] = {_short(_leaf(given, inside, g_leaves, g_names))} is "
                                  f"not a number: valid is {want}, as in the default (several designs: batch "
                                  "with stack())")
            raise UnknownNameError(f"key in {what}", n, d_names)
    have = set(g_names)
    for n in d_names:
        if n not in have:
            raise H2loopError(f"{what} lacks the key {n!r}; it needs every key of the default: "
                              + ", ".join(d_names))
    if g_def != d_def:
        raise H2loopError(f"{what} has the keys of the default but another structure: {g_def} (expected "
                          f"{d_def})")
    for n, (_, leaf), (_, d_leaf) in zip(g_names, g_leaves, d_leaves, strict=True):
        kinds = "biuf" if np.asarray(d_leaf).dtype.kind == "b" else "iuf"  # True is a number only for a flag
        try:
            ok = (leaf.dtype if isinstance(leaf, jax.Array) else np.asarray(leaf).dtype).kind in kinds
        except (TypeError, ValueError):
            ok = False
        if not ok:
            raise H2loopError(f"{what}[{n!r}] = {leaf!r} is not a number (valid: a number or an array of "
                              "numbers)")


def _short(value) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _leaf(given, key, g_leaves, g_names):
    """The value under ``key`` of ``given`` (a dict), else the first leaf below it."""
    if isinstance(given, dict) and key in given:
        return given[key]
    return next(leaf for n, (_, leaf) in zip(g_names, g_leaves, strict=True) if n.startswith(key))


def check_signals(plan, scenario, plant, controllers):
    """Every scenario signal drives a plant input or is read by a controller; else an error naming it.

    A signal that a state or output of the plant shadows (its label), or that a controller writes while no
    controller reads it, is refused as ignored; any other signal nothing reads (a typo, a leftover) is refused
    with the valid names.
    """
    used = set(plan.input_names) | set(plan.extra_keys)
    writers = {v.name: type(c).__name__ for c in reversed(controllers) for v in c.outputs}
    for name in scenario.signals:
        if name not in used and name not in writers:
            raise H2loopError(
                f"signal {name!r} of the scenario would be ignored: a state or output of the plant has its "
                "label; valid signals are the plant inputs (" + ", ".join(plan.input_names) + ") and the "
                "signals the controllers read")
    driven = set(plan.input_names) - set(writers)
    if all(name in driven for name in scenario.signals):
        return
    read = _signals_read_cached(plant, controllers, scenario)
    for name in scenario.signals:
        if name in driven or name in read:
            continue
        if name in writers:
            raise H2loopError(f"signal {name!r} of the scenario would be ignored: controller {writers[name]} "
                              "writes that name and none reads it (remove the signal, or the controller)")
        raise UnknownNameError("signal of the scenario (no plant input has that name and no controller reads it)",
                               name, driven | read, listing=True)


_READS: dict = {}
"""What :func:`signals_read` found, by the structure it depends on (:func:`_structure`); tracing the
controllers costs several times a small run's own time (a PI: 6 ms against 1.5 ms), a lookup nothing."""
_READS_MAX = 256


def _signals_read_cached(plant, controllers, scenario) -> frozenset:
    key = _structure(plant, controllers, scenario)
    if key is None:
        return frozenset(signals_read(plant, controllers, scenario))
    found = _READS.get(key)
    if found is None:
        if len(_READS) >= _READS_MAX:
            _READS.clear()
        found = _READS[key] = frozenset(signals_read(plant, controllers, scenario))
    return found


def _structure(plant, controllers, scenario):
    """What the names a controller reads can depend on: its type and every field that is not an array (names,
    sample times, options), the plant's measurement names and the scenario's signal names; ``None`` when a
    field cannot be hashed (then nothing is cached)."""
    static = eqx.filter(tuple(controllers), lambda leaf: not eqx.is_array(leaf))
    leaves, treedef = jax.tree_util.tree_flatten(static)
    key = (treedef, tuple(leaves), tuple(v.name for v in (*plant.states, *plant.outputs)),
           tuple(scenario.signals))
    try:
        hash(key)
    except TypeError:
        return None
    return key


class _RecordingBus(dict):
    """The bus ``r`` of a controller step that records every name looked up (``r[k]``, ``k in r``, ``r.get``)."""

    def __init__(self, *args):
        super().__init__(*args)
        self.looked_up: set = set()

    def __getitem__(self, key):
        self.looked_up.add(key)
        return super().__getitem__(key)

    def __contains__(self, key):
        self.looked_up.add(key)
        return super().__contains__(key)

    def get(self, key, default=None):
        self.looked_up.add(key)
        return super().get(key, default)


def signals_read(plant, controllers, scenario) -> set:
    """The names the ``controllers`` look up on their bus in one step (the scenario's signals and controller
    outputs they read, and optional signals they would), traced abstractly: nothing is computed.

    The step is traced with the defaults' parameters and the plant's measurements as scalars, as in the loop
    (:mod:`h2loop.sim.engine`); a controller that reads a name nobody provides fails here, naming it.
    """
    y = {v.name: jnp.zeros(()) for v in (*plant.states, *plant.outputs)}
    bus = _RecordingBus({name: jnp.zeros(()) for name in scenario.signals})

    def probe():
        t = jnp.zeros(())
        for c in controllers:
            u, _ = c.step(t, y, bus, c.init(c.params), c.params)
            bus.update({v.name: jnp.asarray(u[v.name], dtype=float) for v in c.outputs})
        return ()

    jax.eval_shape(probe)
    return bus.looked_up
