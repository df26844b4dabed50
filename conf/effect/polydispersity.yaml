# Size polydispersity: CV (fraction) of an extra isotropic clump scale factor (three classes).
_target_: warpdem.effects.library.SizePolydispersity
strength: 0.0
types: []
