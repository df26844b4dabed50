"""SolverDEM: the explicit DEM step, Newton style: step(state_in, state_out, control, contacts, dt)."""

from __future__ import annotations

import inspect
import os
import time as _time

import numpy as np
import warp as wp

from warpdem.engine import storage_order
from warpdem.engine.contact.models import ContactLaw
from warpdem.engine.native import team as kt
from warpdem.engine.native import vector_law as kv
from warpdem.engine.solver import kernels_broadphase as kb
from warpdem.engine.solver import kernels_integrate as ki
from warpdem.engine.solver import kernels_step as ks
from warpdem.engine.solver import kernels_walls as kw
from warpdem.engine.solver.kernels_contact import SlotLoads, contact_funcs
from warpdem.engine.solver.kernels_step import Member, fused_steps_kernel
from warpdem.errors import ConfigError, SimulationDiverged
from warpdem.types import (WALL_MESH, WALL_NEAR_SLOTS, ClumpRecord, ContactArrays, Contacts, Control, Loads, Model,
                           PartnerRecords, SphereRecord, State, StepClock, WallData, WallSet)


def _all_lone_spheres(model: Model) -> bool:
    """Whether every clump of `model` is one sphere at its centre with isotropic inertia (what
    native/lone_spheres.py integrates), its arrays contiguous."""
    if model.clump_capacity == 0 or model.sphere_count != model.clump_capacity:
        return False
    arrays = (model.clump_mass, model.clump_inertia, model.clump_sphere_start, model.clump_sphere_count,
              model.sphere_offset)
    if not all(a.is_contiguous for a in arrays):
        return False
    inertia = model.clump_inertia.numpy()
    return bool((model.clump_sphere_count.numpy() == 1).all() and (model.sphere_offset.numpy() == 0.0).all()
                and (inertia[:, 0] == inertia[:, 1]).all() and (inertia[:, 1] == inertia[:, 2]).all())


def _cpu_native_default() -> bool:
    """SolverDEM's cpu_native where it is not given: WARPDEM_CPU_NATIVE (auto or off)."""
    value = os.environ.get("WARPDEM_CPU_NATIVE", "auto")
    if value not in ("auto", "off"):
        raise ConfigError(f"WARPDEM_CPU_NATIVE = {value!r}: the CPU's native routines; allowed: auto or off")
    return value == "auto"


def _set_scalars(cmd: wp.Launch, values: dict):
    """Set a recorded launch's scalar arguments by name (the kernel's own parameter names, read
    once per kernel): a number packed in place, no search through the arguments."""
    index = _ARG_INDEX.get(cmd.kernel)
    if index is None:
        index = _ARG_INDEX[cmd.kernel] = {n: i for i, n in enumerate(inspect.signature(cmd.kernel.func).parameters)}
    for name, value in values.items():
        if isinstance(value, (int, float)):
            cmd.set_param_at_index_from_ctype(index[name], value)
        else:
            cmd.set_param_at_index(index[name], value)


_ARG_INDEX: dict = {}


def _same(old: tuple, new: tuple) -> bool:
    """Whether a recorded launch's sources are still those: arrays and structs by identity,
    numbers by value."""
    return len(old) == len(new) and all(a is b or (isinstance(a, (int, float, tuple)) and a == b)
                                        for a, b in zip(old, new))


