"""The layering of ARCHITECTURE.md, checked on the import statements of every source file (AST).

core/ imports nothing else of h2loop; models/ and controllers/ import only core/; sim/ and analysis/ import
only core/ (never a concrete model). Above them, each package imports only from tiers below its own (or its
own package): io/ reads and writes files and runs nothing (core/, params/); systems/ binds models,
controllers and parameter sets (and reads route files through io/); plot/ draws (writing through io/'s atomic
files); run/ is one run of a scenario file (io → systems → sim → plot); sweep/ and fitting/ build on run/;
studies/ on all of these; cli/ on everything. Imports inside functions count too. Oracle: the rule table
itself, which is acyclic (checked), so no two packages import each other (io ↔ plot, io ↔ systems).
"""

import ast
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src" / "h2loop"
ROOT = "<root>"  # the package itself: ``import h2loop`` (float64 on a worker), ``from .. import __version__``
TIERS = [
    ("core",),
    ("params", "models", "controllers"),
    ("sim", "analysis"),
    ("io",),
    ("systems", "plot"),
    ("run",),
    ("sweep", "fitting"),
    ("studies",),
    ("cli",),
]
TIER = {pkg: i for i, names in enumerate(TIERS) for pkg in names}
_BELOW = {pkg: {q for q in TIER if TIER[q] < TIER[pkg]} for pkg in TIER}
ALLOWED = {
    "core": {"core"},
    "params": {"core", "params"},
    "models": {"core", "models"},
    "controllers": {"core", "controllers"},
    "sim": {"core", "sim"},
    "analysis": {"core", "analysis"},
    "io": {"core", "params", "io"},
    "systems": {"core", "params", "models", "controllers", "sim", "analysis", "io", "systems"},
    "plot": {"core", "io", "plot"},
    "run": {"core", "io", "sim", "systems", "plot", "run", ROOT},
    "sweep": _BELOW["sweep"] | {"sweep", ROOT},
    "fitting": _BELOW["fitting"] | {"fitting", ROOT},
    "studies": _BELOW["studies"] | {"studies", ROOT},
    "cli": _BELOW["cli"] | {"cli", ROOT},
}
SOURCES = sorted(p for p in SRC.rglob("*.py") if len(p.relative_to(SRC).parts) > 1)


def _h2loop_imports(path: Path):
    """Top-level h2loop packages imported by ``path`` (absolute and relative imports)."""
    rel = path.relative_to(SRC)
    pkg = list(rel.parts[:-1])
    tree = ast.parse(path.read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for a in node.names:
                parts = a.name.split(".")
                if parts[0] == "h2loop":
                    yield (parts[1] if len(parts) > 1 else ROOT), node.lineno
        elif isinstance(node, ast.ImportFrom):
            if node.level == 0:
                parts = (node.module or "").split(".")
                if parts[0] == "h2loop":
                    if len(parts) > 1:
                        yield parts[1], node.lineno
                    else:
                        for a in node.names:
                            yield _root_name(a.name), node.lineno
            else:
                base = pkg[: len(pkg) - (node.level - 1)] if node.level > 1 else pkg
                target = base + ((node.module or "").split(".") if node.module else [])
                if target:
                    yield target[0], node.lineno
                else:  # "from .. import x" at the package root
                    for a in node.names:
                        yield _root_name(a.name), node.lineno


def _root_name(name: str) -> str:
    """A package imported from the root (``from .. import io``), else the root itself (``__version__``)."""
    return name if (SRC / name).is_dir() else ROOT


def test_every_package_has_a_layer():
    packages = {p.name for p in SRC.iterdir() if p.is_dir() and (p / "__init__.py").exists()}
    assert packages == set(ALLOWED) == set(TIER), "a package without a layer: add it to TIERS and ALLOWED"


def test_the_rule_table_is_acyclic():
    """Each allowed import points to a lower tier (or within the package), so no import cycle is allowed."""
    for pkg, allowed in ALLOWED.items():
        up = sorted(q for q in allowed - {pkg, ROOT} if TIER[q] >= TIER[pkg])
        assert not up, f"{pkg} may import {up}, not below it"


@pytest.mark.parametrize("path", SOURCES, ids=lambda p: str(p.relative_to(SRC)))
def test_layering(path):
    layer = path.relative_to(SRC).parts[0]
    bad = [(mod, line) for mod, line in _h2loop_imports(path) if mod not in ALLOWED[layer]]
    assert not bad, f"{path.relative_to(SRC)} ({layer}/) imports {bad}; allowed: {sorted(ALLOWED[layer])}"


def test_checker_catches_a_violation(tmp_path):
    """The checker itself: a core file importing sim must be reported."""
    fake = SRC / "core" / "_probe_violation.py"
    try:
        fake.write_text("from ..sim import simulate\nimport h2loop.models\n")
        found = {m for m, _ in _h2loop_imports(fake)}
    finally:
        fake.unlink()
    assert found == {"sim", "models"}


def test_checker_sees_the_root_and_packages_imported_from_it():
    fake = SRC / "io" / "_probe_violation.py"
    try:
        fake.write_text("from .. import __version__\nfrom .. import plot\n\ndef f():\n    import h2loop.run\n")
        found = {m for m, _ in _h2loop_imports(fake)}
    finally:
        fake.unlink()
    assert found == {ROOT, "plot", "run"}


PYPLOT_PENDING: tuple[str, ...] = ()
"""Files that still draw through pyplot (which selects a process-wide backend, ``matplotlib.use("Agg")``) instead
of :mod:`h2loop.plot.figure`: empty this as they move over."""


def _uses_pyplot(path: Path) -> bool:
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import) and any(a.name.startswith("matplotlib.pyplot") for a in node.names):
            return True
        if isinstance(node, ast.ImportFrom) and (node.module == "matplotlib.pyplot" or node.module == "matplotlib"
                                                 and any(a.name == "pyplot" for a in node.names)):
            return True
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute) and node.func.attr == "use" and \
                isinstance(node.func.value, ast.Name) and node.func.value.id == "matplotlib":
            return True
    return False


def test_figures_are_made_by_plot_figure_not_pyplot():
    """h2loop never selects the user's matplotlib backend: figures come from plot.figure (outside pyplot)."""
    using = {str(p.relative_to(SRC)) for p in SRC.rglob("*.py") if _uses_pyplot(p)}
    assert using <= set(PYPLOT_PENDING), f"pyplot or matplotlib.use in {sorted(using - set(PYPLOT_PENDING))}: " \
        "draw on h2loop.plot.figure.figure() and save with h2loop.plot.figure.save()"
    for rel in PYPLOT_PENDING:
        assert (SRC / rel).is_file(), f"{rel} no longer exists: drop it from PYPLOT_PENDING"


def test_the_pyplot_check_sees_each_form(tmp_path):
    for text in ("import matplotlib.pyplot as plt\n", "from matplotlib import pyplot\n",
                 "from matplotlib.pyplot import subplots\n", "import matplotlib\nmatplotlib.use('Agg')\n"):
        probe = tmp_path / "probe.py"
        probe.write_text(text)
        assert _uses_pyplot(probe), text
    probe.write_text("from matplotlib.figure import Figure\n")
    assert not _uses_pyplot(probe)
