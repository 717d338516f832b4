"""Composite plants: components connected by name, ``connect(components, connections) -> plant``.

As python-control's ``interconnect`` and Modelica's ``connect``: every component is a plant; a connection
``("src.port", "dst.input")`` feeds the state or output ``port`` of component ``src`` into input ``input`` of
component ``dst``. The composite is an ordinary plant:

- states ``comp.state`` (component order, each component's states in its own order), inputs the unconnected
  component inputs ``comp.input``, outputs every component output ``comp.output``; ``names`` gives any of them
  a public name instead (a column label of the trajectory, the name a controller measures);
- ``params = {comp: comp.params}``; ``f`` evaluates each component's ``f`` on its slice of the state;
- outputs that depend on inputs (direct feedthrough) are evaluated in dependency order: a component may declare
  :meth:`~h2loop.core.plant.AbstractPlant.feedthrough` (which inputs each output reads), by default every output
  reads every input. A cycle of such outputs is an algebraic loop and an error at connect time, naming it
  (break it with a state, e.g. a filter or a capacitance, or declare a finer feedthrough);
- ``constrain`` applies each component's projection to its slice;
- ``block_structure`` concatenates the components' block structures (a component without one is one dense
  block; consecutive such components are merged), when every connection runs downstream from a component's last
  block (a reactor's outlet) to a later component; otherwise the composite has none.

Units are checked at connect time: a port and the input it feeds must carry the same unit.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import equinox as eqx
import jax.numpy as jnp

from .errors import H2loopError, UnknownNameError
from .plant import AbstractPlant

__all__ = ["Composite", "connect", "ConnectionError_"]


class ConnectionError_(H2loopError):
    """A connection that cannot be made (unknown port, unit mismatch, input fed twice, algebraic loop)."""


def _split(ref: str, kind: str, components):
    if not isinstance(ref, str) or "." not in ref:
        raise ConnectionError_(f"{kind} {ref!r}: expected 'component.port', e.g. 'stack.voltage'")
    comp, port = ref.split(".", 1)
    if comp not in components:
        raise UnknownNameError(f"component (in {kind} {ref!r})", comp, components)
    return comp, port


def _port(plant, port: str, ref: str, want_input: bool):
    """``(kind, index, Variable)`` of ``port`` on ``plant``: kind 'state' | 'output' | 'input'."""
    groups = (("input", plant.inputs),) if want_input else (("state", plant.states), ("output", plant.outputs))
    for kind, vs in groups:
        for i, v in enumerate(vs):
            if port in (v.name, v.label):
                return kind, i, v
    known = [v.name for _, vs in groups for v in vs]
    what = "input" if want_input else "state or output"
    raise UnknownNameError(f"{what} of {type(plant).__name__} (in {ref!r})", port, known)


class Composite(AbstractPlant):
    """A plant made of connected components (module docstring). Build it with :func:`connect`."""

    params: dict
    components: dict
    states: tuple = eqx.field(static=True)
    inputs: tuple = eqx.field(static=True)
    outputs: tuple = eqx.field(static=True)
    names: tuple = eqx.field(static=True)
    _wiring: tuple = eqx.field(static=True)
    _offsets: tuple = eqx.field(static=True)
    _order: tuple = eqx.field(static=True)
    _logged: tuple = eqx.field(static=True)
    _index: dict = eqx.field(static=True)
    _names: tuple = eqx.field(static=True)
    _fed: frozenset = eqx.field(static=True)
    _labels: dict = eqx.field(static=True)

    def __init__(self, components, wiring, offsets, order, states, inputs, outputs, names, logged):
        self.components = dict(components)
        self.params = {name: c.params for name, c in self.components.items()}
        self._wiring, self._offsets, self._order = wiring, offsets, order
        self.states, self.inputs, self.outputs, self.names = states, inputs, outputs, names
        self._logged = logged
        self._names = tuple(components)  # JAX flattens dicts in key order: keep the component order apart
        self._fed = frozenset((a, b) for row in wiring for kind, a, b in row if kind == "output")
        public = dict(names)
        self._labels = {(c, k): f"{public.get(f'{c}.{v.name}', f'{c}.{v.name}')} [{v.unit}]"
                        for c in self._names for k, v in enumerate(self.components[c].outputs)}
        self._index = {name: i for i, name in enumerate(self._names)}

    # -- evaluation ------------------------------------------------------------------------------------
    def _slices(self, x):
        return {name: x[a:b] for name, (a, b) in zip(self._names, self._offsets, strict=True)}

    def _closure(self, targets):
        """The output nodes ``targets`` and every output node they read through feedthrough inputs."""
        deps = {(c, k): d for c, k, d in self._order}
        need, todo = set(), list(targets)
        while todo:
            node = todo.pop()
            if node in need:
                continue
            need.add(node)
            for i in deps[node]:
                kind, a, b = self._wiring[self._index[node[0]]][i]
                if kind == "output":
                    todo.append((a, b))
        return need

    def _resolve(self, t, x, u, p, xp=jnp, targets=None):
        """Every component's state slice and full input vector, and the outputs ``targets`` (default: every
        output) with what they read; only what is needed is traced."""
        comps, wiring, index = self.components, self._wiring, self._index  # (module attribute access is slow)
        xs = {name: x[a:b] for name, (a, b) in zip(self._names, self._offsets, strict=True)}
        outs: dict = {}
        memo: dict = {}

        def inputs_of(c):
            vals = []
            for kind, a, b in wiring[index[c]]:
                if kind == "ext":
                    vals.append(u[a])
                elif kind == "state":
                    vals.append(xs[a][b])
                else:
                    vals.append(outs.get((a, b)))
            return vals

        def pack(c, vals):
            # a component that reads its inputs one by one gets them as a tuple: each element keeps its own
            # dependencies (a held signal stays a loop invariant for sim/hoist.py instead of joining a vector)
            return tuple(vals) if comps[c].elementwise_inputs else _stack(vals, xp)

        need = None if targets is None else self._closure(targets)
        zero = xp.zeros(xp.shape(t)) if xp is not jnp else 0.0  # an input the output being computed does not read
        for c, k, _deps in self._order:  # outputs in dependency order: their inputs are ready
            if need is not None and (c, k) not in need:
                continue
            vals = inputs_of(c)
            key = (c, tuple(v is not None for v in vals))
            if key not in memo:
                comp = comps[c]
                filled = [zero if v is None else v for v in vals]
                memo[key] = type(comp).evaluate_outputs(comp, t, xs[c], pack(c, filled), p[c], xp)
            outs[(c, k)] = memo[key][k]
        us = {c: pack(c, inputs_of(c)) for c in self._names} if targets is None or self._fed <= need else None
        return xs, us, outs

    def f(self, t, x, u, p):
        """The components' derivatives, concatenated in state order."""
        xs, us, _ = self._resolve(t, x, u, p, targets=self._fed)
        comps = self.components
        parts = [type(comps[c]).f(comps[c], t, xs[c], us[c], p[c]) for c in self._names]
        return jnp.concatenate([jnp.reshape(d, (-1,)) for d in parts]) if parts else jnp.zeros((0,))

    def g(self, t, x, u, p):
        """The logged outputs (every component output unless :func:`connect` chose fewer)."""
        _, _, outs = self._resolve(t, x, u, p, targets=self._logged)
        vals = [outs[key] for key in self._logged]
        return jnp.stack(vals) if vals else jnp.zeros((0,), dtype=x.dtype)

    def component_outputs(self, t, x, u, p, xp=jnp) -> dict:
        """Every output of every component as ``{(component, output index): value}`` (``xp`` = ``numpy`` on
        logged samples)."""
        _, _, outs = self._resolve(t, x, u, p, xp)
        return outs

    def named_outputs(self, t, x, u, p, xp=jnp) -> dict:
        """Every output of every component as ``{label: value}`` (public names, e.g. ``"stack power [W]"``)."""
        outs = self.component_outputs(t, x, u, p, xp)
        labels = self._labels
        return {labels[key]: v for key, v in outs.items()}

    def public(self, comp: str, kind: str, index: int) -> str:
        """The public name of port ``index`` of kind 'state' | 'input' | 'output' of component ``comp``."""
        plant = self.components[comp]
        v = {"state": plant.states, "input": plant.inputs, "output": plant.outputs}[kind][index]
        return dict(self.names).get(f"{comp}.{v.name}", f"{comp}.{v.name}")

    @property
    def costly_initial_state(self) -> bool:
        """Whether a component's initial state is costly (:attr:`AbstractPlant.costly_initial_state`)."""
        return any(c.costly_initial_state for c in self.components.values())

    def initial_state(self, p):
        parts = [jnp.reshape(jnp.asarray(c.initial_state(p[n]), dtype=float), (-1,))
                 for n, c in ((n, self.components[n]) for n in self._names)]
        return jnp.concatenate(parts) if parts else jnp.zeros((0,))

    def constrain(self, x, p):
        xs = self._slices(x)
        parts = [self.components[c].constrain(xs[c], p[c]) for c in self._names]
        return jnp.concatenate(parts) if parts else x

    def block_structure(self):
        """Concatenated block structures (module docstring), or ``None`` when the wiring does not allow it."""
        from .composite_blocks import composite_blocks

        return composite_blocks(self)


