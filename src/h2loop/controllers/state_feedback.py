"""Static state feedback ``u = u_ff + N r - K x`` sampled with zero-order hold.

The discrete counterpart of python-control's ``u = -K x``: measured states are read by name, the reference
(if any) by its signal name, and the output written under each input's name.
"""

from __future__ import annotations

import equinox as eqx
import jax.numpy as jnp
import numpy as np

from ..core.controller import AbstractController
from ..core.errors import ParameterError
from ..core.variable import Variable

__all__ = ["StateFeedback"]


class StateFeedback(AbstractController):
    """``u_k = N r_k - K x_k`` at every sample.

    Parameters
    ----------
    K : array_like, shape (m, n)
        Feedback gain.
    state_names : sequence of str
        The n measured states, by name, in the order of K's columns.
    output_names : sequence of str or Variable
        The m outputs (normally the plant's input names).
    sample_time : float
        Sample time [s].
    N : array_like, shape (m,) or (m, q), optional
        Reference (feed-forward) gain; with ``reference_names`` the q signals it multiplies.
    """

    params: dict
    sample_time: float = eqx.field(static=True)
    outputs: tuple = eqx.field(static=True)
    state_names: tuple = eqx.field(static=True)
    reference_names: tuple = eqx.field(static=True)

    def __init__(self, K, state_names, output_names, sample_time, N=None, reference_names=()):
        K = np.atleast_2d(np.asarray(K, dtype=float))
        if K.shape != (len(output_names), len(state_names)):
            raise ParameterError("K", K.tolist(), f"shape ({len(output_names)}, {len(state_names)})")
        q = len(reference_names)
        N = np.zeros((K.shape[0], q)) if N is None else np.asarray(N, dtype=float).reshape(K.shape[0], q)
        self.params = {"K": jnp.asarray(K), "N": jnp.asarray(N)}
        self.sample_time = float(sample_time)
        self.outputs = tuple(v if isinstance(v, Variable) else Variable(v) for v in output_names)
        self.state_names = tuple(state_names)
        self.reference_names = tuple(reference_names)

    def init(self, p):
        return ()

    def step(self, t, y, r, state, p):
        x = jnp.stack([y[n] for n in self.state_names])
        ref = jnp.stack([r[n] for n in self.reference_names]) if self.reference_names else jnp.zeros((0,))
        u = p["N"] @ ref - p["K"] @ x
        return {v.name: u[i] for i, v in enumerate(self.outputs)}, state
