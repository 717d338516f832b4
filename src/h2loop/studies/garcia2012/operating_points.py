"""Section 6 of García et al. (2012): structure 1 from other operating points (Figs. 5-6).

OP1-OP4 raise one input by 10 % above nominal; structure 1 with Table 3's gains starts from each one's steady
state (references and the controller bias follow it) and runs its set-point test (+10 %/+10 %).
"""

from __future__ import annotations

from ...systems import reformer as ref
from .cases import loop_case
from .cases import refs as scenario_refs
from .model import INPUT_NAMES, Context
from .setpoint import SetpointTest, measure

__all__ = ["OPS", "u_op", "case", "measure_op"]

OPS = {
    "OP1 (F_E +10 %)": "F_E",
    "OP2 (F_W +10 %)": "F_W",
    "OP3 (T_in +10 %)": "T_in",
    "OP4 (T_F2 +10 %)": "T_F2",
}
"""The operating points: label → the input raised by 10 %."""


def u_op(ctx: Context, label: str):
    """The inputs of operating point ``label``."""
    u = ctx.u0.copy()
    u[INPUT_NAMES.index(OPS[label])] *= 1.10
    return u


def case(ctx: Context, label: str, sc: dict):
    """Structure 1 with Table 3's gains from operating point ``label`` (set-point scenario ``sc``)."""
    return loop_case(ctx, f"op {label}", 1, ref.gains(ctx.params, 1), sc["duration"], scenario_refs(sc),
                     u_op=u_op(ctx, label), section=f"section 6: structure 1 from {label}")


def measure_op(ctx: Context, tr, label: str, sc: dict) -> SetpointTest:
    """The set-point test of the run from operating point ``label``."""
    u = u_op(ctx, label)
    return measure(ctx, tr, 1, sc, ref.gains(ctx.params, 1), y0=ctx.steady(u)[0], u_nom=u)
