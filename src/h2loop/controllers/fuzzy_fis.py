"""MATLAB ``.fis`` files (Fuzzy Logic Toolbox text format) for :class:`~h2loop.controllers.MamdaniFIS`.

Sections ``[System]`` (Name, Type='mamdani', NumInputs, NumOutputs=1, NumRules, AndMethod, OrMethod,
ImpMethod, AggMethod, DefuzzMethod), ``[Input<i>]``/``[Output1]`` (Name, Range=[lo hi], NumMFs,
``MF<j>='term':'kind',[params]``) and ``[Rules]`` with lines ``i1 i2 ..., o (weight) : connective``
(1-based term indices, 0 = don't care, negative = NOT; connective 1 = AND, 2 = OR). Numbers are written with
17 significant digits (``%.17g``) so a file round-trips bit for bit. A .fis file cannot hold the number of
centroid samples (MATLAB's ``evalfisOptions('NumSamplePoints', N)``, default 101); h2loop uses 1001 unless
``n_samples`` is given.
"""

from __future__ import annotations

import re
from pathlib import Path

from ..core.errors import ParameterError, ScenarioError

__all__ = ["read_fis", "write_fis", "format_fis"]

_KEY = re.compile(r"^(\w+)\s*=\s*(.*)$")
_MF = re.compile(r"^'([^']*)'\s*:\s*'(\w+)'\s*,\s*\[([^\]]*)\]\s*$")
_RULE = re.compile(r"^([-\d\s.]+),([-\d\s.]+)\(([-+\d.eE\s]+)\)\s*:\s*(\d)\s*$")
_DEFUZZ = {"centroid": "centroid", "bisector": "bisector", "mom": "mom"}


def _num(v: float) -> str:
    return f"{v:.17g}"


def _unquote(s: str) -> str:
    s = s.strip()
    return s[1:-1] if len(s) >= 2 and s[0] == s[-1] == "'" else s


def _sections(text: str, name: str) -> dict:
    secs, cur = {}, None
    for raw in text.splitlines():
        line = raw.strip()
        if not line:
            continue
        if line.startswith("[") and line.endswith("]"):
            cur = line[1:-1]
            secs[cur] = [] if cur == "Rules" else {}
            continue
        if cur is None:
            raise ScenarioError(f"{name}: text before the first [section]: {line!r}")
        if cur == "Rules":
            secs[cur].append(line)
        else:
            m = _KEY.match(line)
            if not m:
                raise ScenarioError(f"{name}: cannot read line {line!r} in [{cur}]")
            secs[cur][m.group(1)] = m.group(2).strip()
    return secs


def _variable(sec: dict, where: str):
    try:
        vname = _unquote(sec["Name"])
        lo, hi = (float(v) for v in sec["Range"].strip("[]").split())
        n = int(sec["NumMFs"])
        terms = []
        for j in range(1, n + 1):
            m = _MF.match(sec[f"MF{j}"])
            if not m:
                raise ScenarioError(f"{where}: cannot read MF{j} = {sec[f'MF{j}']!r}")
            terms.append((m.group(1), m.group(2), [float(v) for v in m.group(3).replace(",", " ").split()]))
    except KeyError as e:
        raise ScenarioError(f"{where}: missing key {e.args[0]}") from None
    return vname, (lo, hi), terms


def read_fis(path, cls, **options):
    """Read ``path`` into ``cls`` (a :class:`MamdaniFIS`); keyword options override the file's methods."""
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as e:
        raise ScenarioError(f"cannot read {path}: {e}") from None
    secs = _sections(text, path.name)
    sysd = secs.get("System")
    if sysd is None:
        raise ScenarioError(f"{path.name}: no [System] section")
    kind = _unquote(sysd.get("Type", "'mamdani'")).lower()
    if kind != "mamdani":
        raise ParameterError(f"{path.name} Type", kind, "'mamdani'")
    n_in, n_out = int(sysd.get("NumInputs", 0)), int(sysd.get("NumOutputs", 0))
    if n_out != 1:
        raise ParameterError(f"{path.name} NumOutputs", n_out, "1 (one output per system)")
    inputs = [_variable(secs.get(f"Input{i}", {}), f"{path.name} [Input{i}]") for i in range(1, n_in + 1)]
    output = _variable(secs.get("Output1", {}), f"{path.name} [Output1]")
    rules = []
    for line in secs.get("Rules", []):
        m = _RULE.match(line)
        if not m:
            raise ScenarioError(f"{path.name}: cannot read rule line {line!r}")
        ante = [int(float(v)) for v in m.group(1).split()]
        cons = [int(float(v)) for v in m.group(2).split()]
        rules.append((ante, cons[0], float(m.group(3)), "and" if m.group(4) == "1" else "or"))
    methods = {"and_method": _unquote(sysd.get("AndMethod", "'min'")),
               "or_method": _unquote(sysd.get("OrMethod", "'max'")),
               "imp_method": _unquote(sysd.get("ImpMethod", "'min'")),
               "agg_method": _unquote(sysd.get("AggMethod", "'max'")),
               "defuzz": _DEFUZZ.get(_unquote(sysd.get("DefuzzMethod", "'centroid'")),
                                     _unquote(sysd.get("DefuzzMethod", "'centroid'")))}
    methods.update(options)
    return cls(inputs, output, rules, name=_unquote(sysd.get("Name", path.stem)), **methods)


def format_fis(fis) -> str:
    """The text of ``fis`` as a .fis file."""
    lines = ["[System]", f"Name='{fis.name}'", "Type='mamdani'", "Version=2.0",
             f"NumInputs={len(fis.inputs)}", "NumOutputs=1", f"NumRules={len(fis.rules)}",
             f"AndMethod='{fis.and_method}'", f"OrMethod='{fis.or_method}'", f"ImpMethod='{fis.imp_method}'",
             f"AggMethod='{fis.agg_method}'", f"DefuzzMethod='{fis.defuzz}'", ""]
    for head, v in [(f"Input{i + 1}", v) for i, v in enumerate(fis.inputs)] + [("Output1", fis.output)]:
        lines += [f"[{head}]", f"Name='{v.name}'", f"Range=[{_num(v.lo)} {_num(v.hi)}]",
                  f"NumMFs={len(v.terms)}"]
        for j, (tname, kind, params) in enumerate(v.terms, start=1):
            lines.append(f"MF{j}='{tname}':'{kind}',[{' '.join(_num(p) for p in params)}]")
        lines.append("")
    lines.append("[Rules]")
    for ante, cons, w, conn in fis.rules:
        lines.append(f"{' '.join(str(i) for i in ante)}, {cons} ({_num(w)}) : {1 if conn == 'and' else 2}")
    return "\n".join(lines) + "\n"


def write_fis(fis, path) -> Path:
    """Write ``fis`` to ``path``; return the path."""
    path = Path(path)
    path.write_text(format_fis(fis))
    return path
