# Rolling-resistance type: torque blended from the configured model (type A) at 0 to type C at 1.
_target_: warpdem.effects.library.RollingTypeBlend
strength: 0.0
damping_ratio: 0.3
