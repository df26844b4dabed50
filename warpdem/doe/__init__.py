"""Design of experiments: factor spaces, designs, response-surface analysis and optimisation.

Pure NumPy/SciPy (plus matplotlib for figures); no Warp import, so it is cheap to test and to use
on any results table.
"""
