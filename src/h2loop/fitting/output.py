"""The fit folder: ``fit.json``, ``fit.png`` and ``parameters.toml`` (the fitted set), written as one set."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from ..core.errors import H2loopError
from ..io.outdir import check_out_dir, replace_folder
from ..io.results import write_json

__all__ = ["FIT_FILES", "check_fit_out", "write_fit", "parameter_set_toml"]

FIT_FILES = frozenset({"fit.json", "fit.png", "parameters.toml"})
"""The files of a fit folder: an existing ``--out`` holding only these is replaced by a new fit."""


def check_fit_out(out) -> Path:
    """``out`` checked before any work (a bad folder costs nothing)."""
    return check_out_dir(out, FIT_FILES)


def write_fit(out, spec, result) -> dict:
    """Write the three files into a fresh folder that replaces ``out`` whole; return their paths."""
    from .figure import fit_figure

    out = check_fit_out(out)
    params = base_parameter_set(spec)
    doc = result.as_dict() | {"fit file": Path(spec.path).name, "description": spec.description,
                              "parameter set": params.name}
    try:
        with replace_folder(out) as tmp:
            write_json(doc, tmp / "fit.json")
            title = Path(spec.path).name + (f": {spec.description}" if spec.description else "")
            fit_figure(result, tmp / "fit.png", title=title)
            (tmp / "parameters.toml").write_text(parameter_set_toml(params, result, Path(spec.path).name,
                                                                    spec.name, spec.description))
    except OSError as e:
        raise H2loopError(f"cannot write the fit to {str(out)!r}: {e.strerror or e}; nothing was changed "
                          "there") from None
    return {name: out / name for name in sorted(FIT_FILES)}


def _toml(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return repr(v) if math.isfinite(v) else ("inf" if v > 0 else "-inf")
    if isinstance(v, str):
        return json.dumps(v, ensure_ascii=False)
    if isinstance(v, list | tuple | np.ndarray):
        return "[" + ", ".join(_toml(x if not isinstance(x, np.generic) else x.item()) for x in v) + "]"
    raise H2loopError(f"cannot write {v!r} to a parameter-set file")


def base_parameter_set(spec):
    """The set the fitted values are written into: the data scenario's (its overrides included, as the fit
    ran it), or for a fit over several scenarios the set they all name, without any scenario's overrides."""
    params = spec.base.params
    if spec.main is None and params.path:
        from ..core.parameters import ParameterSet

        return ParameterSet.from_toml(params.path)
    return params


def parameter_set_toml(params, result, source: str, name: str | None = None, description: str = "") -> str:
    """The parameter set ``params`` with the fitted values (tag ``C``, the fit file as source) as TOML text.

    Every other entry is copied as it is, so the file is a complete set: a scenario loads it with
    ``params = "parameters.toml"`` (a path relative to the scenario file). ``name``: the set's name (default
    ``<name of params>_fitted``); a set registered in ``h2loop/params`` must be named as its file.
    ``description``: what it was fitted to (default: measured data).
    """
    fitted = dict(zip(result.keys, result.values, strict=True))
    ci = dict(zip(result.keys, result.ci95, strict=True))
    lines = ["# Parameter set fitted by h2loop fit: the free parameters carry tag C and the fit file as source.",
             "[set]", f"name = {_toml(name or params.name + '_fitted')}", f"system = {_toml(params.system)}",
             f"description = {_toml((description or 'fitted to measured data') + ': ' + params.description)}",
             f"source = {_toml(f'{source} (h2loop fit), from {params.source}')}", ""]
    for key, p in params.parameters.items():
        value, tag, src = p.value, p.tag, p.source
        if key in fitted:
            lo, hi = ci[key]
            value, tag = float(fitted[key]), "C"
            src = f"{source}: fitted, 95 % CI [{lo:.6g}, {hi:.6g}]"
        lines.append(f"[{_toml(key)}]")
        lines.append(f"value = {_toml(value)}")
        for field in ("unit", "min", "max", "min_exclusive", "max_exclusive", "choices", "integer"):
            v = getattr(p, field)
            if v is not None and v is not False:
                lines.append(f"{field} = {_toml(list(v) if field == 'choices' else v)}")
        for field, v in (("tag", tag), ("source", src), ("description", p.description)):
            if v:
                lines.append(f"{field} = {_toml(v)}")
        lines.append("")
    return "\n".join(lines)
