"""Measurement layer: turns readings (lab or simulated) into the study's observables.

Pure NumPy/SciPy, no Warp import, so the same functions serve the lab CLI
(`warpdem lab ...`), the virtual experiments and the gap diagnosis.

Modules: `stats` (summaries of repeated readings), `restitution` (inclined-plate
collision test), `friction` (inclined-plane sliding test), `density`, `pile`
(angle of repose from particle data), `records` (the measurements file format),
`cli` (`warpdem lab`).
"""
