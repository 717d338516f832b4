"""The checks and the static wiring behind :func:`h2loop.core.composite.connect`.

For every component input: where its value comes from (``("ext", i, None)`` an input of the composite,
``("state", comp, i)``, ``("output", comp, i)``). The outputs are put in an order in which every output's
feedthrough inputs are computed before it (Kahn's algorithm); what is left over is an algebraic loop.
"""

from __future__ import annotations

from .errors import UnknownNameError
from .variable import Variable


def _units_equal(a: str, b: str) -> bool:
    return a.replace(" ", "") == b.replace(" ", "")


def wire(cls, components, connections, names, logged):
    from .composite import ConnectionError_, _port, _split

    components = dict(components)
    if not components:
        raise ConnectionError_("connect() needs at least one component")
    for n in components:
        if not isinstance(n, str) or not n or "." in n:
            raise ConnectionError_(f"component name {n!r}: a non-empty name without dots")
    fed: dict = {}
    for conn in connections:
        if not (isinstance(conn, tuple | list) and len(conn) == 2):
            raise ConnectionError_(f"connection {conn!r}: expected ('src.port', 'dst.input')")
        src, dst = conn
        sc, sp = _split(src, "source", components)
        dc, dp = _split(dst, "destination", components)
        skind, si, sv = _port(components[sc], sp, src, want_input=False)
        _, di, dv = _port(components[dc], dp, dst, want_input=True)
        if not _units_equal(sv.unit, dv.unit):
            raise ConnectionError_(f"unit mismatch: {sc}.{sv.name} is in [{sv.unit}] but {dc}.{dv.name} expects "
                                   f"[{dv.unit}]")
        if (dc, di) in fed:
            raise ConnectionError_(f"input {dc}.{dv.name} is connected twice (from {fed[(dc, di)][0]} and {src})")
        fed[(dc, di)] = (src, skind, sc, si)

    def public(comp, v):
        return names.get(f"{comp}.{v.name}", f"{comp}.{v.name}")

    known_ports = {f"{c}.{v.name}" for c, p in components.items() for v in (*p.states, *p.inputs, *p.outputs)}
    for key in names:
        if key not in known_ports:
            raise UnknownNameError("port (in names)", key, known_ports)

    states, inputs, offsets, wiring = [], [], [], []
    n = 0
    for c, plant in components.items():
        states += [Variable(public(c, v), v.unit, v.description) for v in plant.states]
        offsets.append((n, n + len(plant.states)))
        n += len(plant.states)
    for c, plant in components.items():
        row = []
        for i, v in enumerate(plant.inputs):
            if (c, i) in fed:
                _, kind, sc, si = fed[(c, i)]
                row.append((kind, sc, si))
            else:
                row.append(("ext", len(inputs), None))
                inputs.append(Variable(public(c, v), v.unit, v.description))
        wiring.append(tuple(row))
    order = _order(components, wiring)
    outputs_all = [(c, k, Variable(public(c, v), v.unit, v.description))
                   for c, plant in components.items() for k, v in enumerate(plant.outputs)]
    chosen = outputs_all if logged is None else _choose(outputs_all, logged)
    _unique(states + inputs + [v for *_, v in outputs_all])
    return cls(components, tuple(wiring), tuple(offsets), order, tuple(states), tuple(inputs),
               tuple(v for *_, v in chosen), tuple(sorted(names.items())), tuple((c, k) for c, k, _ in chosen))


def _choose(outputs_all, logged):
    by_name = {}
    for c, k, v in outputs_all:
        by_name.setdefault(v.name, (c, k, v))
        by_name.setdefault(v.label, (c, k, v))
    out = []
    for name in logged:
        if name not in by_name:
            raise UnknownNameError("output (in logged)", name, [v.name for *_, v in outputs_all])
        out.append(by_name[name])
    return out


def _unique(vs):
    from .composite import ConnectionError_

    labels = [v.label for v in vs]
    dup = sorted({x for x in labels if labels.count(x) > 1})
    if dup:
        raise ConnectionError_(f"duplicate port labels {dup}: give them distinct public names")


def _order(components, wiring):
    """Outputs ``(comp, k, deps)`` in an evaluation order; raise on an algebraic loop."""
    from .composite import ConnectionError_

    index = {c: i for i, c in enumerate(components)}
    deps = {}
    for c, plant in components.items():
        ft = plant.feedthrough()
        in_names = [v.name for v in plant.inputs]
        for k, v in enumerate(plant.outputs):
            reads = range(len(in_names)) if ft is None else [in_names.index(i) for i in ft.get(v.name, ())]
            need = set()
            for i in reads:
                kind, a, b = wiring[index[c]][i]
                if kind == "output":
                    need.add((a, b))
            deps[(c, k)] = (tuple(sorted(reads)), need)
    done, order = set(), []
    pending = list(deps)
    while pending:
        ready = [node for node in pending if deps[node][1] <= done]
        if not ready:
            loop = [f"{c}.{components[c].outputs[k].name}" for c, k in pending]
            raise ConnectionError_("algebraic loop: outputs " + " → ".join(loop) + " depend on each other "
                                   "through inputs; break the loop with a state (a filter or capacitance) or "
                                   "declare finer feedthrough() on the components")
        for node in ready:
            order.append((node[0], node[1], deps[node][0]))
            done.add(node)
        pending = [node for node in pending if node not in done]
    return tuple(order)
