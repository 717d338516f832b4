"""Short files and functions (STYLE.md, ARCHITECTURE.md): at most 300 lines of code a file and 60 a function in
``src/``.

A line of code is a line holding a token that is neither a comment nor part of a docstring (of a module, class
or function, or a string statement documenting an attribute); blank lines do not count. Oracle: the limits
themselves, and a probe file that breaks each (the counter must see it).
"""

import ast
import io
import tokenize
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src" / "h2loop"
MAX_FILE, MAX_FUNCTION = 300, 60

EXEMPT_PACKAGES: tuple[str, ...] = ()
"""Packages not checked (none: every package of ``src/h2loop`` keeps the limits)."""
DATA_TABLES: tuple[str, ...] = ()
"""Files exempt from the file limit because they are data tables (by path under ``src/h2loop``): none today."""

SOURCES = sorted(p for p in SRC.rglob("*.py") if p.relative_to(SRC).parts[0] not in EXEMPT_PACKAGES)


def code_lines(text: str) -> set[int]:
    """Line numbers of ``text`` that hold code (not blank, not a comment, not a docstring)."""
    tree = ast.parse(text)
    docs = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Expr) and isinstance(node.value, ast.Constant) and \
                isinstance(node.value.value, str):
            docs.update(range(node.lineno, node.end_lineno + 1))
    skip = {tokenize.COMMENT, tokenize.NL, tokenize.NEWLINE, tokenize.INDENT, tokenize.DEDENT, tokenize.ENDMARKER}
    lines = set()
    for tok in tokenize.generate_tokens(io.StringIO(text).readline):
        if tok.type not in skip:
            lines.update(n for n in range(tok.start[0], tok.end[0] + 1) if n not in docs)
    return lines


def long_functions(text: str, limit: int = MAX_FUNCTION) -> list[tuple[str, int]]:
    """``(name, code lines)`` of every function (nested ones too) longer than ``limit`` lines of code."""
    lines = code_lines(text)
    out = []
    for node in ast.walk(ast.parse(text)):
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
            n = sum(1 for k in lines if node.lineno <= k <= node.end_lineno)
            if n > limit:
                out.append((node.name, n))
    return out


@pytest.mark.parametrize("path", SOURCES, ids=lambda p: str(p.relative_to(SRC)))
def test_file_and_functions_are_short(path):
    rel = str(path.relative_to(SRC))
    text = path.read_text()
    n = len(code_lines(text))
    if rel not in DATA_TABLES:
        assert n <= MAX_FILE, f"{rel}: {n} lines of code > {MAX_FILE}; split it by concept"
    long = long_functions(text)
    assert not long, f"{rel}: functions over {MAX_FUNCTION} lines of code: {long}; split them into helpers"


def test_the_exemptions_name_what_exists():
    for pkg in EXEMPT_PACKAGES:
        assert (SRC / pkg).is_dir(), f"exempt package {pkg} does not exist: drop it from EXEMPT_PACKAGES"
    for rel in DATA_TABLES:
        assert (SRC / rel).is_file(), f"data table {rel} does not exist: drop it from DATA_TABLES"


def test_the_counter_sees_code_and_skips_docs():
    """A probe: the def line and 60 statements (61 lines, too long), whatever docstrings and comments surround
    them; one statement fewer is within the limit."""
    body = "".join(f"    x{i} = {i}  # note\n" for i in range(60))
    text = f'"""Module doc.\n\nMore.\n"""\n\n\ndef f():\n    """Doc\n    of two lines."""\n    # why\n\n{body}'
    assert len(code_lines(text)) == 61
    assert long_functions(text) == [("f", 61)]
    assert long_functions(text.replace("    x59 = 59  # note\n", "")) == []
