# Hertz-Mindlin with rolling resistance type C (elastic-plastic spring-dashpot, LIGGGHTS epsd)
_target_: warpdem.config.ContactConfig
name: hertz_mindlin_rolling_c
damping: restitution_exact
normal: {_target_: warpdem.engine.contact.models.HertzNormal}
tangential: {_target_: warpdem.engine.contact.models.MindlinTangential}
rolling: {_target_: warpdem.engine.contact.models.RollingTypeC, damping_ratio: 0.3}
cohesion: {_target_: warpdem.engine.contact.models.NullCohesion}
