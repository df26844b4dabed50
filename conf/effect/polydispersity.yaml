# Size polydispersity: an extra isotropic clump scale factor whose CV (fraction) by `by` is the
# strength. distribution: three_point | normal | lognormal (k classes, truncated at +-truncation
# sd) | classes (a lab's table: sizes in any size measure, fractions by `by`).
_target_: warpdem.effects.library.SizePolydispersity
strength: 0.0
types: []
distribution: three_point
by: number
k: 5
truncation: 2.0
sizes: null
fractions: null
