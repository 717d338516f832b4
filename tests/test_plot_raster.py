"""The overview rasteriser (h2loop.plot.raster): ticks, labels and where the line lands.

Oracles: the tick rule (1, 2, 2.5, 5 × 10^k inside the range, ~5 of them), labels that parse back to the
tick values, and the affine map from data to pixels (a line y = t from corner to corner of a panel crosses
the panel's centre; far from it the canvas stays white); a start-up budget for the import (matplotlib is
not imported).
"""

import subprocess
import sys

import numpy as np
import pytest

from h2loop.plot.raster import line_panels, nice_ticks, tick_labels


@pytest.mark.parametrize("lo,hi", [(0, 40), (-0.05, 1.05), (1.02e-4, 1.0305e-4), (650, 700), (-3e-7, 2e-7),
                                   (1e6, 3e6), (-12.5, 0.0)])
def test_ticks_are_nice_and_inside(lo, hi):
    t = nice_ticks(lo, hi)
    assert 3 <= len(t) <= 11
    assert t[0] >= lo - 1e-12 * abs(lo) and t[-1] <= hi + 1e-12 * abs(hi)
    step = t[1] - t[0]
    mant = step / 10 ** np.floor(np.log10(step))
    assert min(abs(mant - m) for m in (1, 2, 2.5, 5)) < 1e-9
    labels = tick_labels(t)
    assert len(set(labels)) == len(labels)
    np.testing.assert_allclose([float(s) for s in labels], t, rtol=0, atol=1e-6 * step)


def test_line_crosses_the_panel_centre_and_nan_breaks_it():
    t = np.linspace(0.0, 10.0, 201)
    y = t.copy()
    y[150:160] = np.nan  # a gap near the end: drawn in two pieces, no error
    img = np.asarray(line_panels(t, [("y [-]", y)], title="", width=400, panel_height=300))
    assert img.shape == (12 + 46 + 300, 400, 3)
    # panel box: x in [92, 384], y in [12, 312]; the data span x 0..10 -> whole width, y padded by 5 %
    cx, cy = (92 + 384) // 2, (12 + 312) // 2
    near = img[cy - 3:cy + 4, cx - 3:cx + 4].astype(int)
    assert (np.abs(near - [31, 119, 180]).sum(axis=-1) < 60).any()  # line colour at the centre
    assert (img[12 + 40, 92 + 250] > 250).all()  # upper-right region (y small there): white canvas


def test_long_series_is_reduced_to_the_same_envelope():
    t = np.linspace(0, 1, 200_001)
    y = np.sin(2 * np.pi * 5000 * t)  # 25 periods per pixel column: the band between -1 and 1 is filled
    img = np.asarray(line_panels(t, [("y", y)], width=300, panel_height=200))
    band = img[12 + 30:12 + 170, 120:250]
    assert (band.astype(int).sum(axis=-1) < 3 * 230).mean() > 0.95  # inked (line colour or its blend)


def test_overview_import_does_not_load_matplotlib():
    code = "import sys, h2loop.plot.overview, h2loop.plot.raster; print('matplotlib' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
