"""State layouts of the reformer (spec §7): which variables each node carries, node-major.

Each stage holds an array ``X_s`` of shape (N, 8): the seven flows in the global order (EtOH, AcH, H2O, H2,
CO, CO2, CH4) then T. Layout ``"360"`` stores all eight per node (15 × 8 × 3 = 360 states at N = 15); layout
``"285"`` drops what is identically zero or passive in a stage: S1 keeps EtOH, AcH, H2O, H2, T (CO, CO2, CH4
≡ 0); S2 keeps all eight; S3 keeps H2O, H2, CO, CO2, CH4, T, with EtOH and AcH passed at their S2-exit values
to every S3 node and to the outlet ((5 + 8 + 6) × 15 = 285). Stage s, node k (1-based) starts at offset
``Σ_{s'<s} N n_{s'} + (k − 1) n_s``.
"""

from __future__ import annotations

import jax.numpy as jnp
import numpy as np

__all__ = ["LAYOUTS", "tracked", "pack", "unpack", "outlet", "block_structure", "state_names"]

LAYOUTS = ("285", "360")

_TRACKED = {
    "285": ((0, 1, 2, 3, 7), tuple(range(8)), (2, 3, 4, 5, 6, 7)),
    "360": (tuple(range(8)),) * 3,
}
_VARS = ("F_EtOH", "F_AcH", "F_H2O", "F_H2", "F_CO", "F_CO2", "F_CH4", "T")


def tracked(layout: str) -> tuple[tuple[int, ...], ...]:
    """Per stage, the indices (into the 8 node variables) stored in the state vector."""
    return _TRACKED[layout]


def _runs(idx) -> list[tuple[int, int]]:
    """``idx`` (increasing) as runs of consecutive indices ``[(start, stop), ...]``."""
    runs: list[list[int]] = []
    for i in idx:
        if runs and runs[-1][1] == i:
            runs[-1][1] = i + 1
        else:
            runs.append([i, i + 1])
    return [(a, b) for a, b in runs]


def pack(X, layout: str):
    """State vector from the three stage arrays ``X`` (shape (3, N, 8)).

    Static slices and one concatenation (no gather): the right-hand side packs its derivatives on every call.
    """
    parts = []
    for s, idx in enumerate(tracked(layout)):
        cols = [X[s][:, a:b] for a, b in _runs(idx)]
        parts.append((cols[0] if len(cols) == 1 else jnp.concatenate(cols, axis=1)).reshape(-1))
    return jnp.concatenate(parts)


def unpack(x, layout: str, N: int):
    """The three full stage arrays (shape (3, N, 8)) from a state vector (passthrough filled in, spec §7).

    Static slices, zero columns and the passthrough joined by concatenation (no scatter, no gather).
    """
    out, off = [], 0
    for s, idx in enumerate(tracked(layout)):
        n = len(idx)
        part = x[off : off + N * n].reshape(N, n)
        off += N * n
        if n == 8:
            out.append(part)
            continue
        stored = _runs(idx)
        runs = sorted([(a, b, True) for a, b in stored]
                      + [(a, b, False) for a, b in _runs([i for i in range(8) if i not in idx])])
        blocks = []
        for a, b, kept in runs:
            j = idx.index(a) if kept else 0
            blocks.append(part[:, j : j + b - a] if kept else _untracked(out, s, a, b, N, x.dtype))
        out.append(jnp.concatenate(blocks, axis=1))
    return jnp.stack(out)


def outlet_index(layout: str, N: int) -> tuple[int, ...]:
    """Indices into the state vector of the outlet node's eight variables (S3 node N; in layout 285 EtOH and AcH
    at their S2-exit values, the passthrough)."""
    off = offsets(layout, N)
    tr = tracked(layout)
    s3, s2 = off[3 * N - 1], off[2 * N - 1]
    return tuple(int(s3 + tr[2].index(i)) if i in tr[2] else int(s2 + tr[1].index(i)) for i in range(8))


def outlet(x, layout: str, N: int):
    """The outlet node's eight variables (the last row of :func:`unpack`'s S3 array) by static slices of ``x``,
    without unpacking the other nodes (the plant's outputs are read at every tick)."""
    runs = _runs(outlet_index(layout, N))
    parts = [x[a:b] for a, b in runs]
    return parts[0] if len(parts) == 1 else jnp.concatenate(parts)


def _untracked(done, s, a, b, N, dtype):
    """Columns ``a:b`` of stage ``s`` that the layout does not store: zero, or in S3 EtOH and AcH (columns 0, 1)
    at their S2-exit values (the passthrough)."""
    if s == 2 and (a, b) == (0, 2):
        return jnp.broadcast_to(done[1][-1, 0:2], (N, 2))
    return jnp.zeros((N, b - a), dtype=dtype)


def block_structure(layout: str, N: int):
    """Node blocks of the Jacobian: ``(sizes, far)``.

    Block b (a node) depends on itself, on block b − 1 and on block ``far[b]`` (−1: none). In layout 285
    every S3 node but the first also depends on the last S2 node (the EtOH/AcH passthrough).
    """
    tr = tracked(layout)
    sizes = tuple(len(idx) for idx in tr for _ in range(N))
    far = [-1] * (3 * N)
    if layout == "285":
        for k in range(1, N):
            far[2 * N + k] = 2 * N - 1
    return sizes, tuple(far)


def state_names(layout: str, N: int):
    """``(name, unit)`` of every state, e.g. ``("F_H2 S2 node 3", "mol/s")``."""
    out = []
    for s, idx in enumerate(tracked(layout)):
        for k in range(N):
            for i in idx:
                out.append((f"{_VARS[i]} S{s + 1} node {k + 1}", "K" if i == 7 else "mol/s"))
    return tuple(out)


def offsets(layout: str, N: int) -> np.ndarray:
    """Start index of every node block in the state vector."""
    sizes, _ = block_structure(layout, N)
    return np.concatenate([[0], np.cumsum(sizes)[:-1]]).astype(int)
