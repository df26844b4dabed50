"""The DEM engine: model builder, contact law, solver, time step, simulation driver.

Canonical import paths:
    warpdem.engine.materials   Material, PairProperties, MaterialTable
    warpdem.engine.walls       wall geometries (PlaneWall, RectangleWall, CylinderWall, DiscWall, MeshWall)
    warpdem.engine.motion      prescribed wall motions (Static, Translation, Rotation, TiltRamp)
    warpdem.engine.builder     ModelBuilder
    warpdem.engine.contact     ContactLaw and its sub-models
    warpdem.engine.solver      SolverDEM
    warpdem.engine.timestep    rayleigh_time, hertz_time, choose_dt
    warpdem.engine.simulation  Simulation (drives the solver, output, checks)
"""
