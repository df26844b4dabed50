# Hertz-Mindlin, rolling type A and SJKR cohesion (set cohesion_energy_density in the pair table)
_target_: warpdem.config.ContactConfig
name: hertz_mindlin_rolling_a_sjkr
damping: restitution_exact
normal: {_target_: warpdem.engine.contact.models.HertzNormal}
tangential: {_target_: warpdem.engine.contact.models.MindlinTangential}
rolling: {_target_: warpdem.engine.contact.models.RollingTypeA}
cohesion: {_target_: warpdem.engine.contact.models.SJKRCohesion}
