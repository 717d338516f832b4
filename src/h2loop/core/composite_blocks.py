"""The block structure of a composite plant from its components' (for the block Rosenbrock solver).

Each component contributes its own ``block_structure()`` (block-structured, e.g. a reactor's node blocks) or
one dense block of its states; consecutive dense components are merged into one block. A block-structured
component's states and outputs, as read by later components, are taken to depend on its last block (its outlet
— true of a tubular reactor, whose outputs are outlet flows). Every block may then read itself, the block
before it and one earlier block (``far``); a wiring that needs more, or that feeds a block-structured
component from another component, or runs upstream, gives no structure (``None``: the solver uses one dense
block).
"""

from __future__ import annotations


def composite_blocks(comp):
    names = list(comp._names)
    sizes, far, block_of, last_block = [], [], {}, {}
    structured = {}
    for c in names:
        plant = comp.components[c]
        bs = plant.block_structure()
        n = len(plant.states)
        if bs is not None:
            s, f = bs
            base = len(sizes)
            sizes += list(s)
            far += [x + base if x >= 0 else -1 for x in f]
            structured[c] = True
            block_of[c] = base
            last_block[c] = len(sizes) - 1
        elif n == 0 and sizes and not structured.get(names[names.index(c) - 1], True):
            block_of[c] = last_block[c] = len(sizes) - 1  # a stateless component joins the dense block before
        elif sizes and not structured.get(names[names.index(c) - 1], True):
            sizes[-1] += n
            block_of[c] = last_block[c] = len(sizes) - 1
        else:
            sizes.append(n)
            far.append(-1)
            block_of[c] = last_block[c] = len(sizes) - 1
        structured.setdefault(c, False)
    if any(s == 0 for s in sizes) or not sizes:
        return None
    reads = {b: set() for b in range(len(sizes))}
    index = {c: i for i, c in enumerate(names)}
    for c in names:
        for kind, a, _ in comp._wiring[index[c]]:
            if kind == "ext":
                continue
            if index[a] >= index[c] and block_of[a] != block_of[c]:
                return None  # upstream feedback
            if structured[c] and a != c:
                return None
            reads[block_of[c]].add(last_block[a])
    for b, src in reads.items():
        src = src - {b, b - 1}
        if far[b] >= 0:
            src -= {far[b]}
        if len(src) > 1 or (src and far[b] >= 0):
            return None
        if src:
            (f,) = src
            if not f < b - 1:
                return None
            far[b] = f
    return tuple(sizes), tuple(far)
