"""SolverDEM: the explicit DEM step, Newton style: step(state_in, state_out, control, contacts, dt)."""

from __future__ import annotations

import ctypes
import os
import time as _time

import numpy as np
import warp as wp

from warpdem.engine import storage_order
from warpdem.engine.contact.models import ContactLaw
from warpdem.engine.solver import kernels_broadphase as kb
from warpdem.engine.solver import kernels_integrate as ki
from warpdem.engine.solver import kernels_vector_law as kv
from warpdem.engine.solver import kernels_walls as kw
from warpdem.engine.solver import team as kt
from warpdem.engine.solver.kernels_contact import contact_kernel, pair_once_kernels, sum_thread_loads
from warpdem.engine.solver.kernels_fused import fused_steps_kernel, team_fused_steps_kernel
from warpdem.errors import ConfigError, SimulationDiverged
from warpdem.types import WALL_MESH, WALL_NEAR_SLOTS, ClumpRecord, Contacts, Control, Model, SphereRecord, State


_memset = ctypes.memset


def _all_lone_spheres(model: Model) -> bool:
    """Whether every clump of `model` is one sphere at its centre with isotropic inertia (the
    case kernels_integrate.integrate_lone_spheres handles), its arrays contiguous."""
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


class _Replay:
    """Replays a recorded CPU launch with its argument struct packed once.

    wp.Launch.launch() rebuilds the ctypes argument struct on every call (as much as a small
    system's whole step); here it is built once and only the
    scalar fields that change (time, dt) are rewritten. Falls back to Launch.launch() when
    Warp's internals differ from what this expects."""

    def __init__(self, cmd, fast: bool = True):
        import ctypes

        self.cmd = cmd
        self._byref = ctypes.byref
        self.args = None
        if not fast or not cmd.device.is_cpu:
            return
        try:
            names = [a.label for a in cmd.kernel.adj.args]
            fields = [(n, type(v)) for n, v in zip(names, cmd.params[1:])]
            struct = type("ReplayArgs", (ctypes.Structure,), {"_fields_": fields})
            args = struct()
            for (n, _), v in zip(fields, cmd.params[1:]):
                setattr(args, n, v)
            if cmd.hooks.forward is not None and cmd.block_dim <= 1:
                self.args = args
        except Exception:  # noqa: BLE001 - any mismatch: use the public path
            self.args = None

    def set(self, name: str, value: float):
        if self.args is not None:
            setattr(self.args, name, value)
        else:
            self.cmd.set_param_by_name(name, value)

    def launch(self):
        if self.args is not None:
            self.cmd.hooks.forward(self._byref(self.cmd.params[0]), self._byref(self.args))
        else:
            self.cmd.launch()


