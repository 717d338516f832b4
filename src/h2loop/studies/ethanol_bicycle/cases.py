"""The runs of the ethanol-chain study (docs/studies/ethanol_bicycle.md), in order:

- the chain on the 1 h staircase and on the flat (full runs only), under its tick scheme (solver ``"cosim"``);
- the pure-hydrogen bicycle (parameter set ``hung2020`` with the chain's speed loop) on the same route;
- the reformer tuning refined by optimisation (SIMC by Nelder-Mead on the chain's buffer pressure and CO/H2
  ratio errors);
- the buffer sweep, volume × pressure set-point, one ``h2loop sweep`` per tuning (Table 3 of García et al.
  2012, SIMC, optimised), its files in the study's folder.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ...core.scenario import Scenario, SolverOptions
from ...core.signal import Constant
from ...systems import ethanol_bicycle as chain
from ..case import Case
from ..sweep_case import Computation
from .rides import TABLE3, optimise_tuning, tuning_gains
from .sweep import sweep_case

__all__ = ["Setup", "FULL", "QUICK", "cases"]


@dataclasses.dataclass(frozen=True)
class Setup:
    """Durations and designs of one run of the study (full, or the reduced test version)."""

    duration: float
    sweep_duration: float
    volumes: tuple[float, ...]
    setpoints: tuple[float, ...]
    opt_duration: float
    opt_evaluations: int
    flat: bool


FULL = Setup(3600.0, 3600.0, tuple(np.arange(2.0, 21.0, 1.0) / 1000.0), tuple(np.round(np.arange(1.6, 2.45, 0.1),
                                                                                        2)), 360.0, 20, True)
QUICK = Setup(240.0, 130.0, (0.005, 0.020), (2.0, 2.4), 240.0, 5, False)


def _optimised(setup):
    def run(runs, ps):
        return optimise_tuning(ps, tuning_gains(ps)["SIMC"], setup.opt_duration, setup.opt_evaluations)

    return Computation("optimised", run, f"optimised reformer tuning ({setup.opt_evaluations} rides of "
                                         f"{setup.opt_duration:g} s)")


def cases(setup: Setup, ps) -> tuple:
    """The study's cases for ``setup`` and the chain's parameter set ``ps``."""
    T = setup.duration
    signals = dict(chain.build(ps).signals)
    sc = Scenario(T, signals=signals, solver=SolverOptions("cosim"), log_interval=1.0)
    out = [Case("stair", sc, warm=True, section=f"chain ride, staircase, {T:g} s")]
    if setup.flat:
        flat = dataclasses.replace(sc, signals=signals | {"grade": Constant(0.0)})
        out.append(Case("flat", flat, warm=True, section=f"chain ride, flat, {T:g} s"))
    loop = {k: ps[k] for k in ("controller.speed_control", "controller.speed_reference")}
    bike = Scenario(T, signals={"grade": chain.staircase()}, solver=SolverOptions("rk4", 1e-3), log_interval=1.0)
    out.append(Case("bicycle", bike, parameter_set="hung2020", overrides=loop, warm=True,
                    section=f"pure-hydrogen bicycle, same route, {T:g} s"))
    out.append(_optimised(setup))
    out += [sweep_case("Table 3", list(TABLE3), setup), sweep_case("SIMC", tuning_gains(ps)["SIMC"], setup),
            sweep_case("optimised", lambda runs: runs["optimised"]["gains"], setup)]
    return tuple(out)
