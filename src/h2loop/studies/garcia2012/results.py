"""The typed results of the García et al. (2012) study, by section of the paper."""

from __future__ import annotations

import dataclasses

import numpy as np

from ...core.parameters import ParameterSet
from .cases import Setup
from .controllability import Controllability
from .disturbance import Response
from .optimise import Optimised
from .reachability import Targets
from .setpoint import GAIN_SETS, SetpointTest
from .tuning import Tuning

__all__ = ["StructureTests", "Tests", "Results"]


@dataclasses.dataclass(frozen=True)
class StructureTests:
    """One structure's set-point test with each set of gains."""

    table3: SetpointTest
    simc: SetpointTest
    optimised: SetpointTest

    def by_label(self) -> dict[str, SetpointTest]:
        """``{"Table 3": ..., "h2loop SIMC": ..., "h2loop optimised": ...}``."""
        return dict(zip(GAIN_SETS, (self.table3, self.simc, self.optimised), strict=True))


@dataclasses.dataclass(frozen=True)
class Tests:
    """What the closed-loop runs measure (sections 4-6) and the runs the figures draw."""

    closed: dict[int, StructureTests]
    disturbance: dict[int, dict[str, Response]]
    """Structure → non-manipulated input → its step's response (h2loop SIMC gains)."""
    ops: dict[str, SetpointTest]
    """Structure 1, Table 3 gains, from OP1-OP4 and (last) from the nominal point."""
    trajectories: dict[int, dict[str, object]]
    """Structure → {"Table 3", "h2loop SIMC"} → the set-point test's trajectory (Figs. 1-4)."""
    op_trajectories: dict[str, object]
    """"nominal" and each operating point → structure 1's trajectory (Figs. 5-6)."""
    optimised_wall_s: dict[int, float]
    """Wall time of each structure's set-point test with the optimised gains [s]."""


@dataclasses.dataclass(frozen=True)
class Results:
    """Every result of the study."""

    setup: Setup
    params: ParameterSet
    y0: np.ndarray
    """Nominal (F_H2, F_CO) [mol/s] (Table 2)."""
    u0: np.ndarray
    """Nominal inputs."""
    controllability: Controllability
    """Section 2: gains, the 30 pairings, Table 1's indices."""
    t2: float
    """Section 3: pure delay, t2% of F_H2 after +10 % F_E [s]."""
    tuning: dict[int, Tuning]
    """Section 3: ZN and SIMC of the structures run."""
    optimised: dict[int, Optimised]
    """h2loop's optimisation tuner, per structure run."""
    reach: dict[int, Targets]
    """Steady reachability of each structure's targets (all five)."""
    tests: Tests
    """Sections 4-6: set-point, disturbance and operating-point tests."""

    @property
    def closed(self) -> dict[int, StructureTests]:
        return self.tests.closed

    @property
    def optimisation_wall_s(self) -> float:
        """The optimisation tuner's wall time with its set-point tests, all structures [s]."""
        return sum(o.wall_s + self.tests.optimised_wall_s[s] for s, o in self.optimised.items())
