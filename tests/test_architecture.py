"""The layering of ARCHITECTURE.md, checked on the import statements of every source file (AST).

core/ imports nothing else of h2loop; models/ and controllers/ import only core/; sim/ and analysis/ import
only core/ (never a concrete model). Oracle: the rule table itself.
"""

import ast
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src" / "h2loop"
ALLOWED = {
    "core": {"core"},
    "models": {"core", "models"},
    "controllers": {"core", "controllers"},
    "sim": {"core", "sim"},
    "analysis": {"core", "analysis"},
}
SOURCES = sorted(p for p in SRC.rglob("*.py") if p.relative_to(SRC).parts[0] in ALLOWED)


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
                    yield (parts[1] if len(parts) > 1 else "<root>"), node.lineno
        elif isinstance(node, ast.ImportFrom):
            if node.level == 0:
                parts = (node.module or "").split(".")
                if parts[0] == "h2loop":
                    if len(parts) > 1:
                        yield parts[1], node.lineno
                    else:
                        for a in node.names:
                            yield a.name, node.lineno
            else:
                base = pkg[: len(pkg) - (node.level - 1)] if node.level > 1 else pkg
                target = base + ((node.module or "").split(".") if node.module else [])
                if target:
                    yield target[0], node.lineno
                else:  # "from .. import x" at the package root
                    for a in node.names:
                        yield a.name, node.lineno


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
