"""Physical models, one component per file, their equations and references in the docstring.

Imports :mod:`h2loop.core` only.
"""

from .lti import LinearPlant as LinearPlant
