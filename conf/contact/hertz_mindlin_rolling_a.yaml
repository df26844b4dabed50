# The study's model: Hertz-Mindlin (no slip) with rolling friction, type A (EDEM standard / LIGGGHTS cdt)
_target_: warpdem.config.ContactConfig
name: hertz_mindlin_rolling_a
damping: restitution_exact
normal: {_target_: warpdem.engine.contact.models.HertzNormal}
tangential: {_target_: warpdem.engine.contact.models.MindlinTangential}
rolling: {_target_: warpdem.engine.contact.models.RollingTypeA}
cohesion: {_target_: warpdem.engine.contact.models.NullCohesion}
