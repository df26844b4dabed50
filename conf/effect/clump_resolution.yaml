# Particle-shape resolution: sphere resolution of every clump times (1 + strength).
_target_: warpdem.effects.library.ClumpResolution
strength: 0.0
