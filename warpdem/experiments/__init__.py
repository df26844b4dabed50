"""Virtual experiments of the reference study (each a `_target_` of the `experiment/` group)."""
