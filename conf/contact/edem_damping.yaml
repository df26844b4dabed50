# As hertz_mindlin_rolling_a but with the published beta(e) formula (EDEM/LIGGGHTS), whose
# binary-collision restitution differs from e (warpdem.engine.damping explains by how much)
_target_: warpdem.config.ContactConfig
name: edem_damping
damping: edem
normal: {_target_: warpdem.engine.contact.models.HertzNormal}
tangential: {_target_: warpdem.engine.contact.models.MindlinTangential}
rolling: {_target_: warpdem.engine.contact.models.RollingTypeA}
cohesion: {_target_: warpdem.engine.contact.models.NullCohesion}