class SolverDEM:
    """Explicit DEM solver for rigid multi-sphere clumps.

    One step is the algorithm of LIGGGHTS' and EDEM's explicit DEM: rebuild the neighbour list
    where a sphere moved half the skin (or a moving wall may have), evaluate the contact loads of
    every pair and wall contact by the composed law (contact/models.py), integrate the clumps
    and place their spheres. Two schedules run that sequence:

    - the GPU's (and the CPU's with `cpu_native` off): a launch per phase, the pairs evaluated
      once per pair into their slots and gathered per sphere (kernels_contact), then integrated
      (kernels_integrate); on the CPU each launch's ranges run on `threads` host threads. The
      sums do not depend on the thread count. The clock and the rebuild decision stay on the
      device (kernels_step.begin_step), so the steps between rebuilds run as one graph: a CUDA
      graph on the GPU, Warp's CPU graph on one host thread.
    - the CPU's with its native layer (engine/native/): up to n steps in one launch per host
      thread (kernels_step), each step the same phases, the pairs' reactions scattered at once
      and the threads handed from phase to phase by spinning barriers. On one thread the same
      bits as the GPU's schedule; on several, each thread sums its loads in its own buffer, so
      the sums are grouped by thread (deterministic for a thread count, equal to one thread's to
      float32 rounding).

    Args:
        model: the static Model.
        law: the composed ContactLaw.
        skin: [m] Verlet skin; None = 0.4 x the smallest sphere radius.
        slots: neighbour slots per sphere (K); overflow is reported, never silent.
        threads: CPU host threads (Warp's CPU launches release the GIL, so ranges run at once).
        sphere_orientation: integrate the orientation of lone spheres (clumps of one sphere at
            their centre). Nothing in the dynamics reads it (their contacts, inertia and
            placement do not depend on it) and LIGGGHTS' `atom_style sphere` has none; False
            keeps it as created and saves its update. Every other output is the same bits.
        cpu_native: the CPU's native layer (engine/native/): None from the environment variable
            WARPDEM_CPU_NATIVE (auto, the default, or off); False runs the GPU's schedule.

    Attributes a user may change between steps:
        profile: time the neighbour-list rebuilds and the steps into `timings` [s]
            (synchronising after each).
        mask_moving_walls: list moving walls per sphere like static ones, rebuilding before any
            can have moved half the skin (False: every sphere evaluates every moving wall; the
            same bits).
    """

    #: the dense cell list costs O(cells) per rebuild (clearing and scanning the table): a box
    #: with more cells than DENSE_CELLS_PER_SPHERE per active sphere (plus DENSE_CELLS_MIN), or
    #: more than MAX_DENSE_CELLS, uses the hash grid instead (a few particles spread over a long
    #: incline rebuilt every 15 steps)
    MAX_DENSE_CELLS = 1 << 24
    DENSE_CELLS_PER_SPHERE = 8
    DENSE_CELLS_MIN = 4096

    def __init__(self, model: Model, law: ContactLaw | None = None, *, skin: float | None = None,
                 slots: int = 24, threads: int = 1, sphere_orientation: bool = True, cpu_native: bool | None = None):
        if cpu_native is None:
            cpu_native = _cpu_native_default()
        self.model = model
        self.law = law or ContactLaw()
        self.skin = float(0.4 * model.min_radius if skin is None else skin)
        if self.skin <= 0:
            raise ConfigError(f"solver.skin = {self.skin} must be > 0")
        if slots < 1:
            raise ConfigError(f"solver.slots = {slots} must be >= 1")
        if threads < 1:
            raise ConfigError(f"solver.threads = {threads} must be >= 1")
        self.slots = int(slots)
        self.sphere_orientation = bool(sphere_orientation)
        self._cpu = wp.get_device(model.device).is_cpu
        self.threads = int(threads) if self._cpu else 1
        self.native = bool(cpu_native) and self._cpu
        self._funcs = contact_funcs(self.law)
        ns, nc, d = model.sphere_count, model.clump_capacity, model.device
        # a team of `threads` members where each gets two spheres at least
        self._members = self.threads if ns >= 2 * self.threads else 1
        # the CPU's fused steps, where the native layer is on: on a team of spinning threads,
        # which on shared cores would wait for each other for whole time slices (more threads
        # than CPUs: the GPU's schedule on a pool instead)
        self._fused = self.native and (self._members == 1 or self.threads <= (os.cpu_count() or 1))
        # the storage: the per-clump and per-sphere arrays in the order the clumps are stored,
        # the model's own until the first reorder (which permutes copies: the Model stays as
        # built); `host` their NumPy copies; `walls` the wall array (set_walls replaces it)
        self._bodies = model.bodies()
        self.host = model.host
        self.walls = model.walls
        self.wall_specs = list(model.wall_specs)
        self._pairs = model.pair_table()
        copies = self._members if self._fused else 1
        # buffer k of the loads holds the spheres [bounds[2k], bounds[2k + 1]) (_update_load_bounds)
        self._load_bounds = wp.array(np.tile(np.array([0, ns], dtype=np.int32), copies), dtype=wp.int32, device=d)
        if self._fused:
            self._records = PartnerRecords()
            self._records.spheres = wp.zeros(max(ns, 1), dtype=SphereRecord, device=d)
            self._records.clumps = wp.zeros(max(nc, 1), dtype=ClumpRecord, device=d)
            capacity = kv.scratch_capacity(self.slots) if kv.supports(self.law) else 0
            self._scratch = [kv.make_scratch(capacity, d) for _ in range(self._members)]
            self._all_lone = _all_lone_spheres(model)
            if self._members > 1:
                # each member's buffer (a view of buffer t), and all of them as the loads to sum
                buffers = Loads()
                buffers.force, buffers.torque = (wp.zeros(ns * copies, dtype=wp.vec3, device=d) for _ in range(2))
                buffers.count = wp.zeros(ns * copies, dtype=wp.int32, device=d)
                buffers.copies, buffers.stride, buffers.bounds = copies, ns, self._load_bounds
                self._thread_buffers = buffers
                self._thread_views = []
                for t in range(copies):
                    v = Loads()
                    v.force, v.torque, v.count = (a[t * ns:(t + 1) * ns] for a in
                                                  (buffers.force, buffers.torque, buffers.count))
                    v.copies, v.stride, v.bounds = 1, ns, self._load_bounds
                    self._thread_views.append(v)
                self._work = wp.zeros(ns, dtype=wp.int64, device=d)   # (scatter_work)
        else:
            # full lists; the pair kernel's results per slot, plus one never written zero slot
            # (index ns * K) that the reverse of a slot without a partner slot points to
            nk = ns * self.slots
            self._slot_loads = SlotLoads()
            for name, dtype in (("force", wp.vec3), ("torque_i", wp.vec3), ("torque_j", wp.vec3),
                                ("touch", wp.int32)):
                setattr(self._slot_loads, name, wp.zeros(nk + 1, dtype=dtype, device=d))
            self._slot_loads.reverse = wp.full(max(nk, 1), nk, dtype=wp.int32, device=d)
            self._no_records = PartnerRecords()
            self._no_records.spheres = wp.zeros(1, dtype=SphereRecord, device=d)
            self._no_records.clumps = wp.zeros(1, dtype=ClumpRecord, device=d)
            self._clock = StepClock()
            for name in ("time", "built_at", "budget"):
                setattr(self._clock, name, wp.zeros(1, dtype=wp.float64, device=d))
            for name in ("steps", "wanted", "go"):
                setattr(self._clock, name, wp.zeros(1, dtype=wp.int32, device=d))
            # the steps as a graph, replayed from the host (several CPU threads launch each
            # phase's ranges from the host instead; a GPU without conditional graph nodes, CUDA
            # < 12.4, runs the same loop reading the clock's `go` after each step)
            self._graphs = self.threads == 1 if self._cpu else wp.is_conditional_graph_supported()
        self._cuts = None   # per member: (zero range, sphere range, clump range), set at each rebuild
        self._sync = wp.zeros(kt.sync_size(self.threads - 1), dtype=wp.int32, device=d)
        self._steps_done = wp.zeros(max(self.threads, 1), dtype=wp.int32, device=d)
        self._team = None
        self._pool = None
        # spinning threads on shared cores wait for each other for whole time slices: more
        # threads than CPUs use the pool
        self._team_wanted = self._fused and self._members > 1
        self._cell = 2.0 * model.max_radius + self.skin
        # the CPU's dense cell list (_bin), grown as needed, and the GPU's hash grid (_hash_grid)
        self._cell_start = self._cell_fill = None
        self._sorted_sphere = wp.zeros(max(ns, 1), dtype=wp.int32, device=d)
        self._no_cells = wp.zeros(1, dtype=wp.int32, device=d)   # the hash grid's stand-in
        self._grid = None
        self._walls = None          # (model.walls, its WallSet, each member's WallSet)
        self._posed_at = None       # the time the phase schedule's walls were posed at
        self._walls_at_build = None
        self.mask_moving_walls = True
        self._wall_budget = None    # simulated time a rebuild's wall lists stay valid (None: unmasked)
        self._moving_walls = (None, [])   # (the wall array they were read from, their motion fields)
        self._built_at = 0.0
        self._rebuild_pending = True
        self._contact_structs = []   # [(contacts' arrays, their ContactArrays)]
        self._state_structs: dict = {}
        self._launches: dict = {}
        # the state the last step advanced into: its half-skin check is done (by the integration)
        self._checked_state = None
        self.timings = {"broadphase": 0.0, "steps": 0.0}
        self.profile = False
        self._bad = wp.zeros(1, dtype=wp.int32, device=d)

    @property
    def storage_slabs(self) -> bool:
        """Whether the storage is cut into ranges, one per host thread, each with its own load
        buffer (the CPU's team): the cell order then lays it out in slabs across the smallest
        cross-section (storage_order.cell_order). The other schedules keep the one order, whose
        sums do not depend on the thread count."""
        return self._team_wanted

    @property
    def cell(self) -> float:
        """[m] the neighbour search's cell edge: the largest sphere's diameter plus the skin."""
        return self._cell

    def close(self):
        """Stop the host threads (pool and team); the solver can still step afterwards (they
        are made again on demand)."""
        if self._team is not None:
            self._team.close()
            self._team = None
        if self._pool is not None:
            self._pool.shutdown(wait=False)
            self._pool = None

    def __del__(self):
        try:
            self.close()
        except Exception:  # noqa: BLE001 - interpreter shutdown
            pass

    # ------------------------------------------------------------------ the step
    def step(self, state_in: State, state_out: State, control: Control | None, contacts: Contacts, dt: float):
        """Advance state_in by dt into state_out (sphere positions of state_in must be current)."""
        self.step_many(state_in, state_out, control, contacts, dt, 1)

    def step_many(self, state_a: State, state_b: State, control: Control | None, contacts: Contacts,
                  dt: float, n: int) -> int:
        """Up to n steps of dt, the states ping-ponging (a -> b -> a ...); returns the number
        taken, k >= 1 for n >= 1 (fewer than n where a neighbour-list rebuild is due: call again).
        The newest state is then state_b when k is odd, else state_a. The same bits as k calls
        of step()."""
        if n <= 0:
            return 0
        if state_b.clump_active is not state_a.clump_active:
            n = 1   # (the steps read the active flags of the state they start from)
        t0 = _time.perf_counter()
        self._maybe_rebuild(state_a, contacts)                           # neighbour list
        if self.profile:
            wp.synchronize_device(self.model.device)
            t1 = _time.perf_counter()
            self.timings["broadphase"] += t1 - t0
        if self._fused:
            k = self._fused_steps(state_a, state_b, contacts, dt, n)    # loads + integration, k steps
        else:
            k = self._plain_steps(state_a, state_b, contacts, dt, n)    # the same, a launch per phase
        if state_b.clump_active is not state_a.clump_active:
            wp.copy(state_b.clump_active, state_a.clump_active)
        if self.profile:
            wp.synchronize_device(self.model.device)
            self.timings["steps"] += _time.perf_counter() - t1
        pair = (state_a, state_b)
        for i in range(k):   # the clocks, as k calls of step() advance them
            pair[(i + 1) % 2].time = pair[i % 2].time + dt
        self._checked_state = pair[k % 2]
        return k

    # ------------------------------------------------------------------ kernel arguments
    def _state(self, state: State):
        """`state`'s BodyState, made again when one of its arrays was replaced."""
        arrays = (state.clump_position, state.clump_orientation, state.clump_velocity, state.clump_angular_velocity,
                  state.clump_active, state.sphere_position, state.sphere_force, state.sphere_torque,
                  state.sphere_contact_count)
        hit = self._state_structs.get(id(state))
        if hit is None or hit[0] is not state or not _same(hit[1], arrays):
            hit = (state, arrays, state.arrays())
            self._state_structs.pop(id(state), None)
            self._state_structs[id(state)] = hit
            while len(self._state_structs) > 8:   # (a simulation steps two states: keep a few)
                self._state_structs.pop(next(iter(self._state_structs)))
        return hit[2]

    def _contacts(self, c: Contacts) -> ContactArrays:
        """`c`'s ContactArrays (its current list: the arrays swap at each rebuild)."""
        arrays = (c.neighbour_count, c.neighbour_index, c.shear, c.roll, c.wall_shear, c.wall_roll,
                  c.reference_position, c.rebuild_flag, c.clump_contact_count, c.lower_count, c.wall_near)
        for kept, struct in self._contact_structs:   # (two sets: the lists swap at each rebuild)
            if _same(kept, arrays):
                return struct
        s = ContactArrays()
        s.slots = self.slots
        s.half_skin = 0.5 * self.skin
        (s.neighbour_count, s.neighbour_index, s.shear, s.roll, s.wall_shear, s.wall_roll, s.reference_position,
         s.rebuild_flag, s.clump_contact_count, s.lower_count, s.wall_near) = arrays
        self._contact_structs = [(arrays, s)] + self._contact_structs[:3]
        return s

    def _wall_sets(self) -> tuple:
        """(the WallSet the GPU's schedule reads, each team member's WallSet): the model's walls,
        and where a wall (other than a mesh, which moves by its contact frame) moves, a copy of
        them for each to pose at each step's time. Made again when the wall array is replaced."""
        m = self.model
        if self._walls is None or self._walls[0] is not self.walls:
            host = self.walls.numpy()[: m.wall_count]   # (a model without walls keeps one unused entry)
            moving = int(bool(len(host)) and bool(((host["motion"] != 0) & (host["kind"] != WALL_MESH)).any()))

            def wall_set():
                s = WallSet()
                s.reference = self.walls
                s.posed = wp.zeros(self.walls.shape[0], dtype=WallData, device=m.device) if moving else self.walls
                s.count = m.wall_count
                s.moving = moving
                return s

            self._walls = (self.walls, wall_set(), [wall_set() for _ in range(self._members)])
            self._posed_at = None
        return self._walls[1], self._walls[2]

    def _posed_walls(self, time: float) -> WallSet:
        """The GPU schedule's WallSet with its moving walls posed at `time` (once per step)."""
        walls = self._wall_sets()[0]
        if walls.moving and self._posed_at != time:
            cmd = self._recorded("pose_walls", (walls,), lambda: wp.launch(
                kw.pose_walls, walls.count, inputs=[walls.reference, float(time)], outputs=[walls.posed],
                device=self.model.device, record_cmd=True))
            _set_scalars(cmd, {"time": float(time)})
            cmd.launch()
            self._posed_at = time
        return walls

    def _stop_budget(self) -> float:
        """[s] the steps' stop rule's wall budget (kernels_step.rebuild_due): inf where the moving
        walls are listed unmasked (no budget to keep)."""
        return float("inf") if self._wall_budget is None else float(self._wall_budget)

    def _recorded(self, site, sources: tuple, make):
        """A recorded launch (wp.Launch, or a captured wp.Graph) for `site` and its sources (the
        arrays and structs behind its arguments), replayed while they stay the same; make()
        records it otherwise. A few are kept per site (the states ping-pong)."""
        kept = self._launches.setdefault(site, [])
        for old, cmd in kept:
            if _same(old, sources):
                return cmd
        cmd = make()
        kept.insert(0, (sources, cmd))
        del kept[4:]
        return cmd

    # ------------------------------------------------------------------ the GPU's schedule
    def _block(self, n: int) -> int:
        """Items per launch thread: a CPU launch runs its threads one after another and copies
        every kernel argument per thread, so one thread takes the whole range; a GPU one item."""
        return max(n, 1) if self._cpu else 1

    def _tasks(self, n: int) -> int:
        return -(-n // self._block(n))

    def _plain_steps(self, state_a: State, state_b: State, contacts: Contacts, dt: float, n: int) -> int:
        """Up to n steps, the states ping-ponging: the clock is set once, then two steps (a -> b,
        b -> a) at a time while its `go` holds, each step stopped on the device before a step
        the host would not take (kernels_step.begin_step). The loop runs as a graph where one
        was captured for these states, contacts and dt; the first time eagerly (which also
        loads the kernels), then it is captured. The host reads back the steps taken."""
        m = self.model
        cmd = self._recorded("start_steps", (), lambda: wp.launch(
            ks.start_steps, 1, inputs=[self._clock, 0.0, 0, 0.0, 0.0], device=m.device, record_cmd=True))
        _set_scalars(cmd, {"t0": float(state_a.time), "wanted": int(n), "built_at": float(self._built_at),
                           "budget": self._stop_budget()})
        cmd.launch()

        def two_steps():
            self._plain_step(state_a, state_b, contacts, dt)
            self._plain_step(state_b, state_a, contacts, dt)

        sources = (self._state(state_a), self._state(state_b), self._contacts(contacts), self._wall_sets()[0],
                   float(dt))
        graph = next((g for old, g in self._launches.get("steps", []) if _same(old, sources)), None)
        if graph is not None:
            wp.capture_launch(graph)
        else:
            wp.capture_while(self._clock.go, two_steps)
            if self._graphs:
                self._recorded("steps", sources, lambda: self._capture(two_steps))
        self._posed_at = None   # (the steps posed the walls on the device)
        return int(self._clock.steps.numpy()[0])

    def _capture(self, body) -> wp.Graph:
        """The loop `while clock.go: body()` as a graph (recorded, not run)."""
        with wp.ScopedCapture(device=self.model.device) as capture:
            wp.capture_while(self._clock.go, body)
        return capture.graph

    def _plain_step(self, state_in: State, state_out: State, contacts: Contacts, dt: float):
        """One step of the GPU's schedule: stop or pose the walls, each pair once into its slot,
        each sphere's slots and walls gathered, the clumps integrated, the clock advanced."""
        m = self.model
        a, b, c = self._state(state_in), self._state(state_out), self._contacts(contacts)
        walls = self._wall_sets()[0]
        clock, f, ns = self._clock, self._funcs, m.sphere_count
        loads = self._own_loads(a)

        def pairs(lo, hi):
            return self._recorded(("pairs", lo, hi), (a, c), lambda: wp.launch(
                f.pair_forces, self._tasks(hi - lo), inputs=[self._bodies, self._pairs, a, c, clock, float(dt), lo, hi,
                                                             self._block(hi - lo), self._slot_loads],
                device=m.device, record_cmd=True))

        def gather(lo, hi):
            return self._recorded(("gather", lo, hi), (a, c, walls), lambda: wp.launch(
                f.gather_forces, self._tasks(hi - lo),
                inputs=[self._bodies, self._pairs, walls, a, c, clock, float(dt), lo, hi, self._block(hi - lo),
                        self._slot_loads], device=m.device, record_cmd=True))

        def integrate(lo, hi):
            return self._recorded(("integrate", lo, hi), (a, b, c), lambda: wp.launch(
                ki.integrate_clumps, self._tasks(hi - lo),
                inputs=[self._bodies, a, loads, clock, float(dt), lo, hi, self._block(hi - lo), c, b,
                        int(self.sphere_orientation), self._no_records], device=m.device, record_cmd=True))

        self._recorded(("begin_step",), (c, walls), lambda: wp.launch(
            ks.begin_step, 1, inputs=[clock, c, walls], device=m.device, record_cmd=True)).launch()
        # every pair's slot is written before any sphere gathers
        self._split([(cmd, {"dt": float(dt)}) for cmd in self._ranges(pairs, ns)])
        self._split([(cmd, {"dt": float(dt)}) for cmd in self._ranges(gather, ns)])
        self._split([(cmd, {"dt": float(dt)}) for cmd in self._ranges(integrate, m.clump_capacity)])
        end = self._recorded(("end_step",), (), lambda: wp.launch(
            ks.end_step, 1, inputs=[clock, 0.0], device=m.device, record_cmd=True))
        _set_scalars(end, {"dt64": float(dt)})
        end.launch()

    def _own_loads(self, st) -> Loads:
        """A state's own loads as one buffer."""
        loads = Loads()
        loads.force, loads.torque, loads.count = st.sphere_force, st.sphere_torque, st.sphere_contact_count
        loads.copies = 1
        loads.stride = self.model.sphere_count
        loads.bounds = self._load_bounds
        return loads

    def _bounds(self, n: int) -> list:
        """The threads' ranges [lo, hi) of [0, n): equal ones, each of two items at least."""
        threads = self.threads if n >= 2 * self.threads else 1
        cuts = np.linspace(0, n, threads + 1).astype(int)
        return [(int(cuts[t]), int(cuts[t + 1])) for t in range(threads)]

    def _ranges(self, record, n: int) -> list:
        """record(lo, hi) for the threads' ranges of [0, n)."""
        return [record(lo, hi) for lo, hi in self._bounds(n)]

    def _split(self, launches, team: bool = False):
        """Run the launches [(wp.Launch, {scalar argument: value})] at once: the first on this
        thread, the others on the host-thread team (`team`: kernels with the team's arguments)
        or on a persistent pool (Warp's CPU launch releases the GIL)."""
        for cmd, scalars in launches:
            _set_scalars(cmd, scalars)
        if len(launches) == 1:
            launches[0][0].launch()
            return
        if team and self._team_wanted:
            self._run_team([cmd for cmd, _ in launches])
            return
        if self._pool is None:
            from concurrent.futures import ThreadPoolExecutor

            self._pool = ThreadPoolExecutor(max_workers=self.threads - 1, thread_name_prefix="warpdem-solver")
        futures = [self._pool.submit(cmd.launch) for cmd, _ in launches[1:]]
        launches[0][0].launch()
        for f in futures:
            f.result()

    def _run_team(self, cmds):
        """cmds[t].launch() for each member t at once on the team: team kernels, whose epoch and
        role are set here; cmds[0] runs on this thread."""
        if self._team is None:
            self._team = kt.HostTeam(self.threads - 1, self.model.device, sync=self._sync)
        epoch = self._team.next_epoch()
        for t, cmd in enumerate(cmds):
            _set_scalars(cmd, {"sync_epoch": epoch, "sync_role": kt.ROLE_MAIN + t})
        self._team.run_phase(epoch, [cmd.launch for cmd in cmds[1:]], cmds[0].launch)

    # ------------------------------------------------------------------ the CPU's fused steps
    def _fused_steps(self, state_a: State, state_b: State, contacts: Contacts, dt: float, n: int) -> int:
        """Up to n steps in one launch per team member (kernels_step.fused_steps)."""
        m = self.model
        members = self._members
        if members > 1 and self._cuts is None:
            self._update_load_bounds(contacts)
        a, b, c = self._state(state_a), self._state(state_b), self._contacts(contacts)
        walls = self._wall_sets()[1]
        budget = self._stop_budget()
        lone = int(self._all_lone)
        kernel = fused_steps_kernel(self.law)
        cmds = []
        for t in range(members):
            if members == 1:
                part = (0, 0, 0, m.sphere_count, 0, m.sphere_count, 0, m.clump_capacity)
            else:
                part = (t, members - 1) + self._cuts[t]

            def record():
                if members == 1:
                    own_a = loads_a = self._own_loads(a)
                    own_b = loads_b = self._own_loads(b)
                else:
                    own_a = own_b = self._thread_views[t]
                    loads_a = loads_b = self._thread_buffers
                return wp.launch(kernel, 1, inputs=[
                    self._bodies, self._pairs, walls[t], a, b, c, own_a, own_b, loads_a, loads_b, self._member(part),
                    self._records, 1, lone, int(self.sphere_orientation), self._scratch[t], 0, 0.0, 0.0, 0.0, 0.0,
                    0.0, self._steps_done, self._sync, 0, kt.ROLE_NONE], device=m.device, record_cmd=True)

            cmd = self._recorded(("fused", t), (a, b, c, walls[t], part), record)
            _set_scalars(cmd, {"n_steps": int(n), "t0": float(state_a.time), "dt": float(dt), "dt64": float(dt),
                               "built_at": float(self._built_at), "budget": budget})
            cmds.append(cmd)
        if members == 1:
            cmds[0].launch()
            return int(self._steps_done.numpy()[0])
        sync = self._sync.numpy()
        sync[kt.barrier_slot(self.threads - 1, 0):] = 0   # (no member is in a team kernel now)
        self._run_team(cmds)
        done = self._steps_done.numpy()[:members]
        if not (done == done[0]).all():
            raise RuntimeError(f"fused steps: the members took different numbers of steps {done.tolist()}")
        return int(done[0])

    @staticmethod
    def _member(part: tuple) -> Member:
        p = Member()
        (p.member, p.workers, p.zero_first, p.zero_end, p.first_sphere, p.end_sphere, p.first_clump,
         p.end_clump) = part
        return p

    def _update_load_bounds(self, c: Contacts):
        """At each rebuild: the spheres each member evaluates, and which spheres its load buffer
        receives until the next rebuild.

        The ranges are cut by work, not by count (kernels_broadphase.scatter_work: spheres,
        listed partners and the pairs that overlapped at the build): in a settled bed the bottom
        holds far more contacts than the top (tools/PERFORMANCE.md, entry 40). The cut sets how
        the sums are grouped, so it depends only on what a checkpoint restores.

        A buffer receives its range [lo, hi) and the partners beyond hi, up to its spheres'
        largest listed one (the lists are sorted): in a packing ordered in space a slab past hi.
        Only that part is zeroed and summed. The integration is cut into equal clump counts
        (any cut gives the same bits; entry 49)."""
        m = self.model
        ns, slots, members = m.sphere_count, self.slots, self._members
        wp.launch(kb.scatter_work, 1, inputs=[slots, ns, c.neighbour_count, c.neighbour_index, c.lower_count,
                                              c.reference_position, self._bodies.sphere_radius],
                  outputs=[self._work],
                  device=m.device)
        work = self._work.numpy()
        count, lower, index = c.neighbour_count.numpy(), c.lower_count.numpy(), c.neighbour_index.numpy()
        cut = np.searchsorted(work, work[-1] * np.arange(1, members) // members, side="right")
        cut = np.concatenate(([0], np.clip(cut, np.arange(1, members), ns - np.arange(members - 1, 0, -1)),
                              [ns])).astype(int)
        clumps = [int(v) for v in np.linspace(0, m.clump_capacity, members + 1)]
        bounds = self._load_bounds.numpy()
        cuts = []
        for t in range(members):
            lo, hi = int(cut[t]), int(cut[t + 1])
            end = hi
            if t < members - 1:
                mine = slice(lo, hi)
                has = count[mine] > lower[mine]
                if has.any():
                    last = (np.arange(lo, hi, dtype=np.int64) * slots + count[mine] - 1)[has]
                    end = max(hi, int(index[last].max()) + 1)
            bounds[2 * t], bounds[2 * t + 1] = lo, end
            cuts.append((lo, end, lo, hi, clumps[t], clumps[t + 1]))
        self._cuts = cuts

    # ------------------------------------------------------------------ contacts
    def make_contacts(self) -> Contacts:
        m = self.model
        ns, k, nw, d = m.sphere_count, self.slots, max(m.wall_count, 1), m.device
        z3 = lambda n: wp.zeros(n, dtype=wp.vec3, device=d)  # noqa: E731
        zi = lambda n: wp.zeros(n, dtype=wp.int32, device=d)  # noqa: E731
        return Contacts(
            slots=k, skin=self.skin,
            neighbour_count=zi(ns), neighbour_index=zi(ns * k), shear=z3(ns * k), roll=z3(ns * k),
            wall_shear=z3(ns * nw), wall_roll=z3(ns * nw), reference_position=z3(ns),
            rebuild_flag=zi(1), overflow=zi(1), clump_contact_count=zi(m.clump_capacity),
            prev_neighbour_count=zi(ns), prev_neighbour_index=zi(ns * k), prev_shear=z3(ns * k),
            prev_roll=z3(ns * k), lower_count=zi(max(ns, 1)),
            wall_near=wp.full(ns * WALL_NEAR_SLOTS + ns, -1, dtype=wp.int32, device=d),
        )

    def request_rebuild(self):
        """Force a neighbour-list rebuild at the next step (after particles were inserted)."""
        self._rebuild_pending = True

    def contacts_restored(self, contacts: Contacts):
        """`contacts` were restored as they were saved (a checkpoint): use them as the current
        list, and derive the pair maps from it now. The near-wall lists are rebuilt from the
        list's reference positions (where the spheres were at its build): for static walls the
        lists that build made. Moving walls are then all listed, unmasked (their pose at the
        build is not in a checkpoint), until the next rebuild: a superset of the build's lists,
        so the same bits. A list of the other kind (half lists for the CPU's fused steps, full
        ones for the GPU's schedule: saved by the other) is rebuilt at the next step."""
        self._rebuild_pending = False
        self._wall_budget = None   # (moving walls unmasked: no travel budget to keep)
        ns = self.model.sphere_count
        count, index = contacts.neighbour_count.numpy(), contacts.neighbour_index.numpy().reshape(ns, self.slots)
        used = np.arange(self.slots)[None, :] < count[:, None]
        half = bool(np.all(index[used] > np.broadcast_to(np.arange(ns)[:, None], used.shape)[used]))
        if self._fused != half and used.any():
            self._rebuild_pending = True
        self._build_wall_lists(contacts, contacts.reference_position, 0.0, 0)
        self._build_pair_maps(contacts)

    def _build_pair_maps(self, c: Contacts):
        """What pair-once evaluation derives from the sorted lists: each sphere's count of
        partners j < i and, for the gather, each slot's partner slot."""
        m = self.model
        if self._fused:
            sources = (c.neighbour_count, c.neighbour_index, c.lower_count)
            self._split([(self._recorded(("count_lower", lo, hi), sources, lambda: wp.launch(
                kb.count_lower_partners, self._tasks(hi - lo),
                inputs=[self.slots, lo, hi, self._block(hi - lo), c.neighbour_count, c.neighbour_index],
                outputs=[c.lower_count, self._sync, 0, kt.ROLE_NONE, self.threads - 1], device=m.device,
                record_cmd=True)), {}) for lo, hi in self._bounds(m.sphere_count)], team=True)
            if self._members > 1:
                self._update_load_bounds(c)
        else:
            wp.launch(kb.build_reverse_slots, dim=m.sphere_count,
                      inputs=[self.slots, m.sphere_count * self.slots, c.neighbour_count, c.neighbour_index],
                      outputs=[self._slot_loads.reverse, c.lower_count], device=m.device)

    def set_walls(self, walls: wp.array, specs: list):
        """The wall array the kernels read from now on (the same walls, e.g. with a new motion:
        Simulation.set_wall_motion) and the wall objects it was made from; the near-wall lists
        are rebuilt at the next step."""
        self.walls = walls
        self.wall_specs = list(specs)

    def reorder(self, order: np.ndarray, states, contacts: Contacts) -> np.ndarray:
        """Permute the storage of clumps and their spheres: new clump slot s holds old slot
        order[s] (warpdem.engine.storage_order.cell_order). The solver's storage (its arrays and
        `host`, copies of the model's: the Model stays as built), each of `states` and
        `contacts` are permuted alike, the lists renumbered with their history, and a list
        rebuild is requested (it carries the history over, as at any rebuild). The dynamics are
        the same; only the order of the force sums changes (rounding level). Returns the sphere
        permutation (new sphere a is old sphere perm[a])."""
        m = self.model
        if self.host is m.host:   # the first reorder: the storage becomes the solver's own
            self.host = {k: np.array(v, copy=True) for k, v in m.host.items()}
            b = self._bodies
            for name in ("clump_mass", "clump_inertia", "clump_sphere_start", "clump_sphere_count", "sphere_clump",
                         "sphere_offset", "sphere_radius", "sphere_material"):
                setattr(b, name, wp.clone(getattr(b, name)))
            self._state_structs.clear()
            self._launches.clear()
        perm = storage_order.permute_storage(np.asarray(order, np.int64), self._bodies, self.host, states, contacts,
                                             self.slots)
        self._checked_state = None
        self._rebuild_pending = True
        return perm

    def update_spheres(self, state: State):
        m = self.model
        self._checked_state = None
        wp.launch(kb.update_sphere_positions, m.sphere_count,
                  inputs=[self._bodies.sphere_clump, self._bodies.sphere_offset, state.clump_position,
                          state.clump_orientation],
                  outputs=[state.sphere_position], device=m.device)

    # ------------------------------------------------------------------ the neighbour list
    def _maybe_rebuild(self, state: State, contacts: Contacts):
        m = self.model
        if self._walls_at_build is not None and self.walls is not self._walls_at_build:
            self._rebuild_pending = True  # walls replaced (set_wall_motion): rebuild the near-wall lists
        if self._wall_budget is not None and state.time - self._built_at >= self._wall_budget:
            self._rebuild_pending = True  # a moving wall may have used up its half skin
        if not self._rebuild_pending:
            if self._checked_state is not state:
                contacts.rebuild_flag.zero_()
                wp.launch(kb.check_displacement, m.sphere_count,
                          inputs=[state.sphere_position, contacts.reference_position, 0.5 * self.skin],
                          outputs=[contacts.rebuild_flag], device=m.device)
            if int(contacts.rebuild_flag.numpy()[0]) == 0:
                return
        self._rebuild_pending = False
        contacts.rebuild_flag.zero_()
        # swap current -> previous so history carries over
        c = contacts
        c.prev_neighbour_count, c.neighbour_count = c.neighbour_count, c.prev_neighbour_count
        c.prev_neighbour_index, c.neighbour_index = c.neighbour_index, c.prev_neighbour_index
        c.prev_shear, c.shear = c.shear, c.prev_shear
        c.prev_roll, c.roll = c.roll, c.prev_roll
        list_args = [state.sphere_position, state.clump_active, c.prev_neighbour_count,
                     c.prev_neighbour_index, c.prev_shear, c.prev_roll]
        list_out = [c.neighbour_count, c.neighbour_index, c.shear, c.roll, c.reference_position, c.overflow]
        cells = self._bin(state) if self._cpu else None
        grid_id = 0
        if cells is None:
            grid = self._hash_grid()
            grid.build(state.sphere_position, self._cell)
            grid_id = grid.id
            cells = [0, wp.vec3(0.0), 1.0, 1, 1, 1, self._no_cells, self._sorted_sphere]
        # each sphere writes only its own list: the ranges run on the threads
        b = self._bodies
        box = dict(zip(("use_cells", "origin", "inv_cell", "nx", "ny", "nz"), cells[:6]), grid=grid_id)
        self._split([(self._recorded(("neighbours", lo, hi), (*cells[6:], *list_args, *list_out), lambda: wp.launch(
            kb.build_neighbours, self._tasks(hi - lo),
            inputs=[*cells, grid_id, b.sphere_radius, b.sphere_clump, b.clump_sphere_start, b.clump_sphere_count,
                    m.max_radius, self.skin, self.slots, int(self._fused), int(self.native), lo, hi,
                    self._block(hi - lo), *list_args],
            outputs=list_out + [self._sync, 0, kt.ROLE_NONE, self.threads - 1], device=m.device, record_cmd=True)),
            box) for lo, hi in self._bounds(m.sphere_count)], team=True)
        self._wall_budget = self._moving_wall_budget(state) if self.mask_moving_walls else None
        self._built_at = float(state.time)
        self._build_wall_lists(c, state.sphere_position, float(state.time), int(self._wall_budget is not None))
        self._build_pair_maps(c)
        c.rebuilds += 1
        overflow = int(c.overflow.numpy()[0])
        if overflow > 0:
            raise ConfigError(
                f"solver.slots = {self.slots} is too small: {overflow} neighbours "
                f"did not fit (rebuild {c.rebuilds}); raise solver.slots")

    def _build_wall_lists(self, contacts: Contacts, sphere_position: wp.array, time: float, mask_moving: int):
        """Each sphere's near walls (kb.build_wall_list) for spheres at `sphere_position`, the
        walls posed at `time`; a later change of the wall array then forces a rebuild."""
        m = self.model
        walls = self._posed_walls(time)
        sources = (walls.posed, sphere_position, contacts.wall_near)
        self._split([(self._recorded(("wall_list", lo, hi), sources, lambda: wp.launch(
            kb.build_wall_list, self._tasks(hi - lo),
            inputs=[walls.posed, m.wall_count, time, self.skin, lo, hi, self._block(hi - lo), sphere_position,
                    self._bodies.sphere_radius, mask_moving],
            outputs=[contacts.wall_near, self._sync, 0, kt.ROLE_NONE, self.threads - 1], device=m.device,
            record_cmd=True)), {"time": float(time), "mask_moving": int(mask_moving)})
            for lo, hi in self._bounds(m.sphere_count)], team=True)
        self._walls_at_build = self.walls

    def _moving_wall_budget(self, state: State) -> float | None:
        """Simulated time [s] until a moving wall's surface near the spheres may have moved
        skin/2 since now: skin/2 over the largest surface speed near them (a translation's
        speed; a rotation's or tilt's rate times the largest distance from its axis of an active
        sphere, plus its radius and half the skin, which is as far as it gets before the
        spheres' own half-skin rebuild). inf without moving walls; None (walls unmasked) for a
        motion kind without a bound here."""
        if self._moving_walls[0] is not self.walls:
            # a motion changes only with the wall array (set_walls replaces it): read the
            # fields once, not at every rebuild (they validate on each call)
            fields = [w.motion.fields() for w in self.wall_specs if getattr(w.motion, "fields", None)]
            self._moving_walls = (self.walls, [f for f in fields if f["motion"] != 0])
        moving = self._moving_walls[1]
        if not moving:
            return float("inf")
        h = self.host
        active = state.clump_active.numpy()[h["sphere_clump"]] != 0
        p = state.sphere_position.numpy()[active].astype(np.float64)
        reach = float(h["sphere_radius"].max()) + 0.5 * self.skin
        speed = 0.0
        t = float(state.time)
        # rotations and tilts about one axis through one pivot (an incline's plate and its side
        # walls) share the spheres' largest distance from it: computed once per axis
        rates: dict[tuple, float] = {}
        for f in moving:
            # a motion that has ended moves no more (one yet to start counts from now)
            if f["motion"] in (1, 2) and t >= f["t_end"]:
                continue
            if f["motion"] == 3 and f["rate"] > 0 and t >= f["t_start"] + f["max_angle"] / f["rate"]:
                continue
            if f["motion"] == 1:
                speed = max(speed, float(np.linalg.norm(f["velocity"])))
            elif f["motion"] in (2, 3):
                key = (tuple(f["axis"]), tuple(f["pivot"]))
                rates[key] = max(rates.get(key, 0.0), abs(float(f["rate"])))
            else:
                return None
        if len(p):
            for (axis, pivot), rate in rates.items():
                a = np.asarray(axis, float)
                r = p - np.asarray(pivot, float)
                r -= np.outer(r @ a, a)
                # rate x (distance + reach) is monotonic in the rate: the largest rate gives the max
                speed = max(speed, rate * (float(np.sqrt((r * r).sum(1)).max()) + reach))
        if not np.isfinite(speed):
            return None
        return float("inf") if speed == 0.0 else 0.5 * self.skin / speed

    def _bin(self, state: State):
        """Bin the active spheres into a dense cell list over their bounding box (CPU): returns
        the cell arguments of build_neighbours, or None (no active sphere, a non-finite
        position, or a sparse box, see DENSE_CELLS_PER_SPHERE: the hash grid then)."""
        m = self.model
        active = state.clump_active.numpy()[self.host["sphere_clump"]] != 0
        if not active.any():
            return None
        p = state.sphere_position.numpy()
        if not active.all():
            p = p[active]
        # (per column: NumPy's axis-0 reduction of an (n, 3) array is several times slower)
        lo = np.array([p[:, k].min() for k in range(3)])
        hi = np.array([p[:, k].max() for k in range(3)])
        if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi))):
            return None
        dims = np.floor((hi - lo) / self._cell).astype(np.int64) + 1
        n_cells = int(np.prod(dims))
        if n_cells > min(self.MAX_DENSE_CELLS, self.DENSE_CELLS_PER_SPHERE * len(p) + self.DENSE_CELLS_MIN):
            return None
        if self._cell_start is None or self._cell_start.shape[0] < n_cells + 1:
            self._cell_start = wp.zeros(2 * n_cells + 1, dtype=wp.int32, device=m.device)
            self._cell_fill = wp.zeros(2 * n_cells, dtype=wp.int32, device=m.device)
        origin = wp.vec3(*(float(v) for v in lo))
        nx, ny, nz = (int(v) for v in dims)
        cmd = self._recorded("bin", (state.clump_active, state.sphere_position, self._cell_start), lambda: wp.launch(
            kb.bin_spheres, 1, inputs=[origin, 1.0 / self._cell, nx, ny, nz, m.sphere_count, self._bodies.sphere_clump,
                                       state.clump_active, state.sphere_position],
            outputs=[self._cell_start, self._cell_fill, self._sorted_sphere], device=m.device, record_cmd=True))
        _set_scalars(cmd, {"origin": origin, "nx": nx, "ny": ny, "nz": nz})
        cmd.launch()
        return [1, origin, 1.0 / self._cell, nx, ny, nz, self._cell_start, self._sorted_sphere]

    def _hash_grid(self) -> wp.HashGrid:
        """The hash grid of the GPU path (128^3) and of the CPU's sparse domains, where its table
        is sized to the sphere count (about 8 cells per sphere, 8-128 per axis: it is cleared at
        every build). Made on first use."""
        if self._grid is None:
            n = 128
            if self._cpu:
                n = int(min(128, max(8, np.ceil((8.0 * self.model.sphere_count) ** (1.0 / 3.0)))))
            self._grid = wp.HashGrid(n, n, n, device=self.model.device)
        return self._grid

    # ------------------------------------------------------------------ checks
    def check_finite(self, state: State, step: int, last_good: dict | None = None,
                     clump_order: np.ndarray | None = None):
        """Raise SimulationDiverged naming the step, clump (its index in the built model, with
        `clump_order` the storage -> build map) and its last finite values."""
        m = self.model
        self._bad.fill_(m.clump_capacity)
        wp.launch(ki.find_non_finite, dim=m.clump_capacity,
                  inputs=[state.clump_position, state.clump_velocity, state.clump_angular_velocity,
                          state.clump_active], outputs=[self._bad], device=m.device)
        bad = int(self._bad.numpy()[0])
        if bad < m.clump_capacity:
            name = bad if clump_order is None else int(clump_order[bad])
            msg = f"non-finite state at step {step} (t = {state.time:.6g} s) in clump {name}"
            if last_good is not None:
                msg += (f"; last finite values: position {last_good['clump_position'][bad].tolist()}, "
                        f"velocity {last_good['clump_velocity'][bad].tolist()}, "
                        f"angular velocity {last_good['clump_angular_velocity'][bad].tolist()} "
                        f"(at t = {last_good['time']:.6g} s)")
            msg += ". Usually dt is too large for the stiffness, or walls trap particles."
            raise SimulationDiverged(msg)
