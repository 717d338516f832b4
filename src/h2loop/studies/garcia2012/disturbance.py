"""Section 5 of García et al. (2012): rejection of 2 % steps of the non-manipulated inputs.

Each structure, with h2loop's SIMC gains on its set-point scenario's horizon, sees its four non-manipulated
inputs stepped by +2 % one after the other (at 10, 30, 50 and 70 % of the run); each response is measured from
the moment its step is applied to the next step.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ...systems import reformer as ref
from .cases import loop_case
from .model import NON_MANIPULATED, OUTPUT_NAMES, Context

__all__ = ["Response", "times", "case", "measure"]


@dataclasses.dataclass(frozen=True)
class Response:
    """Deviations of the outputs from their references after one step [%]: the peak and the value just
    before the next step (the end of the run for the last), counted from the deviation when it is applied."""

    peak_h2: float
    peak_co: float
    end_h2: float
    end_co: float


def times(duration: float) -> list[float]:
    """When the four steps are applied [s]."""
    return [duration * (0.1 + 0.2 * k) for k in range(4)]


def case(ctx: Context, structure: int, gains, duration: float):
    """The disturbance test of ``structure`` with ``gains`` over ``duration``."""
    dist = {n: (tk, 1.0, 1.02) for n, tk in zip(NON_MANIPULATED[structure], times(duration), strict=True)}
    return loop_case(ctx, f"disturbance S{structure}", structure, gains, duration, dist=dist,
                     section=f"section 5: structure {structure}")


def measure(tr, structure: int, duration: float) -> dict[str, Response]:
    """The :class:`Response` to each step of the disturbance test ``tr``, by input."""
    out = {}
    t, ts = tr.t, times(duration)
    for k, (name, t0) in enumerate(zip(NON_MANIPULATED[structure], ts, strict=True)):
        t1 = ts[k + 1] if k + 1 < len(ts) else duration
        m = (t >= t0 - 1e-9) & (t < t1 - 1e-9)
        # deviation from the references, counted from its value when this step is applied (the previous
        # step may not have been rejected fully yet)
        dev = [np.asarray(tr[f"{o} [mol/s]"])[m] / np.asarray(tr[ref.column(r)])[m] - 1
               for o, r in zip(OUTPUT_NAMES, ref.REFERENCES, strict=True)]
        dev = [d - d[0] for d in dev]
        peak = [float(100 * d[np.argmax(np.abs(d))]) for d in dev]
        out[name] = Response(peak[0], peak[1], float(100 * dev[0][-1]), float(100 * dev[1][-1]))
    return out
