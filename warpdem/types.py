"""The data contract of the engine: Model (static), State (time-varying), Contacts, Control.

Array shapes use nc = clump capacity, ns = sphere count (all sub-spheres of all clumps),
nm = material count, nw = wall count, K = neighbour slots per sphere. Positions [m],
velocities [m/s], angular velocities [rad/s] in the world frame, forces [N], torques [N m].
Quaternions follow Warp's (x, y, z, w) order and rotate body (principal) frame -> world.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import warp as wp

# Wall geometry kinds (WallData.kind).
WALL_PLANE = wp.constant(0)
WALL_RECTANGLE = wp.constant(1)
WALL_CYLINDER = wp.constant(2)
WALL_DISC = wp.constant(3)
WALL_MESH = wp.constant(4)

# Prescribed wall motion kinds (WallData.motion).
MOTION_STATIC = wp.constant(0)
MOTION_TRANSLATION = wp.constant(1)
MOTION_ROTATION = wp.constant(2)
MOTION_TILT_RAMP = wp.constant(3)

# The walls near each sphere, found at each neighbour-list rebuild (build_wall_list): sphere i's
# entry is wall_near[i * WALL_LIST_STRIDE : (i + 1) * WALL_LIST_STRIDE] = (count, wall indices in
# ascending order); count -1 means "evaluate every wall" (more than WALL_NEAR_SLOTS near, or no
# list built yet, e.g. after a checkpoint restore).
WALL_NEAR_SLOTS = 8
WALL_LIST_STRIDE = wp.constant(WALL_NEAR_SLOTS + 1)


@wp.struct
class SphereRecord:
    """What a contact partner's sphere read needs, packed (one cache line holds 2.7 of them):
    the one-thread fused steps copy it from the model and state at a launch's first step and the
    integration keeps it current (SolverDEM.step_many; tools/PERFORMANCE.md entries 55-56).
    position [m], radius [m], owning clump, material index."""

    position: wp.vec3
    radius: float
    clump: wp.int32
    material: wp.int32


@wp.struct
class ClumpRecord:
    """What a touching partner's clump read needs, packed (60 B): position [m], velocity [m/s],
    angular velocity [rad/s] (world), principal inertia [kg m^2], mass [kg], the previous step's
    contact count (the rolling guard's share) and the active flag."""

    position: wp.vec3
    velocity: wp.vec3
    angular_velocity: wp.vec3
    inertia: wp.vec3
    mass: float
    contact_count: wp.int32
    active: wp.int32


@wp.struct
class WallData:
    """One wall in its reference pose, plus its prescribed motion.

    Geometry (reference pose, world frame):
      plane:     origin on the plane, normal = unit normal pointing to the particle side.
      rectangle: origin = centre, normal, axis_u = first in-plane axis, half_extent = (a, b).
      cylinder:  origin = centre of the bottom circle, normal = axis (unit), radius, height;
                 the inner (and outer) lateral surface, zero thickness.
      disc:      origin = centre, normal, radius.
      mesh:      mesh = wp.Mesh id with vertices in the wall's reference frame (world at t = 0).
    Motion: displacement(t) and rotation(t) about `pivot`, active for t in [t_start, t_end]:
      translation: velocity [m/s];  rotation: axis (unit), rate [rad/s];
      tilt ramp: rotation about axis through pivot at rate [rad/s] up to max_angle [rad].
    """

    kind: int
    material: int
    origin: wp.vec3
    normal: wp.vec3
    axis_u: wp.vec3
    half_extent: wp.vec2
    radius: float
    height: float
    mesh: wp.uint64
    motion: int
    velocity: wp.vec3
    pivot: wp.vec3
    axis: wp.vec3
    rate: float
    max_angle: float
    t_start: float
    t_end: float


# ------------------------------------------------------------------ what the kernels take
# Each kernel argument group is one struct: the model's bodies, the pair table, a state, the
# contacts, the walls. A new per-pair parameter is a PairTable field plus the sub-model that
# reads it.


@wp.struct
class Bodies:
    """The model's per-clump and per-sphere arrays (Model.bodies()); shapes as in Model."""

    clump_mass: wp.array(dtype=float)
    clump_inertia: wp.array(dtype=wp.vec3)
    clump_sphere_start: wp.array(dtype=wp.int32)
    clump_sphere_count: wp.array(dtype=wp.int32)
    sphere_clump: wp.array(dtype=wp.int32)
    sphere_offset: wp.array(dtype=wp.vec3)
    sphere_radius: wp.array(dtype=float)
    sphere_material: wp.array(dtype=wp.int32)
    clump_count: int
    sphere_count: int
    gravity: wp.vec3


@wp.struct
class PairTable:
    """Per material pair (a, b) at a * material_count + b (Model.pair_table()): effective moduli
    e_star, g_star [Pa], damping ratio beta (<= 0), friction mu_s, rolling friction mu_r,
    SJKR cohesion energy density [J/m^3]."""

    material_count: int
    e_star: wp.array(dtype=float)
    g_star: wp.array(dtype=float)
    beta: wp.array(dtype=float)
    mu_s: wp.array(dtype=float)
    mu_r: wp.array(dtype=float)
    cohesion: wp.array(dtype=float)


@wp.struct
class BodyState:
    """A State's arrays (State.arrays()); the loads are the contact loads evaluated at it."""

    position: wp.array(dtype=wp.vec3)
    orientation: wp.array(dtype=wp.quat)
    velocity: wp.array(dtype=wp.vec3)
    angular_velocity: wp.array(dtype=wp.vec3)
    active: wp.array(dtype=wp.int32)
    sphere_position: wp.array(dtype=wp.vec3)
    sphere_force: wp.array(dtype=wp.vec3)
    sphere_torque: wp.array(dtype=wp.vec3)
    sphere_contact_count: wp.array(dtype=wp.int32)


@wp.struct
class ContactArrays:
    """Contacts as the kernels read it: its current list, histories and what is derived from the
    list (lower_count, wall_near); half_skin [m] the displacement that calls for a rebuild."""

    slots: int
    half_skin: float
    neighbour_count: wp.array(dtype=wp.int32)
    neighbour_index: wp.array(dtype=wp.int32)
    lower_count: wp.array(dtype=wp.int32)
    shear: wp.array(dtype=wp.vec3)
    roll: wp.array(dtype=wp.vec3)
    wall_shear: wp.array(dtype=wp.vec3)
    wall_roll: wp.array(dtype=wp.vec3)
    wall_near: wp.array(dtype=wp.int32)
    reference_position: wp.array(dtype=wp.vec3)
    rebuild_flag: wp.array(dtype=wp.int32)
    clump_contact_count: wp.array(dtype=wp.int32)


@wp.struct
class StepClock:
    """The clock and stop rule of the steps between two neighbour-list rebuilds, kept on the
    device so that those steps run without the host (a graph on the GPU): each array holds one
    value. The host sets them before the steps (kernels_step.start_steps) and reads `steps`
    after; every step's kernels do nothing once `go` is 0."""

    time: wp.array(dtype=wp.float64)       # [s] the time of the state the next step starts from
    built_at: wp.array(dtype=wp.float64)   # [s] the time of the last rebuild
    budget: wp.array(dtype=wp.float64)     # [s] how long after it a moving wall's lists hold (inf: always)
    steps: wp.array(dtype=wp.int32)        # steps taken since start_steps
    wanted: wp.array(dtype=wp.int32)       # steps asked for
    go: wp.array(dtype=wp.int32)           # 1 while the steps go on: the loop's condition


@wp.struct
class WallSet:
    """The walls: `reference` as built (with their motion), `posed` the array the contact law
    reads (the reference itself when no wall moves, else each moving wall posed at the step's
    time); count walls, moving != 0 when any wall but a mesh moves."""

    reference: wp.array(dtype=WallData)
    posed: wp.array(dtype=WallData)
    count: int
    moving: int


@wp.struct
class Loads:
    """Where contact loads are summed into: `copies` buffers of `stride` spheres each (one per
    host thread; buffer k holds the spheres [bounds[2k], bounds[2k + 1])), or one buffer (a
    state's own loads, copies 1)."""

    force: wp.array(dtype=wp.vec3)
    torque: wp.array(dtype=wp.vec3)
    count: wp.array(dtype=wp.int32)
    copies: int
    stride: int
    bounds: wp.array(dtype=wp.int32)


@wp.struct
class PartnerRecords:
    """Each sphere's and clump's record (SphereRecord, ClumpRecord), read for contact partners
    instead of the arrays: what the CPU's fused steps keep current."""

    spheres: wp.array(dtype=SphereRecord)
    clumps: wp.array(dtype=ClumpRecord)


@dataclass
class Model:
    """Static description of a DEM system (built by warpdem.engine.builder.ModelBuilder).

    Attributes:
        device: Warp device the arrays live on.
        clump_capacity: nc, clumps allocated (inactive ones are not simulated).
        sphere_count: ns.
        clump_mass: (nc,) float32 [kg].
        clump_inertia: (nc,) vec3 principal moments [kg m^2].
        clump_sphere_start, clump_sphere_count: (nc,) int32, the clump's spheres are contiguous.
        clump_type: (nc,) int32 particle-type index (names in type_names).
        sphere_clump: (ns,) int32 owning clump.
        sphere_offset: (ns,) vec3 [m] sphere centre in the clump's principal frame.
        sphere_radius: (ns,) float32 [m].
        sphere_material: (ns,) int32 material index.
        material_count: nm.
        pair_e_star, pair_g_star: (nm*nm,) float32 effective moduli [Pa].
        pair_beta: (nm*nm,) float32 damping ratio (<= 0).
        pair_mu_s, pair_mu_r: (nm*nm,) float32 static and rolling friction.
        pair_cohesion: (nm*nm,) float32 SJKR energy density [J/m^3].
        walls: (nw,) WallData.
        gravity: vec3 [m/s^2].
        max_radius: [m] largest sphere radius.
        type_names: particle type names.
        host: NumPy copies of the static arrays (for output and analysis).
    """

    device: str
    clump_capacity: int
    sphere_count: int
    clump_mass: wp.array
    clump_inertia: wp.array
    clump_sphere_start: wp.array
    clump_sphere_count: wp.array
    clump_type: wp.array
    sphere_clump: wp.array
    sphere_offset: wp.array
    sphere_radius: wp.array
    sphere_material: wp.array
    material_count: int
    pair_e_star: wp.array
    pair_g_star: wp.array
    pair_beta: wp.array
    pair_mu_s: wp.array
    pair_mu_r: wp.array
    pair_cohesion: wp.array
    walls: wp.array
    wall_count: int
    gravity: wp.vec3
    max_radius: float
    min_radius: float
    type_names: list[str]
    materials: object  # warpdem.engine.materials.MaterialTable
    wall_specs: list = field(default_factory=list)  # warpdem.engine.walls.* as built
    meshes: list = field(default_factory=list)  # keeps wp.Mesh objects alive
    host: dict = field(default_factory=dict)

    def bodies(self) -> Bodies:
        """The per-clump and per-sphere arrays as one kernel argument."""
        b = Bodies()
        for name in ("clump_mass", "clump_inertia", "clump_sphere_start", "clump_sphere_count", "sphere_clump",
                     "sphere_offset", "sphere_radius", "sphere_material"):
            setattr(b, name, getattr(self, name))
        b.clump_count = self.clump_capacity
        b.sphere_count = self.sphere_count
        b.gravity = self.gravity
        return b

    def pair_table(self) -> PairTable:
        """The per-pair contact properties as one kernel argument."""
        t = PairTable()
        t.material_count = self.material_count
        for name in ("e_star", "g_star", "beta", "mu_s", "mu_r", "cohesion"):
            setattr(t, name, getattr(self, "pair_" + name))
        return t

    def state(self) -> "State":
        """A new State holding the builder's initial conditions."""
        h = self.host
        d = self.device
        return State(
            clump_position=wp.array(h["clump_position"], dtype=wp.vec3, device=d),
            clump_orientation=wp.array(h["clump_orientation"], dtype=wp.quat, device=d),
            clump_velocity=wp.array(h["clump_velocity"], dtype=wp.vec3, device=d),
            clump_angular_velocity=wp.array(h["clump_angular_velocity"], dtype=wp.vec3, device=d),
            clump_active=wp.array(h["clump_active"], dtype=wp.int32, device=d),
            sphere_position=wp.zeros(self.sphere_count, dtype=wp.vec3, device=d),
            sphere_force=wp.zeros(self.sphere_count, dtype=wp.vec3, device=d),
            sphere_torque=wp.zeros(self.sphere_count, dtype=wp.vec3, device=d),
            sphere_contact_count=wp.zeros(self.sphere_count, dtype=wp.int32, device=d),
            time=0.0,
        )


@dataclass
class State:
    """Time-varying state.

    Attributes:
        clump_position: (nc,) vec3 [m] centre of mass.
        clump_orientation: (nc,) quat body (principal) -> world.
        clump_velocity: (nc,) vec3 [m/s].
        clump_angular_velocity: (nc,) vec3 [rad/s], world frame.
        clump_active: (nc,) int32, 1 when the clump takes part in the simulation.
        sphere_position: (ns,) vec3 [m] world sphere centres (derived from the clump pose).
        sphere_force, sphere_torque: (ns,) vec3 contact force on each sphere and its torque
            about the owning clump's centre of mass (including rolling resistance).
        sphere_contact_count: (ns,) int32 contacts (overlap > 0) of each sphere, walls included.
        time: [s] simulation time.
    """

    clump_position: wp.array
    clump_orientation: wp.array
    clump_velocity: wp.array
    clump_angular_velocity: wp.array
    clump_active: wp.array
    sphere_position: wp.array
    sphere_force: wp.array
    sphere_torque: wp.array
    sphere_contact_count: wp.array
    time: float = 0.0

    def arrays(self) -> BodyState:
        """The arrays as one kernel argument."""
        b = BodyState()
        for name in ("position", "orientation", "velocity", "angular_velocity", "active"):
            setattr(b, name, getattr(self, "clump_" + name))
        for name in ("sphere_position", "sphere_force", "sphere_torque", "sphere_contact_count"):
            setattr(b, name, getattr(self, name))
        return b

    def numpy(self) -> dict[str, np.ndarray]:
        """Host copies of the arrays (for output and analysis). Copies, not views: on the CPU
        device wp.array.numpy() shares the state's memory, which later steps overwrite."""
        return {
            "clump_position": self.clump_position.numpy().copy(),
            "clump_orientation": self.clump_orientation.numpy().copy(),
            "clump_velocity": self.clump_velocity.numpy().copy(),
            "clump_angular_velocity": self.clump_angular_velocity.numpy().copy(),
            "clump_active": self.clump_active.numpy().copy(),
            "sphere_position": self.sphere_position.numpy().copy(),
            "sphere_contact_count": self.sphere_contact_count.numpy().copy(),
        }

    def assign(self, other: "State"):
        """Copy another state's arrays into this one."""
        for name in ("clump_position", "clump_orientation", "clump_velocity",
                     "clump_angular_velocity", "clump_active", "sphere_position"):
            wp.copy(getattr(self, name), getattr(other, name))
        self.time = other.time


@dataclass
class Contacts:
    """Neighbour list with per-contact history (survives list rebuilds).

    Attributes:
        slots: K, neighbour slots per sphere.
        skin: [m] Verlet skin; the list holds pairs closer than r_i + r_j + skin.
        neighbour_count: (ns,) int32.
        neighbour_index: (ns*K,) int32 partner sphere of slot k of sphere i at i*K + k,
            sorted ascending so force sums are order-independent of the broadphase. A solver
            that scatters (one CPU thread) lists only partners j > i (a half list); one that
            gathers lists both sides. The history of a pair is kept by its lower sphere.
        shear: (ns*K,) vec3 [m] accumulated tangential displacement of each pair contact.
        roll: (ns*K,) vec3 the rolling model's history of each pair contact (type C: the spring
            torque on sphere i [N m]; type A and none keep none).
        wall_shear, wall_roll: (ns*nw,) vec3 the same for sphere-wall contacts.
        reference_position: (ns,) vec3 sphere positions at the last rebuild.
        rebuild_flag: (1,) int32 set when a sphere moved more than skin/2.
        overflow: (1,) int32 count of neighbours dropped because K was too small.
        clump_contact_count: (nc,) int32 contacts of each clump at the previous step (the
            type A rolling guard shares its one-step stopping torque among them).
        lower_count: (ns,) int32 the partners j < i at the head of each sorted list (none in a
            half list), derived from the list at each rebuild.
        wall_near: (ns * WALL_LIST_STRIDE,) int32 each sphere's near walls (see
            WALL_LIST_STRIDE), made at each rebuild; -1 ("every wall") until the first.
    """

    slots: int
    skin: float
    neighbour_count: wp.array
    neighbour_index: wp.array
    shear: wp.array
    roll: wp.array
    wall_shear: wp.array
    wall_roll: wp.array
    reference_position: wp.array
    rebuild_flag: wp.array
    overflow: wp.array
    # previous list, kept to carry history across a rebuild
    prev_neighbour_count: wp.array
    prev_neighbour_index: wp.array
    prev_shear: wp.array
    prev_roll: wp.array
    clump_contact_count: wp.array = None
    lower_count: wp.array = None
    wall_near: wp.array = None
    rebuilds: int = 0


@dataclass
class Control:
    """Per-step external inputs (none yet beyond gravity in the model); kept for the Newton-style
    step signature so controllers can be added without changing it."""

    pass
