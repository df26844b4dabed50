"""Bad input is refused with a ConfigError naming the field, the value and the allowed range;
a time step above the stability bound names both numbers; a NaN in the state stops the run with
SimulationDiverged naming the step, the clump and its last finite values."""

import math
import re

import numpy as np
import pytest

from engine_helpers import GLASS, Sim, one_material_table
from warpdem.engine.builder import ModelBuilder
from warpdem.engine.materials import Material, PairProperties
from warpdem.engine.simulation import Simulation
from warpdem.engine.damping import exact_beta
from warpdem.engine.timestep import choose_dt, damping_reduction, hertz_time, rayleigh_time
from warpdem.engine.walls import PlaneWall
from warpdem.errors import ConfigError, SimulationDiverged

R = 0.01


@pytest.mark.parametrize("field, value, allowed", [
    ("restitution", 0.0, "(0.0, 1.0]"),
    ("restitution", 1.5, "(0.0, 1.0]"),
    ("static_friction", -0.1, "[0.0, inf)"),
    ("rolling_friction", -0.2, "[0.0, inf)"),
    ("cohesion_energy_density", -1.0, "[0.0, inf)"),
])
def test_bad_pair_property(field, value, allowed):
    mt = one_material_table("glass", **GLASS)
    props = dict(restitution=0.5, static_friction=0.3)
    props[field] = value
    with pytest.raises(ConfigError) as err:
        mt.set_pair("glass", "glass", PairProperties(**props))
    msg = str(err.value)
    assert f"interaction.glass_glass.{field} = {value!r}" in msg and allowed in msg, msg


@pytest.mark.parametrize("field, value, allowed", [
    ("poisson_ratio", 0.5, "(-1.0, 0.5)"),
    ("poisson_ratio", -1.0, "(-1.0, 0.5)"),
    ("density", 0.0, "(0.0, inf)"),
    ("density", -2800.0, "(0.0, inf)"),
    ("youngs_modulus", -4.8e10, "(0.0, inf)"),
])
def test_bad_material(field, value, allowed):
    props = dict(GLASS)
    props[field] = value
    with pytest.raises(ConfigError) as err:
        Material("glass", **props)
    msg = str(err.value)
    assert f"material.glass.{field} = {value!r}" in msg and allowed in msg, msg


@pytest.mark.parametrize("radius", [0.0, -0.01])
def test_non_positive_radius(radius):
    b = ModelBuilder(one_material_table("glass", **GLASS))
    with pytest.raises(ConfigError) as err:
        b.add_template("rod", [[0, 0, 0], [0.01, 0, 0]], [0.01, radius], "glass")
    msg = str(err.value)
    assert f"shape.rod.radius[1] = {radius!r}" in msg and "(0.0, inf)" in msg, msg
    with pytest.raises(ConfigError) as err:
        b.add_sphere(radius, "glass", (0, 0, 1))
    assert f"radius[0] = {radius!r}" in str(err.value), str(err.value)


def test_sphere_through_a_plane_at_start():
    b = ModelBuilder(one_material_table("glass", **GLASS))
    b.add_sphere(R, "glass", (0.1, 0.2, 0.3))
    b.add_sphere(R, "glass", (0.0, 0.0, 0.004))  # centre 4 mm above the floor, radius 10 mm
    b.add_wall(PlaneWall("glass", name="floor"))
    with pytest.raises(ConfigError) as err:
        b.finalize()
    msg = str(err.value)
    assert "'floor'" in msg and "sphere 1" in msg and "clump 1" in msg and "0.004" in msg, msg


def test_dt_above_the_stability_bound_names_both_numbers():
    b = ModelBuilder(one_material_table("glass", **GLASS))
    b.add_sphere(R, "glass", (0, 0, 2 * R))
    b.add_wall(PlaneWall("glass"))
    model = b.finalize()
    v_max = 10.0
    # independent float64 critical times for glass, R = 1 cm
    g = GLASS["youngs_modulus"] / (2 * (1 + GLASS["poisson_ratio"]))
    t_r = math.pi * R * math.sqrt(GLASS["density"] / g) / (0.1631 * GLASS["poisson_ratio"] + 0.8766)
    m = GLASS["density"] * 4 / 3 * math.pi * R ** 3
    e_star = GLASS["youngs_modulus"] / (2 * (1 - GLASS["poisson_ratio"] ** 2))
    t_h = 2.87 * ((m / 2) ** 2 / ((R / 2) * e_star ** 2 * v_max)) ** 0.2
    assert rayleigh_time(R, GLASS["density"], g, GLASS["poisson_ratio"]) == pytest.approx(t_r, rel=1e-12)
    assert hertz_time(m / 2, R / 2, e_star, v_max) == pytest.approx(t_h, rel=1e-12)
    ok = choose_dt(model, v_max)
    # the fraction 0.2 of the smaller time, lowered for the dashpot of e = 0.5 (restitution_exact)
    zeta = math.sqrt(5 / 6) * abs(exact_beta(0.5))
    assert ok.dt == pytest.approx(0.2 * min(t_r, t_h) * (math.sqrt(1 + zeta ** 2) - zeta), rel=1e-6)
    too_big = 1.5 * min(t_r, t_h)
    with pytest.raises(ConfigError) as err:
        choose_dt(model, v_max, dt=too_big)
    msg = str(err.value)
    numbers = [float(x) for x in re.findall(r"\d+\.\d+e-\d+", msg)]
    assert "timestep.dt" in msg
    assert any(x == pytest.approx(too_big, rel=1e-3) for x in numbers), msg
    assert any(x == pytest.approx(min(t_r, t_h), rel=1e-3) for x in numbers), msg


