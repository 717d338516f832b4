"""Calibration: parameters fitted to measured data by exact gradients through the closed loop.

``fit(FIT.toml, out=DIR)`` (and ``h2loop fit FIT.toml --out DIR``) reads a fit file (:mod:`.spec`), builds the
least-squares problem of its scenario or scenarios (:mod:`.problem`, :mod:`.cases`) with trajectory matches and
scalar targets on summary metrics (:mod:`.targets`), solves it by Levenberg-Marquardt in a bounded transform
from one or many starts (:mod:`.solve`, :mod:`.transform`) with exact derivatives in forward or reverse mode
(:mod:`.gradient`), judges identifiability at the optimum
(:mod:`.stats`) and writes ``fit.json``, ``fit.png`` and the fitted parameter set (:mod:`.output`).
:mod:`.published` holds the fit of the hung2020 bicycle to the paper's Figs. 4-10.
"""

from .api import fit as fit
from .api import fit_cases as fit_cases
from .api import fit_system as fit_system
from .cases import Case as Case
from .gradient import Gradient as Gradient
from .result import FitResult as FitResult
from .spec import FitSpec as FitSpec
from .spec import load_fit as load_fit
from .targets import Stat as Stat
from .targets import Target as Target

__all__ = ["fit", "fit_cases", "fit_system", "Case", "Gradient", "FitResult", "FitSpec", "load_fit", "Stat", "Target"]
