"""A small line-chart rasteriser (Pillow): stacked panels of signals against time, written as PNG.

The run overview of ``h2loop run`` is drawn here instead of with matplotlib, which costs ~0.4 s to import
and ~0.15-0.3 s to lay out and render a three-panel figure: more than the rest of a small run together.
Pillow (matplotlib's own image library) imports in ~0.04 s and draws the same figure in ~0.02 s.

The chart: one panel per series, sharing the time axis; axis limits span the finite data (y padded by 5 %,
as matplotlib's default margins); ticks at 1, 2, 2.5 or 5 × 10^k; light grid; the series as an anti-aliased
line (drawn at twice the size and reduced), broken at non-finite samples; long series reduced to each pixel
column's first, minimum, maximum and last value (the drawn envelope is the same).
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["nice_ticks", "tick_labels", "line_panels"]

_SS = 2  # supersampling factor
_LINE = (31, 119, 180)  # matplotlib's C0
_GRID = (231, 231, 231)
_FRAME = (40, 40, 40)
_TEXT = (0, 0, 0)


def nice_ticks(lo: float, hi: float, target: int = 5) -> np.ndarray:
    """Tick values in ``[lo, hi]`` spaced by 1, 2, 2.5 or 5 × 10^k, about ``target`` of them."""
    span = hi - lo
    if not (math.isfinite(span) and span > 0):
        return np.array([lo])
    raw = span / target
    mag = 10.0 ** math.floor(math.log10(raw))
    step = next(m * mag for m in (1.0, 2.0, 2.5, 5.0, 10.0) if m * mag >= raw * (1 - 1e-9))
    k0, k1 = math.ceil(lo / step - 1e-9), math.floor(hi / step + 1e-9)
    return np.arange(k0, k1 + 1) * step


def tick_labels(ticks: np.ndarray) -> list[str]:
    """Labels that tell neighbouring ticks apart: fixed-point with the step's decimals for magnitudes in
    [1e-4, 1e6), else scientific with as many significant digits as the step needs."""
    if len(ticks) < 2:
        return [f"{v:.4g}" for v in ticks]
    step = float(ticks[1] - ticks[0])
    top = max(abs(float(ticks[0])), abs(float(ticks[-1])))
    if 1e-4 <= top < 1e6:
        d = 0
        while d < 12 and abs(step * 10**d - round(step * 10**d)) > 1e-6 * step * 10**d:
            d += 1
        return [f"{0.0 if abs(v) < 0.5 * step else v:.{d}f}" for v in ticks]
    digits = max(1, math.floor(math.log10(max(top, step))) - math.floor(math.log10(step)) + 1)
    return [f"{v:.{digits}e}" if abs(v) >= 0.5 * step else "0" for v in ticks]


def _font(px: int):
    from PIL import ImageFont

    return ImageFont.load_default(size=px)


def _reduce(t: np.ndarray, y: np.ndarray, columns: int):
    """First, min, max and last sample of each of ``columns`` equal time bins (order kept)."""
    if len(t) <= 4 * columns:
        return t, y
    edges = np.searchsorted(t, np.linspace(t[0], t[-1], columns + 1)[1:-1])
    starts = np.unique(np.concatenate([[0], edges]))
    ends = np.append(starts[1:], len(t)) - 1
    imin = np.array([s + np.argmin(y[s:e + 1]) for s, e in zip(starts, ends, strict=True)])
    imax = np.array([s + np.argmax(y[s:e + 1]) for s, e in zip(starts, ends, strict=True)])
    idx = np.unique(np.concatenate([starts, imin, imax, ends]))
    return t[idx], y[idx]


def _segments(t, y):
    """Runs of finite samples."""
    ok = np.isfinite(t) & np.isfinite(y)
    if ok.all():
        return [(t, y)]
    cuts = np.flatnonzero(np.diff(ok.astype(np.int8))) + 1
    bounds = np.concatenate([[0], cuts, [len(y)]])
    return [(t[a:b], y[a:b]) for a, b in zip(bounds, bounds[1:], strict=False) if ok[a]]


def _ylimits(y):
    f = y[np.isfinite(y)]
    if f.size == 0:
        return -1.0, 1.0
    lo, hi = float(f.min()), float(f.max())
    if hi - lo <= 1e-12 * max(abs(lo), abs(hi), 1e-300):
        pad = 0.05 * abs(lo) if lo != 0 else 1.0
        return lo - pad, hi + pad
    pad = 0.05 * (hi - lo)
    return lo - pad, hi + pad


def _panel(draw, img, box, t, y, label, xlim, show_x, fonts):
    """One panel in ``box`` = (left, top, right, bottom) pixels (supersampled)."""
    from PIL import Image, ImageDraw

    x0, y0, x1, y1 = box
    ylo, yhi = _ylimits(y)
    sx = (x1 - x0) / (xlim[1] - xlim[0])
    sy = (y1 - y0) / (yhi - ylo)
    small, _ = fonts
    yt = nice_ticks(ylo, yhi)
    for v, s in zip(yt, tick_labels(yt), strict=True):
        py = y1 - (v - ylo) * sy
        draw.line([(x0, py), (x1, py)], fill=_GRID, width=_SS)
        draw.text((x0 - 4 * _SS, py), s, fill=_TEXT, font=small, anchor="rm")
    xt = nice_ticks(*xlim)
    for v, s in zip(xt, tick_labels(xt), strict=True):
        px = x0 + (v - xlim[0]) * sx
        draw.line([(px, y0), (px, y1)], fill=_GRID, width=_SS)
        if show_x:
            draw.text((px, y1 + 4 * _SS), s, fill=_TEXT, font=small, anchor="mt")
    t, y = _reduce(np.asarray(t, float), np.asarray(y, float), int(x1 - x0) // _SS)
    for ts, ys in _segments(t, y):
        pts = np.column_stack([x0 + (ts - xlim[0]) * sx, y1 - (ys - ylo) * sy])
        if len(pts) == 1:
            draw.point([tuple(pts[0])], fill=_LINE)
        else:
            draw.line(pts.ravel().tolist(), fill=_LINE, width=round(1.8 * _SS), joint="curve")
    draw.rectangle([x0, y0, x1, y1], outline=_FRAME, width=_SS)
    tw = int(draw.textlength(label, font=small)) + 4
    th = small.size + 6
    lab = Image.new("L", (tw, th), 0)
    ImageDraw.Draw(lab).text((2, 2), label, fill=255, font=small)
    lab = lab.rotate(90, expand=True)
    img.paste(_TEXT, (int(x0 - 58 * _SS - lab.width), int((y0 + y1 - lab.height) / 2)), lab)


def line_panels(t, series, title: str = "", xlabel: str = "time [s]", width: int = 880,
                panel_height: int = 209):
    """A PIL image of ``series`` (``[(label, values), ...]``) against ``t``, one panel each, top to bottom."""
    from PIL import Image, ImageDraw

    t = np.asarray(t, float)
    finite = t[np.isfinite(t)]
    xlim = (float(finite.min()), float(finite.max())) if finite.size else (0.0, 1.0)
    if not xlim[1] > xlim[0]:
        xlim = (xlim[0] - 0.5, xlim[0] + 0.5)
    top, bottom, left, right, gap = (34 if title else 12), 46, 92, 16, 10
    n = max(1, len(series))
    height = top + bottom + n * panel_height + (n - 1) * gap
    s = _SS
    img = Image.new("RGB", (width * s, height * s), (255, 255, 255))
    draw = ImageDraw.Draw(img)
    fonts = (_font(12 * s), _font(14 * s))
    if title:
        draw.text((width * s / 2, 10 * s), title, fill=_TEXT, font=fonts[1], anchor="mt")
    for k, (label, y) in enumerate(series):
        yt = (top + k * (panel_height + gap)) * s
        box = (left * s, yt, (width - right) * s, yt + panel_height * s)
        _panel(draw, img, box, t, np.asarray(y, float), label, xlim, k == n - 1, fonts)
    draw.text(((left + width - right) * s / 2, (height - 18) * s), xlabel, fill=_TEXT, font=fonts[0],
              anchor="mt")
    return img.reduce(s)
