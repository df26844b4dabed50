from warpdem.engine.solver.solver_dem import SolverDEM

__all__ = ["SolverDEM"]
