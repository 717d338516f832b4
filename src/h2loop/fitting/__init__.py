"""Calibration: parameters fitted to measured data by exact gradients through the closed loop.

``fit(FIT.toml, out=DIR)`` (and ``h2loop fit FIT.toml --out DIR``) reads a fit file (:mod:`.spec`), builds the
least-squares problem of its scenario (:mod:`.problem`), solves it by Levenberg-Marquardt in a bounded transform
from one or many starts (:mod:`.solve`, :mod:`.transform`), judges identifiability at the optimum
(:mod:`.stats`) and writes ``fit.json``, ``fit.png`` and the fitted parameter set (:mod:`.output`).
"""

from .api import fit as fit
from .api import fit_system as fit_system
from .result import FitResult as FitResult
from .spec import FitSpec as FitSpec
from .spec import load_fit as load_fit

__all__ = ["fit", "fit_system", "FitResult", "FitSpec", "load_fit"]
