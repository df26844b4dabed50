# Inclined-plate collision test (the study's restitution test): a stem falls through h0 onto a
# plate (45 deg: plate_angle) faced with the partner material and is read at two depths h1, h2 below the
# impact point. The study gives no heights; these are ours. Throw count and sampling come from
# scale.inclined_plate.
_target_: warpdem.experiments.inclined_plate.InclinedPlate
particle: long_stem       # a shapes.* name (long_stem, short_stem, sphere, ...)
partner: steel            # plate facing: steel | stem | leaf (a material of the material set)
drop_height: 0.2          # h0 [m]
plate_angle: 45.0         # [deg] from the horizontal, in [20, 80]
depths: [0.1, 0.2]        # h1, h2 [m] below the impact point
pairing: groups           # groups: the study's (half the throws per depth, mean of groups) | per_throw
band_half_width: 0.02     # [m] readings landing farther off the flight line are discarded
steps_per_contact: 50     # dt resolves the shortest plate impact (Hertz duration) with this many steps
walls: []                 # extra walls: STL meshes or analytic, with prescribed motion (warpdem.experiments.walls)
