# Hertz-Mindlin (no slip) without rolling resistance
_target_: warpdem.config.ContactConfig
name: hertz_mindlin
damping: restitution_exact
normal: {_target_: warpdem.engine.contact.models.HertzNormal}
tangential: {_target_: warpdem.engine.contact.models.MindlinTangential}
rolling: {_target_: warpdem.engine.contact.models.NullRolling}
cohesion: {_target_: warpdem.engine.contact.models.NullCohesion}
