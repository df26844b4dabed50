"""Candidate unmodelled effects: plugins with a strength whose zero is the base model exactly.

Each effect is a class (subclass of `Effect`) and a config file `conf/effect/<name>.yaml` with
its `_target_` and `strength`. A run adds one with the Hydra override
`+effect@effects.<name>=<name>` and sets it with `effects.<name>.strength=<value>`.
`warpdem.experiments.base` calls the hooks: `apply_materials(mt)` on the material table,
`apply_shapes(spec, shapes, ctx)` on every particle type's size classes, and
`apply_contact(contact)` once on the contact configuration (RunContext.__post_init__).
At strength 0 every hook returns its input untouched, so the run is bit-identical to the base.
"""

from warpdem.effects.base import EFFECTS, Effect, effect_names, strength_meaning  # noqa: F401
from warpdem.effects.library import (ClumpResolution, Cohesion, LeafCurl, RollingTypeBlend,  # noqa: F401
                                     SizePolydispersity, VelocityDependentRestitution)
