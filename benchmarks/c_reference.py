"""The C reference of the bicycle's flat, uncontrolled ride (``benchmarks/ebike_flat.c``): build and run.

``ebike_flat.c`` is written from the reference specification alone (ebike.md, section 2): classical RK4 at 1 ms,
the 10 ms controller, one design after another on one thread. It is the speed baseline of the 1000-design sweep
(compiled with the strongest portable flags, ``-O3 -march=native``; no ``-ffast-math``, which would change the
results) and an independent oracle for h2loop's batch (``tests/test_c_reference.py``).
"""

from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path

import numpy as np

SOURCE = Path(__file__).with_name("ebike_flat.c")
FLAGS = ("-O3", "-march=native")


def compiler() -> str | None:
    """The C compiler (``$CC``, else ``cc``/``gcc``/``clang`` on PATH), or None when the machine has none."""
    for name in (os.environ.get("CC"), "cc", "gcc", "clang"):
        if name and shutil.which(name):
            return name
    return None


def build(folder: Path) -> Path:
    """Compile ``ebike_flat.c`` into ``folder``; return the executable's path."""
    cc = compiler()
    if cc is None:
        raise RuntimeError("no C compiler found (set CC or install cc)")
    exe = Path(folder) / "ebike_flat"
    subprocess.run([cc, *FLAGS, "-o", str(exe), str(SOURCE), "-lm"], check=True, capture_output=True, text=True)
    return exe


def ride(exe: Path, designs, duration: float = 120.0):
    """Run ``designs`` (rows of cells, fuel pressure [bar]); return ``(out, seconds)``: ``out`` has the columns
    x(T), v(T), E_fc(T), n_H2(T), E_fc(T - 10 s); ``seconds`` is the C loop's own wall time."""
    text = "\n".join(f"{k:.17g} {p:.17g}" for k, p in np.asarray(designs, dtype=float))
    r = subprocess.run([str(exe), repr(float(duration))], input=text, check=True, capture_output=True, text=True)
    lines = r.stdout.strip().splitlines()
    return np.array([[float(w) for w in ln.split()] for ln in lines[:-1]]), float(lines[-1].split()[1])
