"""Lazy re-exports for package ``__init__`` files: the curated public API without the import cost.

``h2loop.controllers.lqr`` pulls in ``scipy.linalg`` (about 0.7 s); a user who only needs a PID should not pay
for it, nor should ``h2loop --help``. A package lists ``{public name: submodule}`` and gets ``__getattr__``
and ``__dir__`` that import the submodule on first access.
"""

from __future__ import annotations

import importlib

__all__ = ["lazy_exports"]


def lazy_exports(package: str, table: dict[str, str]):
    """Return ``(__getattr__, __dir__, __all__)`` for ``package`` exporting ``table`` lazily."""

    def __getattr__(name):
        if name in table:
            return getattr(importlib.import_module(f"{package}.{table[name]}"), name)
        raise AttributeError(f"module {package!r} has no attribute {name!r}")

    def __dir__():
        return sorted(table)

    return __getattr__, __dir__, sorted(table)
