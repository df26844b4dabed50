# Leaf curl: curvature [1/m] of the leaf raft (sphere centres bent onto an arc). Leaves only.
_target_: warpdem.effects.library.LeafCurl
strength: 0.0
