"""Hydra launcher plugin `hydra/launcher=warpdem_ray`: every job a Ray task on a running cluster."""
