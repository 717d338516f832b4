"""Matplotlib figures: run overviews and the papers' figures regenerated."""