def nan_model():
    b = ModelBuilder(one_material_table("glass", **GLASS), gravity=(0, 0, -9.81))
    for k in range(3):
        b.add_sphere(R, "glass", (3 * R * k, 0, 2 * R))
    b.add_wall(PlaneWall("glass"))
    return b.finalize()


def test_nan_in_the_state_stops_with_step_clump_and_last_finite_values():
    sim = Sim(nan_model())
    sim.run(1e-6, 5)
    sim.solver.check_finite(sim.state, 5)  # finite: no error
    last_good = {**sim.state.numpy(), "time": sim.time}
    sim.run(1e-6, 2)
    v = sim.state.clump_velocity.numpy()  # a view on the CPU: writes go to the state
    v[2, 1] = np.nan
    with pytest.raises(SimulationDiverged) as err:
        sim.solver.check_finite(sim.state, 7, last_good)
    msg = str(err.value)
    print(msg)
    assert "step 7" in msg and "clump 2" in msg, msg
    last_values = msg.split("last finite values:")[1]
    assert "nan" not in last_values.lower(), msg  # the snapshot is a copy, not a live view


def test_simulation_check_reports_finite_last_values():
    """The Simulation driver keeps its own last-good snapshot between checks; it must be a copy
    of the state, not a view that the next steps overwrite."""
    sim = Simulation(nan_model(), dt=1e-6, check_interval=4)
    sim.step(8)
    v = sim.state.clump_velocity.numpy()
    v[1, 0] = np.inf
    with pytest.raises(SimulationDiverged) as err:
        sim.check()
    msg = str(err.value)
    assert "step 8" in msg and "clump 1" in msg, msg
    last_values = msg.split("last finite values:")[1]
    assert "inf" not in last_values.lower() and "nan" not in last_values.lower(), msg


def test_damping_reduction_is_the_stability_limit_of_the_integrator():
    """The solver's update (v += a(x, v) dt, then x += v dt) of a damped linear contact
    x'' = -w^2 x - 2 zeta w x' is stable while the amplification matrix's spectral radius stays
    <= 1; bisecting for that limit (float64 NumPy) must give h = w dt = 2 damping_reduction."""
    for e in (0.9, 0.5, 0.3, 0.1, 0.05):
        beta = exact_beta(e)
        zeta = math.sqrt(5 / 6) * abs(beta)

        def radius(h):
            m = np.array([[1 - h * h, h * (1 - 2 * zeta * h)], [-h, 1 - 2 * zeta * h]])
            return max(abs(np.linalg.eigvals(m)))

        lo, hi = 1e-6, 2.0
        for _ in range(200):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if radius(mid) <= 1 + 1e-12 else (lo, mid)
        assert lo == pytest.approx(2 * damping_reduction(beta), rel=1e-6), e


def test_a_clump_faster_than_max_speed_stops_the_run_with_a_clear_error():
    """An unstable explicit step shows as clumps flying off at absurd speeds long before the
    numbers overflow (the cylinder lift blew up to 1e4 m/s at a too large step for its damped,
    face-to-face leaf rafts). With max_speed set, the first check that sees a faster clump
    stops the run, naming the speed, the limit, dt and the knob to turn."""
    b = ModelBuilder(one_material_table("glass", **GLASS), gravity=(0, 0, 0))
    b.add_sphere(R, "glass", (0, 0, 0), velocity=(0, 0, 2.0))
    b.add_sphere(R, "glass", (0.1, 0, 0), velocity=(30.0, 0, 0))  # the "exploded" one
    sim = Simulation(b.finalize(), dt=1e-6, check_interval=20, max_speed=10.0)
    with pytest.raises(SimulationDiverged) as err:
        sim.step(1000)
    msg = str(err.value)
    print(msg)
    assert sim.step_count == 20  # the first check
    assert "clump 1 moves at 30 m/s" in msg and "max_speed = 10" in msg and "dt_fraction" in msg
    ok = Simulation(b.finalize(), dt=1e-6, check_interval=20, max_speed=50.0)
    ok.step(100)  # below the limit: runs on