class SolverDEM:
    """Explicit DEM solver for rigid multi-sphere clumps.

    Args:
        model: the static Model.
        law: the composed ContactLaw.
        skin: [m] Verlet skin; None = 0.4 x the smallest sphere radius.
        slots: neighbour slots per sphere (K); overflow is reported, never silent.
        threads: CPU host threads that split the contact and integration kernels over sphere
            and clump ranges (Warp's CPU launches release the GIL, so the ranges run at once);
            deterministic for a thread count (see scatter for how it compares to one thread).
        pair_once: evaluate each particle pair once (kernels_contact.pair_once_kernels)
            instead of from both sides (contact_kernel); deterministic either way.
        scatter: with pair_once, add each pair's reaction to its partner at once (one fused
            kernel, no per-slot results) instead of storing it for a gather pass. With one
            thread it is bit-identical to pair + gather; with several, each thread scatters
            into its own buffers that are then summed (deterministic for a thread count, equal
            to one thread's result to float32 rounding). None: on the CPU.
        team: with several threads on the scatter path, hand each phase's ranges to a team of
            spinning host threads (solver/team.py) instead of a thread pool, whose hand-offs
            sleep and wake; the same ranges and sums, so the same bits. The team's threads
            spin while a run steps (each holds a core) and sleep when it pauses.
        sphere_orientation: integrate the orientation of lone spheres (clumps of one sphere at
            their centre). Nothing in the dynamics reads it (their contacts, inertia and
            placement do not depend on it) and LIGGGHTS' `atom_style sphere` has none; False
            keeps it as created, which saves the quaternion update (tools/PERFORMANCE.md).
            Every other output is the same bits.
        cpu_native: None: from the environment variable WARPDEM_CPU_NATIVE (auto, the default,
            or off: e.g. to run a test suite on the plain-Warp path). True: on the CPU, run the native routines that each have a plain-Warp twin
            giving the same bits (packed partner records, the Hertz-Mindlin law eight pairs at a
            time, the integration of lone spheres, the half neighbour lists); False runs every
            plain-Warp twin instead (slower; the code CUDA runs), and also hands threads' phases
            to the pool instead of the team (whose hand-offs are native), launches through Warp's
            public Launch.launch() and zeroes through array.zero_(). Sets the attributes
            pack_partners, vector_law, native_lone_spheres, native_lists and fast_replay below.

    Attributes a user may change between steps:
        profile: time the broadphase, contact and integration phases into `timings` [s]
            (synchronising after each; steps then take the one-step path).
        fused: step_many runs several steps in one launch where it can (False: one step() per
            call, the same bits).
        pack_partners, vector_law, native_lone_spheres, native_lists: the routines cpu_native switches, each
            alone (the same bits either way).
        mask_moving_walls: list moving walls per sphere like static ones, rebuilding before any
            can have moved half the skin (False: every sphere evaluates every moving wall; the
            same bits).
    """

    def __init__(self, model: Model, law: ContactLaw | None = None, *, skin: float | None = None,
                 slots: int = 24, threads: int = 1, pair_once: bool = True,
                 scatter: bool | None = None, team: bool = True, sphere_orientation: bool = True,
                 cpu_native: bool | None = None):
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
        self._kernel = contact_kernel(self.law)
        self.pair_once = bool(pair_once)
        scatter_ok = self.pair_once and self._cpu
        if scatter and not scatter_ok:
            raise ConfigError(f"solver.scatter = True needs pair_once and a CPU device "
                              f"(pair_once = {pair_once}, device = {model.device})")
        self.scatter = scatter_ok if scatter is None else bool(scatter)
        if self.pair_once:
            self._pair_kernel, self._gather_kernel, self._scatter_kernel = pair_once_kernels(self.law)
            nk = model.sphere_count * self.slots
            d = model.device
            self._lower_count = wp.zeros(model.sphere_count, dtype=wp.int32, device=d)
        if self.scatter and self.threads > 1:
            nt = model.sphere_count * self.threads
            self._thread_views = None  # per thread: views of its buffers
            self._thread_loads = (wp.zeros(nt, dtype=wp.vec3, device=model.device),
                                  wp.zeros(nt, dtype=wp.vec3, device=model.device),
                                  wp.zeros(nt, dtype=wp.int32, device=model.device))
        if self.pair_once and not self.scatter:
            # one extra, never written slot (index nk) of zeros: the reverse of a slot without
            # a partner slot points there, so the gather needs no branch
            self._slot_force = wp.zeros(nk + 1, dtype=wp.vec3, device=d)
            self._slot_torque_i = wp.zeros(nk + 1, dtype=wp.vec3, device=d)
            self._slot_torque_j = wp.zeros(nk + 1, dtype=wp.vec3, device=d)
            self._slot_touch = wp.zeros(nk + 1, dtype=wp.int32, device=d)
            self._reverse = wp.full(nk, nk, dtype=wp.int32, device=d)
        if not (self.scatter and self.threads > 1):
            self._thread_loads = None
        # the spheres each load buffer holds: [bounds[2t], bounds[2t + 1]) for thread t (its
        # range and the partners beyond it it scatters to; set at each rebuild, see
        # _update_load_bounds); one buffer: all spheres
        copies = self.threads if self._thread_loads is not None else 1
        self._load_bounds = wp.array(np.tile(np.array([0, model.sphere_count], dtype=np.int32), copies),
                                     dtype=wp.int32, device=model.device)
        self._thread_tails = None   # per thread: (pointer, bytes) of each buffer's written part
        # the scatter kernel's cumulative cost per sphere (threads that scatter: cuts their ranges)
        self._work = wp.zeros(model.sphere_count if self._thread_loads is not None else 1, dtype=wp.int64,
                              device=model.device)
        self._contact_split = None  # per thread: the spheres [lo, hi) whose contacts it evaluates
        self._integration_cuts = None  # the clump ranges of the integration: equal clump counts
        self._pool = None
        # the scatter path's phases (lists, contacts, integration) all run on the host-thread
        # team (solver/team.py): hand-offs without a pool's sleep and wake-up. Its kernels
        # take the sync array always (role 0 when one thread runs them)
        self._team = None
        # spinning threads on shared cores wait for each other for whole time slices: more
        # threads than CPUs use the pool
        # (the team's hand-offs are native code: cpu_native=False uses the pool)
        self._team_wanted = (bool(team) and bool(cpu_native) and self.scatter
                             and 1 < self.threads <= (os.cpu_count() or 1))
        self._sync = wp.zeros(kt.sync_size(self.threads - 1), dtype=wp.int32, device=model.device)
        cell = 2.0 * model.max_radius + self.skin
        # the CPU's dense cell list (_bin), grown as needed, and the GPU's hash grid (_hash_grid)
        self._cell_start = self._cell_fill = None
        self._sorted_sphere = wp.zeros(max(model.sphere_count, 1), dtype=wp.int32, device=model.device)
        self._no_cells = wp.zeros(1, dtype=wp.int32, device=model.device)   # the hash grid's stand-in
        self._grid = None
        self._cell = cell
        # per sphere, the walls to evaluate (build_wall_list; layout: types.WALL_LIST_STRIDE);
        # "every wall" (-1) until the first rebuild, so contacts loaded from a checkpoint see all
        self._wall_near = wp.full(model.sphere_count * WALL_NEAR_SLOTS + model.sphere_count, -1,
                                  dtype=wp.int32, device=model.device)
        self._walls_at_build = None
        # moving walls are masked like static ones when the list is rebuilt before any of them
        # can have moved skin/2 near the spheres: the simulated time that takes (None: unmasked)
        self.mask_moving_walls = True
        self._wall_budget = None
        self._moving_walls = (None, [])  # (the wall array they were read from, their motion fields)
        self._built_at = 0.0
        self._rebuild_pending = True
        self.timings = {"broadphase": 0.0, "contact": 0.0, "integrate": 0.0}
        self.profile = False
        self._bad = wp.zeros(1, dtype=wp.int32, device=model.device)
        self._launches: dict = {}
        self._memsets: dict = {}
        self._flag_views: dict = {}
        # replay launches with their argument structs packed once, and zero buffers by libc
        # memsets on raw pointers (False: Warp's public Launch.launch() and array.zero_())
        self.fast_replay = bool(cpu_native)
        self._raw_zero = bool(cpu_native)
        # step()'s fast path (_fast_step): one CPU thread on the scatter kernel
        self._fast_ok = self._cpu and self.scatter and self.threads == 1
        self._plans: dict = {}
        self._last_scatter = None
        # step_many: several steps in one launch on that path (kernels_fused.py); a switch
        self.fused = True
        # those fused steps (one thread and the team) read each contact partner from packed
        # records, packed at a launch's first step and kept current by the integration
        # (kernels_contact.pack_partner_records; the same bits); a switch
        self.pack_partners = bool(cpu_native)
        self._partner_records = None
        self._no_records = (wp.zeros(1, dtype=SphereRecord, device=model.device),
                            wp.zeros(1, dtype=ClumpRecord, device=model.device))
        # where they read records, those steps evaluate a law kernels_vector_law supports eight pairs
        # at a time (the same bits); a switch
        self.vector_law = bool(cpu_native)
        # a model of lone spheres only (each clump one sphere at its centre, isotropic inertia,
        # as the builder makes them) is integrated by native code over raw pointers
        # (kernels_integrate.integrate_lone_spheres; the same bits); a switch
        self.native_lone_spheres = bool(cpu_native)
        # the half lists from the cell list are built by native code
        # (kernels_broadphase.build_half_lists_in_cells; the same lists); a switch
        self.native_lists = bool(cpu_native)
        self._all_lone = self._cpu and _all_lone_spheres(model)
        self._pair_scratch = None
        self._no_scratch = kv.make_scratch(0, model.device)
        # the walls as the contact kernels read them (_posed_walls): (model walls, posed array,
        # any moving wall to pose, the time it was posed at)
        self._posed = (None, None, False, None)
        self._steps_done = wp.zeros(max(self.threads, 1), dtype=wp.int32, device=model.device)
        self._member_walls = (None, [])   # (model walls, each team member's posed copy)
        # the state whose sphere positions (and rebuild flag) the last step() computed: for it
        # the fused integrate pass already did the half-skin check; any other state (set up or
        # edited outside step()) gets the explicit check kernel
        self._checked_state = None

    @property
    def cell(self) -> float:
        """[m] the neighbour search's cell edge: the largest sphere's diameter plus the skin."""
        return self._cell

    def _team_args(self) -> list:
        """The trailing arguments of a team-capable kernel (epoch and role set per launch)."""
        return [self._sync, 0, kt.ROLE_NONE, self.threads - 1]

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

    # ------------------------------------------------------------ host-side helpers
    def _zero(self, arrays):
        """Zero contiguous arrays: on the CPU by one libc memset each (wp.array.zero_() costs
        as much Python a call as a small system's contact kernel)."""
        if not (self._cpu and self._raw_zero):
            for a in arrays:
                a.zero_()
            return
        for a in arrays:
            hit = self._memsets.get(id(a))
            if hit is None or hit[0] is not a:
                hit = (a, a.ptr, a.size * wp.types.type_size_in_bytes(a.dtype))  # (keeps a alive)
                self._memsets[id(a)] = hit
            if hit[2]:
                ctypes.memset(hit[1], 0, hit[2])

    def _host_view(self, a: wp.array) -> np.ndarray:
        """a as NumPy without a copy (CPU): one view kept per array (.numpy() makes a new view
        object per call)."""
        hit = self._flag_views.get(id(a))
        if hit is None or hit[0] is not a:
            hit = (a, a.numpy())
            self._flag_views[id(a)] = hit
        return hit[1]

    def _flag(self, flag: wp.array) -> int:
        """flag[0] read on the host (on the CPU through a kept NumPy view: .numpy() makes a new
        view object per call)."""
        if not self._cpu:
            return int(flag.numpy()[0])
        return int(self._host_view(flag)[0])

    def _posed_walls(self, time: float | None = None) -> wp.array:
        """The wall array the contact kernels read: the model's when no wall moves (a mesh only
        moves by the contact's own frame change); otherwise a copy with each moving wall's
        geometry posed in the world frame at `time` (kernels_walls.posed_wall), made once per
        step instead of once per contact. time None: the array only, not posed."""
        m = self.model
        if self._posed[0] is not m.walls:
            host = m.walls.numpy()[: m.wall_count]   # (a model without walls keeps one unused entry)
            moving = bool(len(host)) and bool(((host["motion"] != 0) & (host["kind"] != WALL_MESH)).any())
            posed = wp.zeros(m.walls.shape[0], dtype=m.walls.dtype, device=m.device) if moving else m.walls
            self._posed = (m.walls, posed, moving, None)
        walls, posed, moving, at = self._posed
        if moving and time is not None and at != time:
            cmd = self._recorded(("pose_walls", id(walls), id(posed)), kw.pose_walls, m.wall_count,
                                 [walls, float(time)], [posed])
            cmd.set("time", float(time))
            cmd.launch()
            self._posed = (walls, posed, moving, time)
        return posed

    # ------------------------------------------------------------ launch cache
    def _recorded(self, key, kernel, dim, inputs, outputs=()):
        """A recorded wp.Launch for `key` (packing ~30 arguments costs more than a small
        system's step, so each distinct set of arrays is packed once and replayed). `inputs`
        may be a function returning (inputs, outputs), called only when recording: the hot
        launches then build no argument lists per step. Keys hold id()s of arrays: the replay
        keeps its argument lists, so those arrays stay alive and no new array can take an id."""
        cmd = self._launches.get(key)
        if cmd is None:
            if callable(inputs):
                inputs, outputs = inputs()
            cmd = wp.launch(kernel, dim=dim, inputs=inputs, outputs=list(outputs),
                            device=self.model.device, record_cmd=True)
            cmd = _Replay(cmd, fast=self.fast_replay)
            cmd.keep_alive = (inputs, outputs)
            self._launches[key] = cmd
        return cmd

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
            prev_roll=z3(ns * k),
        )

    def request_rebuild(self):
        """Force a neighbour-list rebuild at the next step (after particles were inserted)."""
        self._rebuild_pending = True

    def contacts_restored(self, contacts: Contacts):
        """`contacts` were restored as they were saved (a checkpoint): use them as the current
        list, and derive the pair-once maps from it now. The near-wall lists are rebuilt from
        the list's reference positions (where the spheres were at its build): for static walls
        the lists that build made. Moving walls are then all listed, unmasked (their pose at the
        build is not in a checkpoint), until the next rebuild: a superset of the build's lists,
        so the same bits (a wall not listed cannot be touched before the next rebuild)."""
        self._rebuild_pending = False
        self._wall_budget = None   # (moving walls unmasked: no travel budget to keep)
        self._build_wall_lists(contacts.reference_position, 0.0, 0)
        self._build_pair_maps(contacts)

    def _build_pair_maps(self, c: Contacts):
        """What pair-once evaluation derives from the sorted lists: each sphere's count of
        partners j < i and, for the gather, each slot's partner slot."""
        m = self.model
        if self.scatter:
            # restored contacts may hold a full list (saved by a solver that gathers)
            self._split(lambda lo, hi: self._recorded(
                ("count_lower", lo, hi, id(c.neighbour_index)), kb.count_lower_partners,
                self._tasks(hi - lo), [self.slots, lo, hi, self._block(hi - lo), c.neighbour_count,
                                       c.neighbour_index], [self._lower_count, *self._team_args()]),
                m.sphere_count)
            if self._loads_in_thread_buffers():
                self._update_load_bounds(c)
        elif self.pair_once:
            wp.launch(kb.build_reverse_slots, dim=m.sphere_count,
                      inputs=[self.slots, m.sphere_count * self.slots, c.neighbour_count,
                              c.neighbour_index],
                      outputs=[self._reverse, self._lower_count], device=m.device)

    def _update_load_bounds(self, c: Contacts):
        """At each rebuild: the spheres each scattering thread evaluates, and which spheres its
        load buffer receives until the next rebuild.

        The ranges are cut by work, not by count (kernels_broadphase.scatter_work: spheres,
        listed partners and the pairs that overlapped at the build): in the settled 10,000 bed
        the bottom half holds far more contacts than the top half, and equal counts left one
        thread idle much of the contact phase (tools/PERFORMANCE.md). The cut sets how the sums are grouped, so it
        depends only on what a checkpoint restores.

        A buffer receives its range [lo, hi) and the partners beyond hi, up to its spheres'
        largest listed one (the lists are sorted). Only that part is zeroed before the scatter
        and summed after it: in a packing ordered in space it is a slab past hi, not all the
        spheres after it, whose cache lines would otherwise pass between the cores every step."""
        m = self.model
        ns, slots, threads = m.sphere_count, self.slots, self.threads
        count = self._host_view(c.neighbour_count)
        lower = self._host_view(self._lower_count)
        index = self._host_view(c.neighbour_index)
        self._recorded(("scatter_work", id(c.neighbour_index)), kb.scatter_work, 1,
                       [slots, ns, c.neighbour_count, c.neighbour_index, self._lower_count,
                        c.reference_position, m.sphere_radius], [self._work]).launch()
        work = self._host_view(self._work)
        cut = np.searchsorted(work, work[-1] * np.arange(1, threads) // threads, side="right")
        cut = np.concatenate(([0], np.clip(cut, np.arange(1, threads), ns - np.arange(threads - 1, 0, -1)),
                              [ns])).astype(int)
        bounds = self._host_view(self._load_bounds)
        split, tails, zero = [], [], []
        for t in range(threads):
            lo, hi = int(cut[t]), int(cut[t + 1])
            end = hi
            if t < threads - 1:
                mine = slice(lo, hi)
                has = count[mine] > lower[mine]
                if has.any():
                    last = (np.arange(lo, hi, dtype=np.int64) * slots + count[mine] - 1)[has]
                    end = max(hi, int(index[last].max()) + 1)
            bounds[2 * t], bounds[2 * t + 1] = lo, end
            split.append((lo, hi))
            zero.append((t * ns + lo, t * ns + end))
            tails.append(tuple((a.ptr + (t * ns + lo) * wp.types.type_size_in_bytes(a.dtype),
                                (end - lo) * wp.types.type_size_in_bytes(a.dtype)) for a in self._thread_loads))
        self._contact_split = split
        self._thread_tails = tails
        self._thread_zero = zero   # the same parts as element ranges
        # the integration is cut into equal clump counts (any cut gives the same bits): cut like
        # the contacts (by contact work), it left the thread with the loose top half integrating
        # more clumps than the other while that one waited at the barrier; even cuts ran the
        # bed's steps faster on two threads (tools/PERFORMANCE.md) despite the slab of loads and
        # positions that then crosses between the cores
        cuts = [int(v) for v in np.linspace(0, m.clump_capacity, threads + 1)]
        self._integration_cuts = cuts if all(a < b for a, b in zip(cuts, cuts[1:])) else None

    def reorder(self, order: np.ndarray, states, contacts: Contacts) -> np.ndarray:
        """Permute the storage of clumps and their spheres: new clump slot s holds old slot
        order[s] (warpdem.engine.storage_order.cell_order). The model's per-clump and
        per-sphere arrays (device and host, in place: every reference stays valid), each of
        `states` and `contacts` are permuted alike, the lists renumbered with their history,
        and a list rebuild is requested (it carries the history over, as at any rebuild). The
        dynamics are the same; only the order of the force sums changes (rounding level).
        Returns the sphere permutation (new sphere a is old sphere perm[a])."""
        m = self.model
        h = m.host
        order = np.asarray(order, np.int64)
        nc, ns = m.clump_capacity, m.sphere_count
        if order.shape != (nc,) or not np.array_equal(np.sort(order), np.arange(nc)):
            raise ConfigError(f"reorder: order must be a permutation of the {nc} clump slots")
        perm, starts, sphere_clump = storage_order.sphere_order(order, h["clump_sphere_start"], h["clump_sphere_count"])

        def permute(a: wp.array, p: np.ndarray, rows: int):
            v = a.numpy()   # (rows * per_row, ...) -> rows of per_row entries, moved together
            a.assign(np.ascontiguousarray(v.reshape((rows, -1) + v.shape[1:])[p].reshape(v.shape)))

        # host copies: clump_* by clump, sphere_* by sphere; the block layout anew
        for key, v in h.items():
            if key == "clump_sphere_start":
                v[...] = starts
            elif key == "sphere_clump":
                v[...] = sphere_clump
            elif key.startswith("clump_") and len(v) == nc:
                v[...] = v[order]
            elif key.startswith("sphere_") and len(v) == ns:
                v[...] = v[perm]
        for name in ("clump_mass", "clump_inertia", "clump_sphere_count", "clump_type"):
            permute(getattr(m, name), order, nc)
        m.clump_sphere_start.assign(starts)
        m.sphere_clump.assign(sphere_clump)
        for name in ("sphere_offset", "sphere_radius", "sphere_material"):
            permute(getattr(m, name), perm, ns)
        done = set()
        for s in states:
            for name in ("clump_position", "clump_orientation", "clump_velocity",
                         "clump_angular_velocity", "clump_active"):
                a = getattr(s, name)
                if id(a) not in done:   # two states may share an array (clump_active)
                    done.add(id(a))
                    permute(a, order, nc)
            for name in ("sphere_position", "sphere_force", "sphere_torque", "sphere_contact_count"):
                a = getattr(s, name)
                if id(a) not in done:
                    done.add(id(a))
                    permute(a, perm, ns)
        c = contacts
        count = c.neighbour_count.numpy()
        index = c.neighbour_index.numpy()
        used = np.arange(self.slots)[None, :] < count[:, None]
        rows = np.broadcast_to(np.arange(ns)[:, None], used.shape)[used]
        # a half list holds only partners above their sphere (a restored full list may not)
        half = bool(np.all(index.reshape(ns, self.slots)[used] > rows))
        new = storage_order.remap_pair_lists(count, index, c.shear.numpy(), c.roll.numpy(), perm, self.slots, half)
        for a, v in zip((c.neighbour_count, c.neighbour_index, c.shear, c.roll), new):
            a.assign(v)
        for a in (c.wall_shear, c.wall_roll, c.reference_position):
            permute(a, perm, ns)
        permute(c.clump_contact_count, order, nc)
        self._checked_state = None
        self._rebuild_pending = True
        return perm

    def update_spheres(self, state: State):
        m = self.model
        self._checked_state = None
        self._recorded(("spheres", id(state.clump_position), id(state.sphere_position)),
                       kb.update_sphere_positions, m.sphere_count,
                       [m.sphere_clump, m.sphere_offset, state.clump_position, state.clump_orientation],
                       [state.sphere_position]).launch()

    def _maybe_rebuild(self, state: State, contacts: Contacts):
        m = self.model
        if self._walls_at_build is not None and m.walls is not self._walls_at_build:
            self._rebuild_pending = True  # walls replaced (set_wall_motion): rebuild the near-wall lists
        if self._wall_budget is not None and state.time - self._built_at >= self._wall_budget:
            self._rebuild_pending = True  # a moving wall may have used up its half skin
        if not self._rebuild_pending:
            if self._checked_state is not state:
                contacts.rebuild_flag.zero_()
                self._recorded(("check", id(state.sphere_position), id(contacts.reference_position)),
                               kb.check_displacement, m.sphere_count,
                               [state.sphere_position, contacts.reference_position, 0.5 * self.skin],
                               [contacts.rebuild_flag]).launch()
            if self._flag(contacts.rebuild_flag) == 0:
                return
        self._rebuild_pending = False
        contacts.rebuild_flag.zero_()
        # swap current -> previous so history carries over
        c = contacts
        c.prev_neighbour_count, c.neighbour_count = c.neighbour_count, c.prev_neighbour_count
        c.prev_neighbour_index, c.neighbour_index = c.neighbour_index, c.prev_neighbour_index
        c.prev_shear, c.shear = c.shear, c.prev_shear
        c.prev_roll, c.roll = c.roll, c.prev_roll
        ns = m.sphere_count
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

        # each sphere writes only its own list: the ranges run on the threads. Recorded once per
        # set of arrays (the lists swap at each rebuild: two sets) and replayed with this
        # rebuild's cell box: packing its ~40 arguments anew was most of a small model's rebuild
        def build(lo, hi):
            cmd = self._recorded(
                ("neighbours", lo, hi, id(cells[6]), id(cells[7]), *map(id, list_args), *map(id, list_out),
                 bool(self.native_lists)),
                kb.build_neighbours, self._tasks(hi - lo),
                [*cells, grid_id, m.sphere_radius, m.sphere_clump, m.clump_sphere_start,
                 m.clump_sphere_count, m.max_radius, self.skin, self.slots,
                 int(self.scatter), int(self.native_lists), lo, hi, self._block(hi - lo), *list_args],
                list_out + self._team_args())
            for name, value in zip(("use_cells", "origin", "inv_cell", "nx", "ny", "nz"), cells[:6]):
                cmd.set(name, value)
            cmd.set("grid", grid_id)
            return cmd

        self._split(build, ns)

        self._wall_budget = self._moving_wall_budget(state) if self.mask_moving_walls else None
        self._built_at = float(state.time)
        mask_moving = int(self._wall_budget is not None)

        self._build_wall_lists(state.sphere_position, float(state.time), mask_moving)
        self._build_pair_maps(c)
        c.rebuilds += 1
        overflow = self._flag(c.overflow)
        if overflow > 0:
            raise ConfigError(
                f"solver.slots = {self.slots} is too small: {overflow} neighbours "
                f"did not fit (rebuild {c.rebuilds}); raise solver.slots")

    def _build_wall_lists(self, sphere_position: wp.array, time: float, mask_moving: int):
        """Each sphere's near walls (kb.build_wall_list) for spheres at `sphere_position`, the
        walls posed at `time`; a later change of the wall array then forces a rebuild."""
        m = self.model
        walls = self._posed_walls(time)

        def wall_list(lo, hi):
            cmd = self._recorded(
                ("wall_list", lo, hi, id(sphere_position), id(walls)), kb.build_wall_list,
                self._tasks(hi - lo), [walls, m.wall_count, time, self.skin, lo, hi,
                                       self._block(hi - lo), sphere_position, m.sphere_radius, 0],
                [self._wall_near, *self._team_args()])
            cmd.set("time", time)
            cmd.set("mask_moving", mask_moving)
            return cmd

        self._split(wall_list, m.sphere_count)
        self._walls_at_build = m.walls

    def _moving_wall_budget(self, state: State) -> float | None:
        """Simulated time [s] until a moving wall's surface near the spheres may have moved
        skin/2 since now: skin/2 over the largest surface speed near them (a translation's
        speed; a rotation's or tilt's rate times the largest distance from its axis of an active
        sphere, plus its radius and half the skin, which is as far as it gets before the
        spheres' own half-skin rebuild). inf without moving walls; None (walls unmasked) for a
        motion kind without a bound here."""
        m = self.model
        if self._moving_walls[0] is not m.walls:
            # a motion changes only with the wall array (set_wall_motion replaces it): read the
            # fields once, not at every rebuild (they validate on each call: on a tilting
            # incline, rebuilt every ~15 steps, that was a large share of the run: tools/PERFORMANCE.md)
            fields = [w.motion.fields() for w in m.wall_specs if getattr(w.motion, "fields", None)]
            self._moving_walls = (m.walls, [f for f in fields if f["motion"] != 0])
        moving = self._moving_walls[1]
        if not moving:
            return float("inf")
        h = m.host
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

    #: the dense cell list costs O(cells) per rebuild (clearing and scanning the table): a box
    #: with more cells than DENSE_CELLS_PER_SPHERE per active sphere (plus DENSE_CELLS_MIN), or
    #: more than MAX_DENSE_CELLS, uses the hash grid instead (a few particles spread over a long
    #: incline rebuilt every 15 steps, with a dense table of ~10^5 mostly empty cells)
    MAX_DENSE_CELLS = 1 << 24
    DENSE_CELLS_PER_SPHERE = 8
    DENSE_CELLS_MIN = 4096

    def _bin(self, state: State):
        """Bin the active spheres into a dense cell list over their bounding box (CPU): returns
        the cell arguments of build_neighbours, or None (no active sphere, a non-finite
        position, or a sparse box, see DENSE_CELLS_PER_SPHERE: the hash grid then)."""
        m = self.model
        active = self._host_view(state.clump_active)[m.host["sphere_clump"]] != 0
        if not active.any():
            return None
        p = self._host_view(state.sphere_position)
        if not active.all():
            p = p[active]
        # (per column: numpy's axis-0 reduction of an (n, 3) array is several times slower)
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
        cmd = self._recorded(("bin", id(state.clump_active), id(state.sphere_position), id(self._cell_start)),
                             kb.bin_spheres, 1,
                             [origin, 1.0 / self._cell, nx, ny, nz, m.sphere_count, m.sphere_clump,
                              state.clump_active, state.sphere_position],
                             [self._cell_start, self._cell_fill, self._sorted_sphere])
        for name, value in (("origin", origin), ("nx", nx), ("ny", ny), ("nz", nz)):
            cmd.set(name, value)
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

    # ---------------------------------------------------------------------- step
    def _law_inputs(self) -> list:
        """The model arrays every contact kernel starts with (spheres, clumps, pair tables)."""
        m = self.model
        return [m.sphere_clump, m.sphere_radius, m.sphere_material, m.clump_mass, m.clump_inertia,
                m.material_count, m.pair_e_star, m.pair_g_star, m.pair_beta, m.pair_mu_s, m.pair_mu_r,
                m.pair_cohesion]

    @staticmethod
    def _body_inputs(state: State, contacts: Contacts) -> list:
        """The clump and sphere state every contact kernel reads."""
        return [state.clump_position, state.clump_velocity, state.clump_angular_velocity,
                state.clump_active, contacts.clump_contact_count, state.sphere_position]

    def _common_inputs(self, state: State, contacts: Contacts, dt: float, lo: int, hi: int) -> list:
        """Arguments shared by the kernels that also evaluate walls, up to their sphere range."""
        m = self.model
        return (self._law_inputs() + [self._posed_walls(), m.wall_count, self.slots]
                + self._body_inputs(state, contacts)
                + [float(state.time), float(dt), lo, hi, self._block(hi - lo)])

    def _contact_inputs(self, state: State, contacts: Contacts, dt: float, offset: int, end: int):
        return self._common_inputs(state, contacts, dt, offset, end) + [
                contacts.neighbour_count, contacts.neighbour_index, contacts.shear, contacts.roll,
                contacts.wall_shear, contacts.wall_roll, self._wall_near]

    def compute_forces(self, state: State, contacts: Contacts, dt: float):
        """Contact forces and torques on every sphere of `state` (stored in the state)."""
        self._contact_loads(state, contacts, dt)
        if self._loads_in_thread_buffers():
            ns = self.model.sphere_count

            def reduce(lo, hi):
                return self._recorded(
                    ("sum_loads", lo, hi, id(state.sphere_force)), sum_thread_loads, self._tasks(hi - lo),
                    [ns, self.threads, lo, hi, self._block(hi - lo), *self._thread_loads,
                     self._load_bounds],
                    [state.sphere_force, state.sphere_torque, state.sphere_contact_count])

            self._split(reduce, ns, team=False)  # (sum_thread_loads is not a team kernel)

    def _loads_in_thread_buffers(self) -> bool:
        """Whether _contact_loads leaves the loads in per-thread buffers (threads that scatter)."""
        return self._thread_loads is not None and self.model.sphere_count >= 2 * self.threads

    def _contact_loads(self, state: State, contacts: Contacts, dt: float):
        """The contact loads of every sphere: in the state, or, for threads that scatter, in
        their buffers (summed by compute_forces, or by step()'s integration pass)."""
        m = self.model
        self._posed_walls(state.time)
        outs = [state.sphere_force, state.sphere_torque, state.sphere_contact_count]
        ns = m.sphere_count
        # the arrays that identify a distinct packing (history arrays swap on rebuild)
        ident = (id(state.clump_position), id(state.sphere_position), id(contacts.neighbour_index),
                 id(contacts.shear), id(m.walls))
        if self.scatter:
            self._scatter_forces(state, contacts, dt, ident)
            return
        if self.pair_once:
            self._pair_once_forces(state, contacts, dt, ident)
            return

        def run(lo, hi):
            cmd = self._recorded(("contact", lo, hi) + ident, self._kernel, self._tasks(hi - lo),
                                 self._contact_inputs(state, contacts, dt, lo, hi), outs)
            cmd.set("time", float(state.time))
            cmd.set("dt", float(dt))
            return cmd

        self._split(run, ns, team=False)

    def _block(self, n: int) -> int:
        """Items per launch thread: a CPU launch runs its threads one after another and copies
        every kernel argument per thread, so one thread takes the whole range; a GPU one item."""
        return max(n, 1) if self._cpu else 1

    def _tasks(self, n: int) -> int:
        return -(-n // self._block(n))

    def _split(self, record, n: int, team: bool = True, bounds=None):
        """Launch record(lo, hi) -> recorded launch over [0, n) cut into self.threads ranges,
        the first on this thread and the others on the host-thread team (`team`: a kernel
        with the team arguments, see _team_args) or a persistent pool (Warp's CPU launch is a
        ctypes call that releases the GIL). Every range is recorded here first: recording loads
        the kernel's module, and two threads loading one module at once crashed Warp.
        `bounds`: the cuts (threads + 1 of them) instead of equal ranges."""
        threads = self.threads if n >= 2 * self.threads else 1
        if threads == 1:
            record(0, n).launch()  # (a team kernel's role stays 0: recorded that way)
            return
        if bounds is None:
            bounds = np.linspace(0, n, threads + 1).astype(int)
        cmds = [record(int(bounds[t]), int(bounds[t + 1])) for t in range(threads)]
        if team and self._team_wanted:
            cmds = [c if isinstance(c, _Replay) else _Replay(c, fast=False) for c in cmds]
            self._run_team(cmds, [c.launch for c in cmds])
            return
        self._run_parallel(cmds, lambda c: c.launch())

    def _run_team(self, cmds, calls):
        """calls[t]() for each range t at once on the team: cmds[t] is the team kernel launch
        that call makes (its epoch and role are set here), calls[0] runs on this thread."""
        if self._team is None:
            self._team = kt.HostTeam(self.threads - 1, self.model.device, _Replay, sync=self._sync)
        epoch = self._team.next_epoch()
        for t, cmd in enumerate(cmds):
            cmd.set("sync_epoch", epoch)
            cmd.set("sync_role", kt.ROLE_MAIN if t == 0 else kt.ROLE_MAIN + t)
        self._team.run_phase(epoch, calls[1:], calls[0])

    def _scatter_forces(self, state: State, contacts: Contacts, dt: float, ident: tuple):
        m = self.model
        c = contacts
        ns = m.sphere_count
        threads = self.threads if ns >= 2 * self.threads else 1

        def record(t, lo, hi, loads):
            cmd = self._recorded(
                ("scatter", threads, t) + ident, self._scatter_kernel, self._tasks(hi - lo),
                lambda: (self._common_inputs(state, c, dt, lo, hi) + [
                    c.neighbour_count, c.neighbour_index, self._lower_count, c.shear, c.roll,
                    c.wall_shear, c.wall_roll, self._wall_near, *self._no_records, 0, self._no_scratch],
                    list(loads) + self._team_args()))
            cmd.set("time", float(state.time))
            cmd.set("dt", float(dt))
            return cmd

        if threads == 1:
            loads = (state.sphere_force, state.sphere_torque, state.sphere_contact_count)
            cmd = record(0, 0, ns, loads)
            # the kernel adds partners' reactions into these before each sphere's own turn
            self._zero(loads)
            cmd.launch()
            self._last_scatter = (cmd, loads)   # (for the fast step's plan)
            return
        # thread t scatters into its own buffers: its range and the part of its buffer it
        # writes are set at each rebuild (_update_load_bounds)
        if self._thread_views is None:
            self._thread_views = [tuple(a[t * ns:(t + 1) * ns] for a in self._thread_loads)
                                  for t in range(threads)]
        if self._thread_tails is None:
            self._update_load_bounds(c)
        tasks = []
        for t, ((lo, hi), views) in enumerate(zip(self._contact_split, self._thread_views)):
            cmd = record(t, lo, hi, views)
            cmd.set("offset", lo)
            cmd.set("end", hi)
            cmd.set("block", self._block(hi - lo))
            tasks.append((cmd, self._thread_tails[t]))

        def run(task):
            cmd, tails = task
            if self._raw_zero:
                for ptr, size in tails:
                    ctypes.memset(ptr, 0, size)
            else:
                first, end = self._thread_zero[tasks.index(task)]
                for a in self._thread_loads:
                    a[first:end].zero_()
            cmd.launch()

        if self._team_wanted:
            self._run_team([cmd for cmd, _ in tasks], [lambda task=task: run(task) for task in tasks])
        else:
            self._run_parallel(tasks, run)
        # the integration pass sums the threads' buffers (step(): no pass of its own for it)

    def _run_parallel(self, tasks, fn):
        """fn(task) for each task, the first on this thread, the others on the pool."""
        if self._pool is None:
            from concurrent.futures import ThreadPoolExecutor

            self._pool = ThreadPoolExecutor(max_workers=self.threads - 1,
                                            thread_name_prefix="warpdem-solver")
        futures = [self._pool.submit(fn, t) for t in tasks[1:]]
        fn(tasks[0])
        for f in futures:
            f.result()

    def _pair_once_forces(self, state: State, contacts: Contacts, dt: float, ident: tuple):
        m = self.model
        c = contacts
        slots_out = [self._slot_force, self._slot_torque_i, self._slot_torque_j, self._slot_touch]

        def pairs(lo, hi):
            cmd = self._recorded(
                ("pairs", lo, hi) + ident, self._pair_kernel, self._tasks(hi - lo),
                self._law_inputs() + [self.slots] + self._body_inputs(state, c) + [float(dt), lo, hi,
                 self._block(hi - lo), c.neighbour_count,
                 c.neighbour_index, self._lower_count, c.shear, c.roll], slots_out)
            cmd.set("dt", float(dt))
            return cmd

        def gather(lo, hi):
            cmd = self._recorded(
                ("gather", lo, hi) + ident, self._gather_kernel, self._tasks(hi - lo),
                self._common_inputs(state, c, dt, lo, hi) + [
                 c.neighbour_count, self._lower_count, self._reverse] + slots_out
                + [c.wall_shear, c.wall_roll, self._wall_near],
                [state.sphere_force, state.sphere_torque, state.sphere_contact_count])
            cmd.set("time", float(state.time))
            cmd.set("dt", float(dt))
            return cmd

        ns = m.sphere_count
        self._split(pairs, ns, team=False)  # every pair's slot is written before any sphere gathers
        self._split(gather, ns, team=False)

    def step(self, state_in: State, state_out: State, control: Control | None, contacts: Contacts,
             dt: float):
        """Advance state_in by dt into state_out (sphere positions of state_in must be current)."""
        if self._fast_step(state_in, state_out, contacts, dt):
            return
        m = self.model
        prof = self.profile
        t0 = _time.perf_counter() if prof else 0.0
        self._maybe_rebuild(state_in, contacts)
        if prof:
            wp.synchronize_device(m.device)
            t1 = _time.perf_counter()
            self.timings["broadphase"] += t1 - t0
        self._contact_loads(state_in, contacts, dt)
        if prof:
            wp.synchronize_device(m.device)
            t2 = _time.perf_counter()
            self.timings["contact"] += t2 - t1
        # one pass: integrate, place the spheres of the new pose, flag a half-skin move; after
        # threads that scattered into their own buffers it also sums those (in thread order)
        # and stores the sums in state_in's loads
        loads = (state_in.sphere_force, state_in.sphere_torque, state_in.sphere_contact_count)
        copies, cuts = 1, None
        if self._loads_in_thread_buffers():
            loads, copies, cuts = self._thread_loads, self.threads, self._integration_cuts
        self._split(lambda lo, hi: self._integrate_cmd(state_in, state_out, contacts, dt, lo, hi, loads, copies,
                                                       None if cuts is None else cuts.index(lo)),
                    m.clump_capacity, bounds=cuts)
        if state_out.clump_active is not state_in.clump_active:
            wp.copy(state_out.clump_active, state_in.clump_active)
        self._checked_state = state_out
        state_out.time = state_in.time + dt
        if prof:
            wp.synchronize_device(m.device)
            self.timings["integrate"] += _time.perf_counter() - t2

    def step_many(self, state_a: State, state_b: State, control: Control | None, contacts: Contacts,
                  dt: float, n: int) -> int:
        """Up to n steps of dt, the states ping-ponging (a -> b -> a ...); returns the number
        taken, k >= 1 for n >= 1 (fewer than n where a neighbour-list rebuild is due: call again).
        The newest state is then state_b when k is odd, else state_a. On one CPU thread with the
        scatter kernel (and `fused`) the k steps are one launch (kernels_fused.py), the same steps
        as k calls of step() bit for bit; otherwise this is one step()."""
        if n <= 0:
            return 0
        if (n > 1 and self.fused and self._team_wanted and self._loads_in_thread_buffers() and not self.profile
                and state_b.clump_active is state_a.clump_active):
            return self._team_steps(state_a, state_b, contacts, dt, n)
        if (n == 1 or not (self.fused and self._fast_ok) or self.profile
                or state_b.clump_active is not state_a.clump_active):
            self.step(state_a, state_b, control, contacts, dt)
            return 1
        m = self.model
        self._maybe_rebuild(state_a, contacts)
        c = contacts
        packed, records = self._records()
        scratch = self._scratch(0) if packed else self._no_scratch
        key = ("fused", id(state_a.clump_position), id(state_a.sphere_position), id(state_b.clump_position),
               id(c.neighbour_index), id(c.shear), id(c.reference_position), id(m.walls), packed, id(scratch),
               self._lone_spheres)
        states = [(st.clump_position, st.clump_orientation, st.clump_velocity, st.clump_angular_velocity,
                   st.sphere_position, st.sphere_force, st.sphere_torque, st.sphere_contact_count)
                  for st in (state_a, state_b)]
        cmd = self._recorded(
            key, fused_steps_kernel(self.law), 1,
            lambda: (self._law_inputs() + [m.walls, self._posed_walls(), int(self._posed[2]), m.wall_count,
                                           self.slots, m.clump_sphere_start,
                                           m.clump_sphere_count, m.gravity, m.sphere_offset, m.sphere_count,
                                           m.clump_capacity, *states[0], *states[1], state_a.clump_active,
                                           c.clump_contact_count, c.neighbour_count, c.neighbour_index,
                                           self._lower_count, c.shear, c.roll, c.wall_shear, c.wall_roll,
                                           self._wall_near, c.reference_position, 0.5 * self.skin,
                                           c.rebuild_flag, 0, 0.0, 0.0, 0.0, 0, 0.0, 0.0,
                                           int(self.sphere_orientation), *records, int(packed), self._lone_spheres, scratch],
                     [self._steps_done, self._sync]))
        budget = self._wall_budget
        for name, value in (("n_steps", int(n)), ("t0", float(state_a.time)), ("dt", float(dt)),
                            ("dt64", float(dt)), ("has_budget", int(budget is not None)),
                            ("built_at", float(self._built_at)), ("budget", float(budget or 0.0))):
            cmd.set(name, value)
        cmd.launch()
        self._posed = self._posed[:3] + (None,)   # posed in the kernel, at its last step's time
        k = int(self._host_view(self._steps_done)[0])
        pair = (state_a, state_b)
        for i in range(k):   # the clocks, as k calls of step() advance them
            pair[(i + 1) % 2].time = pair[i % 2].time + dt
        self._checked_state = pair[k % 2]
        return k

    @property
    def _lone_spheres(self) -> int:
        """1 where the integration runs kernels_integrate.integrate_lone_spheres."""
        return int(self.native_lone_spheres and self._all_lone)

    def _records(self) -> tuple[bool, tuple]:
        """(whether the fused steps read partners from packed records, the records or stand-ins)."""
        packed = bool(self.pack_partners)
        if not packed:
            return False, self._no_records
        m = self.model
        if self._partner_records is None:
            self._partner_records = (wp.zeros(m.sphere_count, dtype=SphereRecord, device=m.device),
                                     wp.zeros(m.clump_capacity, dtype=ClumpRecord, device=m.device))
        return True, self._partner_records

    def _scratch(self, member: int):
        """Launch thread `member`'s buffers for the vector law (kernels_vector_law), or stand-ins
        where it is off or does not support this law."""
        if not (self.vector_law and kv.supports(self.law)):
            return self._no_scratch
        if self._pair_scratch is None:
            capacity = kv.scratch_capacity(self.slots)
            self._pair_scratch = [kv.make_scratch(capacity, self.model.device) for _ in range(max(self.threads, 1))]
        return self._pair_scratch[member]

    def _team_steps(self, state_a: State, state_b: State, contacts: Contacts, dt: float, n: int) -> int:
        """step_many on the host-thread team: up to n steps in one launch per team member
        (kernels_fused.team_fused_steps_kernel), the same bits as n calls of step()."""
        m = self.model
        self._maybe_rebuild(state_a, contacts)
        if self._thread_tails is None:
            self._update_load_bounds(contacts)
        c = contacts
        posed = self._posed_walls()
        moving = int(self._posed[2])
        if self._member_walls[0] is not m.walls:
            copies = [wp.zeros(m.walls.shape[0], dtype=m.walls.dtype, device=m.device) if moving else m.walls
                      for _ in range(self.threads - 1)]
            self._member_walls = (m.walls, [posed] + copies)
        states = [(st.clump_position, st.clump_orientation, st.clump_velocity, st.clump_angular_velocity,
                   st.sphere_position, st.sphere_force, st.sphere_torque, st.sphere_contact_count)
                  for st in (state_a, state_b)]
        ns = m.sphere_count
        if self._thread_views is None:
            self._thread_views = [tuple(a[t * ns:(t + 1) * ns] for a in self._thread_loads)
                                  for t in range(self.threads)]
        cuts = self._integration_cuts or list(np.linspace(0, m.clump_capacity, self.threads + 1).astype(int))
        bounds = self._host_view(self._load_bounds)
        budget = self._wall_budget
        packed, records = self._records()
        cmds = []
        for t in range(self.threads):
            key = ("team_fused", t, id(state_a.clump_position), id(state_a.sphere_position),
                   id(state_b.clump_position), id(c.neighbour_index), id(c.shear), id(c.reference_position),
                   id(m.walls), packed, self.vector_law, self._lone_spheres)
            cmd = self._recorded(
                key, team_fused_steps_kernel(self.law), 1,
                lambda t=t: (self._law_inputs() + [
                    m.walls, self._member_walls[1][t], moving, m.wall_count, self.slots, m.clump_sphere_start,
                    m.clump_sphere_count, m.gravity, m.sphere_offset, ns, *states[0], *states[1],
                    state_a.clump_active, c.clump_contact_count, c.neighbour_count, c.neighbour_index,
                    self._lower_count, c.shear, c.roll, c.wall_shear, c.wall_roll, self._wall_near,
                    c.reference_position, 0.5 * self.skin, c.rebuild_flag, *self._thread_views[t],
                    0, 0, 0, 0, 0, 0, *self._thread_loads, self.threads, self._load_bounds,
                    0, 0.0, 0.0, 0.0, 0, 0.0, 0.0, int(self.sphere_orientation), *records, int(packed),
                    self._lone_spheres, self._scratch(t) if packed else self._no_scratch],
                    [self._steps_done, *self._team_args()]))
            lo, hi = self._contact_split[t]
            for name, value in (("zero_first", int(bounds[2 * t])), ("zero_end", int(bounds[2 * t + 1])),
                                ("first_i", lo), ("end_i", hi), ("first_c", int(cuts[t])),
                                ("end_c", int(cuts[t + 1])), ("n_steps", int(n)), ("t0", float(state_a.time)),
                                ("dt", float(dt)), ("dt64", float(dt)), ("has_budget", int(budget is not None)),
                                ("built_at", float(self._built_at)), ("budget", float(budget or 0.0))):
                cmd.set(name, value)
            cmds.append(cmd)
        sync = self._host_view(self._sync)
        sync[kt.barrier_slot(self.threads - 1, 0):] = 0   # (no member is in a team kernel now)
        self._run_team(cmds, [cmd.launch for cmd in cmds])
        self._posed = self._posed[:3] + (None,)   # posed in the kernel, at its last step's time
        done = self._host_view(self._steps_done)[: self.threads]
        k = int(done[0])
        if not (done == k).all():
            raise RuntimeError(f"team steps: the members took different numbers of steps {done.tolist()}")
        pair = (state_a, state_b)
        for i in range(k):   # the clocks, as k calls of step() advance them
            pair[(i + 1) % 2].time = pair[i % 2].time + dt
        self._checked_state = pair[k % 2]
        return k

    def _integrate_cmd(self, state_in: State, state_out: State, contacts: Contacts, dt: float, lo: int,
                       hi: int, loads, copies: int, part: int | None = None):
        """The integration launch over the clumps [lo, hi); `part`: the range is the part-th of
        cuts that change at rebuilds (one launch per part, its range set here, so that new
        cuts record nothing)."""
        m = self.model
        where = (lo, hi) if part is None else ("part", part)
        cmd = self._recorded(
            ("integrate", *where, copies, id(state_in.clump_position), id(state_out.clump_position),
             id(contacts.reference_position), self._lone_spheres),
            ki.integrate_clumps, self._tasks(hi - lo),
            lambda: ([m.clump_mass, m.clump_inertia, m.clump_sphere_start, m.clump_sphere_count,
                      m.gravity, state_in.clump_position, state_in.clump_orientation,
                      state_in.clump_velocity, state_in.clump_angular_velocity,
                      state_in.clump_active, *loads, copies, m.sphere_count, self._load_bounds, float(dt),
                      lo, hi, self._block(hi - lo), m.sphere_offset, contacts.reference_position,
                      0.5 * self.skin],
                     [state_out.clump_position, state_out.clump_orientation,
                      state_out.clump_velocity, state_out.clump_angular_velocity,
                      state_out.sphere_position, contacts.rebuild_flag, contacts.clump_contact_count,
                      state_in.sphere_force, state_in.sphere_torque, state_in.sphere_contact_count,
                      int(self.sphere_orientation), *self._no_records, 0, self._lone_spheres,
                      *self._team_args()]))
        cmd.set("dt", float(dt))
        if part is not None:
            cmd.set("offset", lo)
            cmd.set("end", hi)
            cmd.set("block", self._block(hi - lo))
        return cmd

    def _fast_step(self, state_in: State, state_out: State, contacts: Contacts, dt: float) -> bool:
        """The common CPU step (one thread, the scatter kernel, no profiling) from a plan kept
        per set of arrays: the same two recorded launches step() makes, with the same
        arguments, so the same bits, but without rebuilding keys and closures at every step
        (more Python a step than a 100-sphere model's kernels take). False (nothing done) where step() takes its general path."""
        if (not self._fast_ok or not self._raw_zero or self.profile
                or state_out.clump_active is not state_in.clump_active):
            return False
        m = self.model
        self._maybe_rebuild(state_in, contacts)   # (may swap the contact arrays: keyed after it)
        key = (id(state_in.clump_position), id(state_in.sphere_position), id(state_out.clump_position),
               id(contacts.neighbour_index), id(contacts.shear), id(contacts.reference_position), id(m.walls))
        plan = self._plans.get(key)
        if plan is None:
            # this step the general way, which records the launches; the plan keeps them
            self._last_scatter = None
            self._contact_loads(state_in, contacts, dt)
            if self._last_scatter is None:
                raise RuntimeError("fast step: the contact loads did not take the single-thread scatter path")
            contact, loads = self._last_scatter
            memsets = tuple(self._memsets[id(a)] for a in loads)   # (array, pointer, bytes)
            integrate = self._integrate_cmd(state_in, state_out, contacts, dt, 0, m.clump_capacity, loads, 1)
            self._plans[key] = (contact, tuple((h[1], h[2]) for h in memsets if h[2]), memsets, integrate)
        else:
            contact, zero, _arrays, integrate = plan
            self._posed_walls(state_in.time)
            contact.set("time", float(state_in.time))
            contact.set("dt", float(dt))
            for ptr, size in zero:   # the kernel adds partners' reactions into these
                _memset(ptr, 0, size)
            contact.launch()
            integrate.set("dt", float(dt))
        integrate.launch()
        self._checked_state = state_out
        state_out.time = state_in.time + dt
        return True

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
