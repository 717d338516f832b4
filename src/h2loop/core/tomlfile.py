"""Reading the TOML files users give (scenarios, sweeps, parameter sets) within fixed bounds.

Whatever the file holds, the reader either returns the parsed tables or raises :class:`ScenarioError` with one
line saying what is wrong: not a regular file (a directory, ``/dev/zero``, a pipe), larger than
:data:`MAX_FILE_BYTES` (memory stays bounded: at most that many bytes plus one are read), not UTF-8 text
(Latin-1, UTF-16, binary), not TOML, or nested deeper than :data:`MAX_DEPTH` tables or arrays.
"""

from __future__ import annotations

import os
import stat
import tomllib
from pathlib import Path

from .errors import ScenarioError

__all__ = ["MAX_FILE_BYTES", "MAX_DEPTH", "read_toml", "read_text"]

MAX_FILE_BYTES = 4 * 1024 * 1024
"""Largest file read (4 MiB): ample for a scenario with a long profile, far below what would exhaust memory."""

MAX_DEPTH = 32
"""Deepest nesting of tables and arrays accepted (h2loop's own files nest 4 deep)."""

_BOMS = ((b"\xff\xfe\x00\x00", "UTF-32"), (b"\x00\x00\xfe\xff", "UTF-32"), (b"\xff\xfe", "UTF-16"),
         (b"\xfe\xff", "UTF-16"))


def read_text(path, what: str = "file") -> str:
    """The UTF-8 text of ``path`` (a UTF-8 byte-order mark dropped), or a one-line :class:`ScenarioError`."""
    path = Path(path)
    shown = str(path)
    try:
        st = os.stat(path)
    except OSError as e:
        raise ScenarioError(f"cannot read {what} {shown!r}: {e.strerror}") from None
    if stat.S_ISDIR(st.st_mode):
        raise ScenarioError(f"cannot read {what} {shown!r}: it is a directory, not a file")
    if not stat.S_ISREG(st.st_mode):
        raise ScenarioError(f"cannot read {what} {shown!r}: not a regular file (a device, pipe or socket)")
    limit = f"the limit is {MAX_FILE_BYTES // (1024 * 1024)} MiB ({MAX_FILE_BYTES} bytes)"
    if st.st_size > MAX_FILE_BYTES:
        raise ScenarioError(f"{what} {shown!r} is too large ({st.st_size} bytes): {limit}")
    try:
        with open(path, "rb") as f:
            data = f.read(MAX_FILE_BYTES + 1)
    except OSError as e:
        raise ScenarioError(f"cannot read {what} {shown!r}: {e.strerror}") from None
    if len(data) > MAX_FILE_BYTES:  # grew while being read
        raise ScenarioError(f"{what} {shown!r} is too large (over {MAX_FILE_BYTES} bytes): {limit}")
    for bom, name in _BOMS:
        if data.startswith(bom):
            raise ScenarioError(f"{what} {shown!r} is {name} text: save it as UTF-8")
    if b"\x00" in data:
        raise ScenarioError(f"{what} {shown!r} is a binary file (it holds NUL bytes), not TOML text")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as e:
        line = data[: e.start].count(b"\n") + 1
        col = e.start - (data.rfind(b"\n", 0, e.start) + 1) + 1
        raise ScenarioError(f"{what} {shown!r} is not UTF-8 text (byte 0x{data[e.start]:02x} at line {line}, "
                            f"column {col}): save it as UTF-8") from None
    return text.removeprefix("\ufeff")


def read_toml(path, what: str = "file") -> tuple[dict, str]:
    """``(tables, text)`` of the TOML file ``path``, read within the bounds of this module."""
    text = read_text(path, what)
    name = Path(path).name
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise ScenarioError(f"{name} is not valid TOML: {e}") from None
    except RecursionError:
        raise ScenarioError(f"{name}: arrays or tables nested deeper than {MAX_DEPTH} levels") from None
    check_depth(data, name)
    return data, text


def check_depth(data, name: str = "file"):
    """Raise :class:`ScenarioError` when ``data`` nests tables or arrays deeper than :data:`MAX_DEPTH`."""
    stack = [(data, 1, "")]
    while stack:
        node, depth, where = stack.pop()
        if depth > MAX_DEPTH:
            raise ScenarioError(f"{name}: tables or arrays nested deeper than {MAX_DEPTH} levels "
                                f"(at {where[:60]}...)")
        items = node.items() if isinstance(node, dict) else enumerate(node)
        for k, v in items:
            if isinstance(v, dict | list):
                stack.append((v, depth + 1, f"{where}.{k}" if where else str(k)))
