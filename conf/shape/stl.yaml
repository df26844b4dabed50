# A particle from a closed STL surface (ASCII or binary): equal spheres fill it (centres on a cubic
# grid, each at least a radius inside), and the clump's mass, centre of mass and inertia are the
# solid mesh's at the material's density. Add one as a named shape and use it, e.g.
#   warpdem +shape@shapes.pellet=stl shapes.pellet.path=pellet.stl shapes.pellet.scale=1.0e-3 \
#       experiment.particles=[pellet]
_target_: warpdem.config.ShapeSpec
name: stl
kind: stl
material: stem
mass_share: 1.0
path: null            # required: the STL file; a relative path is from the working directory
scale: 1.0            # file units to metres (1.0e-3 for a file in mm)
spheres: 30           # target sphere count (the fill closest to it); or spheres: null and
sphere_radius: null   #   sphere_radius: [m] for a fill at that radius
resolution: 1.0       # multiplies the sphere count (scale.resolution and the clump_resolution effect too)
