"""hung2020_fit: the hung2020 bicycle fitted within physical bounds to Hung & Lim (2020)'s Figs. 4-10.

Run: ``python examples/fit_hung2020.py [OUT_DIR] [--fit]``.

Without ``--fit`` it prints, for every published number of Figs. 4-10 (and Table 2's nominal efficiency), the
value of parameter set ``hung2020`` (the reference specification's calibration), of ``hung2020_fit`` and the
published one (:func:`h2loop.fitting.published.comparison_column`: seven 120 s scenarios per set, about 20 s
of CPU). With ``--fit`` it first runs the fit (``examples/fit/hung2020_fit.toml``: eight free constants within
the ranges of their kind of part, 24 targets on seven scenarios, started where a first fit stopped; about 4
CPU minutes) into ``OUT_DIR/hung2020_fit`` and writes the fitted set to ``src/h2loop/params/hung2020_fit.toml``
(tag C, the fit file as source).
"""

import sys
from pathlib import Path

import h2loop
from h2loop.fitting import published

ROOT = Path(__file__).resolve().parents[1]
FIT_FILE = ROOT / "examples" / "fit" / "hung2020_fit.toml"
SET_FILE = ROOT / "src" / "h2loop" / "params" / "hung2020_fit.toml"


def refit(out: Path):
    from h2loop.fitting.output import base_parameter_set, parameter_set_toml
    from h2loop.fitting.spec import load_fit

    spec = load_fit(FIT_FILE)
    res = h2loop.fit(spec, out=out / "hung2020_fit")
    print(f"fit: {res.status} after {res.iterations} iterations, cost {res.cost:.4g}")
    for key, value, (lo, hi) in zip(res.keys, res.values, res.ci95, strict=True):
        print(f"  {key:34s} {value:10.5g}  95 % CI [{lo:.4g}, {hi:.4g}]")
    for w in res.warnings:
        print("  warning:", w)
    SET_FILE.write_text(parameter_set_toml(base_parameter_set(spec), res, "examples/fit/hung2020_fit.toml",
                                           spec.name, spec.description))
    print(f"wrote {SET_FILE.relative_to(ROOT)}")


def _fmt(v):
    return "-" if v is None else f"{v:.4g}"


def table():
    col = published.comparison_column()
    print(f"{'published number':58s} {'unit':>4s} {'published':>10s} {'hung2020':>10s} {'hung2020_fit':>12s}")
    worse, better = 0, 0
    for c in col.values():
        pub, a, b = c["published"], c["hung2020"], c["hung2020_fit"]
        print(f"{c['quantity'][:58]:58s} {c['unit']:>4s} {pub:10.4g} {_fmt(a):>10s} {_fmt(b):>12s}")
        if a is not None and b is not None:
            better += abs(b - pub) < abs(a - pub)
            worse += abs(b - pub) > abs(a - pub)
    print(f"{len(col)} published numbers compared: hung2020_fit is closer on {better}, farther on {worse}")
    return col


if __name__ == "__main__":
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    if "--fit" in sys.argv:
        refit(Path(args[0] if args else "out"))
    table()