def _stack(vals, xp):
    if not vals:
        return xp.zeros((0,))
    return xp.stack([xp.asarray(v, dtype=float) for v in vals])


def connect(components: Mapping[str, AbstractPlant], connections: Sequence[tuple[str, str]], *,
            names: Mapping[str, str] | None = None, logged: Sequence[str] | None = None) -> Composite:
    """Join plants into one by named connections ``("src.port", "dst.input")``.

    Parameters
    ----------
    components : mapping of str to AbstractPlant
        Component name → plant; the order is the state order of the composite.
    connections : sequence of (str, str)
        ``("src.port", "dst.input")``: state or output ``port`` of ``src`` feeds input ``input`` of ``dst``.
    names : mapping of str to str, optional
        Public names of ports, ``{"bike.speed": "speed"}``: the composite's state, input or output is then
        called ``speed`` (its label ``speed [m/s]``) instead of ``bike.speed``.
    logged : sequence of str, optional
        The outputs (public names) the composite's ``g`` returns, i.e. that the engine logs every tick and
        controllers can measure; default every component output. The others stay available through
        :meth:`Composite.component_outputs`.

    Returns
    -------
    Composite

    Raises
    ------
    H2loopError
        An unknown component or port (with the close match), a unit mismatch (both ports, both units), an input
        fed twice, or an algebraic loop.

    Examples
    --------
    >>> from h2loop.models import LinearPlant
    >>> a = LinearPlant([[-1.0]], [[1.0]], states=[("x", "-")], inputs=[("u", "-")])
    >>> b = LinearPlant([[-2.0]], [[2.0]], states=[("z", "-")], inputs=[("w", "-")])
    >>> ab = connect({"a": a, "b": b}, [("a.x", "b.w")])
    >>> [v.name for v in ab.states], [v.name for v in ab.inputs]
    (['a.x', 'b.z'], ['a.u'])
    """
    from .composite_wiring import wire

    return wire(Composite, components, connections, names or {}, logged)

