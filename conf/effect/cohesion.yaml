# SJKR cohesion: energy density [J/m^3] on the chosen pairs (empty: every defined pair); the
# contact law's cohesion becomes SJKRCohesion only when strength > 0. 0 = base model.
_target_: warpdem.effects.library.Cohesion
strength: 0.0
pairs: []
cap_force: repulsive   # the friction and rolling caps on F_rep (warpdem) or on abs(F_rep - kA) (net, LIGGGHTS)
