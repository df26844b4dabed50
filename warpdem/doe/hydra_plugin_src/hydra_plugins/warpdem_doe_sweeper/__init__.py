"""Hydra sweeper plugin `hydra/sweeper=doe`: design-of-experiments sweeps (see warpdem.doe.sweeper)."""
