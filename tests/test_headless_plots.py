"""h2loop never selects the user's matplotlib backend (issue 11, point 7): importing the studies and drawing a
figure leave ``matplotlib.get_backend()`` as the user set it. Oracle: matplotlib's own record of the backend in
a fresh process started with ``MPLBACKEND=svg`` (a non-Agg backend available without a display), and the PNG
signature of the file drawn."""

import os
import subprocess
import sys

SCRIPT = r"""
import sys
import matplotlib
import numpy as np
import pandas as pd
import h2loop.studies.garcia2012, h2loop.studies.hung2020, h2loop.studies.maghfiroh2020  # noqa: E401
import h2loop.studies.ethanol_bicycle, h2loop.studies.hybrid_bicycle  # noqa: E401
from h2loop.studies.hybrid_bicycle.figures import _plt
_plt().subplots()
from h2loop.plot.sweep import heatmap
assert "matplotlib.pyplot" not in sys.modules, "a study imported pyplot"
df = pd.DataFrame({"a": [1.0, 1.0, 2.0, 2.0], "b": [1.0, 2.0, 1.0, 2.0], "metric:m": [1.0, 2.0, 3.0, 4.0],
                   "status": ["ok"] * 4})
heatmap(df, "a", "b", "m", sys.argv[1])
print(matplotlib.get_backend())
"""


def test_studies_and_plots_keep_the_users_backend(tmp_path):
    out = tmp_path / "map.png"
    env = dict(os.environ, MPLBACKEND="svg")
    res = subprocess.run([sys.executable, "-c", SCRIPT, str(out)], capture_output=True, text=True, env=env,
                         timeout=600)
    assert res.returncode == 0, res.stderr[-2000:]
    assert res.stdout.strip().lower() == "svg"
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
