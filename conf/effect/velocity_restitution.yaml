# Velocity-dependent restitution: Kuwabara-Kono dissipation time A [s] added to the Tsuji damping
# (restitution falls with impact speed). 0 = base model.
_target_: warpdem.effects.library.VelocityDependentRestitution
strength: 0.0
