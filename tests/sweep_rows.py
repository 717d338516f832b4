"""Shared check of the sweep tests: rows of the in-loop (reduced) path against the logged path."""

import numpy as np


def assert_same_rows(fast, slow):
    """Every row has the same keys; metrics agree to 1e-12 relative, every other field exactly."""
    for a, b in zip(fast, slow, strict=True):
        assert set(a) == set(b)
        for k in a:
            if k.startswith("metric:"):
                np.testing.assert_allclose(a[k], b[k], rtol=1e-12, atol=1e-300, err_msg=k)
            else:
                assert a[k] == b[k], k
