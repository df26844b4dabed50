"""Host-thread team for the CPU: hands a step's phases to worker threads without sleeping.

Warp's CPU launch runs on the calling thread and releases the GIL, so several Python threads
can each run a kernel over their own range at once. Handing the ranges to a thread pool and
waiting for them costs a futex sleep and wake-up on each side per hand-off, a large share of
a step per phase (tools/PERFORMANCE.md, entry 13).

Here the threads never sleep between phases; they spin in native code (``wp.func_native`` with
C++ atomics: Warp's own CPU atomics are plain loads and stores), and they take turns at the GIL
so that no thread ever waits for it:

* a worker spins in ``worker_wait`` (GIL released) until the main thread publishes the phase's
  epoch (GO), then runs its task (Python, then its kernel over its range), whose last statement
  publishes DONE, and returns to ``worker_wait``, whose first statement publishes WAITING;
* the main thread's own kernel publishes GO as its first statement (so the GIL is already free
  when a worker wakes) and, after its own range, spins until every worker is DONE *and* back in
  ``worker_wait`` (so the GIL is free when the main thread takes it again).

At any moment at most one thread runs Python. A worker that spins longer than IDLE_SPINS (the
simulation paused for output, analysis, another run) goes to sleep on a condition variable and
is woken by the next phase (the slow path, once). The sums each thread computes are
those of the pool path, so results are bit-identical to it.
"""

from __future__ import annotations

import threading

import warp as wp

from warpdem.engine.native import cpu_only

# slots of the sync array, each on its own 64-byte cache line (16 int32) to avoid false sharing
LINE = 16
SLOT_GO = 0
SLOT_FAILED = 1


def done_slot(worker: int) -> int:
    """Offset in the sync array of worker k's DONE epoch (k >= 1)."""
    return (2 + 2 * (worker - 1)) * LINE


def waiting_slot(worker: int) -> int:
    """Offset of worker k's WAITING epoch (the phase its worker_wait waits for)."""
    return (3 + 2 * (worker - 1)) * LINE


def barrier_slot(workers: int, member: int) -> int:
    """Offset of team member m's barrier count (m = 0 the main thread, k >= 1 worker k)."""
    return (2 + 2 * max(workers, 1) + member) * LINE


def sync_size(workers: int) -> int:
    return barrier_slot(workers, max(workers, 1) + 1)


#: spins (each a pause instruction) a worker waits for the next phase before it
#: sleeps, and the main thread waits for the workers before it reports them lost
IDLE_SPINS = 2_000_000
LOST_SPINS = 2_000_000_000

# roles in a team kernel launch
ROLE_NONE = 0   # no team (one thread, a GPU, or the pool path)
ROLE_MAIN = 1   # publishes GO first, then waits for every worker after its own range
# worker k (1-based) has role 1 + k: publishes DONE after its range


# (host threads only: on a GPU no kernel runs with a team role, and CUDA has no __atomic_*
# builtins, so there the functions trap: warpdem.engine.native)
@wp.func_native(cpu_only("""
int* p = (int*)flag.data;
long long n = 0;
while (__atomic_load_n(p + slot, __ATOMIC_ACQUIRE) < target) {
#if defined(__x86_64__) || defined(__i386__)
    __builtin_ia32_pause();
#endif
    if (++n > max_spins) return 0;
}
""") + "return 1;\n")
def spin_until(flag: wp.array(dtype=wp.int32), slot: int, target: int, max_spins: wp.int64) -> int:
    ...


@wp.func_native(cpu_only("""
__atomic_store_n(((int*)flag.data) + slot, value, __ATOMIC_RELEASE);
"""))
def publish(flag: wp.array(dtype=wp.int32), slot: int, value: int):
    ...


@wp.func
def team_begin(sync: wp.array(dtype=wp.int32), epoch: int, role: int):
    """First statement of a team kernel: the main thread releases the workers."""
    if role == ROLE_MAIN:
        publish(sync, SLOT_GO * LINE, epoch)


@wp.func
def team_end(sync: wp.array(dtype=wp.int32), epoch: int, role: int, workers: int):
    """Last statement of a team kernel: a worker reports DONE; the main thread waits until every
    worker is DONE and back in worker_wait (then none of them holds or wants the GIL)."""
    if role == ROLE_MAIN:
        for k in range(1, workers + 1):
            ok = spin_until(sync, (2 + 2 * (k - 1)) * LINE, epoch, wp.int64(LOST_SPINS))
            ok = ok * spin_until(sync, (3 + 2 * (k - 1)) * LINE, epoch + 1, wp.int64(LOST_SPINS))
            if ok == 0:
                sync[SLOT_FAILED * LINE] = 1
    elif role > ROLE_MAIN:
        publish(sync, (2 + 2 * (role - 2)) * LINE, epoch)


@wp.func
def team_barrier(sync: wp.array(dtype=wp.int32), workers: int, member: int, count: int) -> int:
    """Every team member waits here until all have arrived `count` times (counts start at 0
    with each phase: the host zeroes them). Between the phases of one team kernel (a step's
    contacts and its integration): no hand-off through Python. 1, or 0 if a member is lost.
    A team of one (no workers: the one-thread fused steps) passes at once, in plain Warp."""
    if workers == 0:
        return 1
    base = (2 + 2 * wp.max(workers, 1)) * LINE
    publish(sync, base + member * LINE, count)
    ok = int(1)
    for other in range(workers + 1):
        if other != member:
            ok = ok * spin_until(sync, base + other * LINE, count, wp.int64(LOST_SPINS))
    return ok


@wp.kernel(enable_backward=False)
def worker_wait(sync: wp.array(dtype=wp.int32), worker: int, epoch: int, max_spins: wp.int64,
                ok: wp.array(dtype=wp.int32)):
    publish(sync, (3 + 2 * (worker - 1)) * LINE, epoch)
    ok[0] = spin_until(sync, SLOT_GO * LINE, epoch, max_spins)


@wp.kernel(enable_backward=False)
def publish_kernel(sync: wp.array(dtype=wp.int32), slot: int, value: int):
    publish(sync, slot, value)


class HostTeam:
    """`workers` persistent threads that run the per-step phases' other ranges (see module).

    run_phase(epoch, tasks, main): tasks[k-1]() is worker k's part (Python that ends in a team
    kernel launched with role 1 + k and this epoch, or any launches followed by
    report_done(k, epoch)); main() launches the main thread's team kernel (role ROLE_MAIN).
    """

    def __init__(self, workers: int, device, sync: wp.array | None = None):
        self.workers = int(workers)
        self.sync = sync if sync is not None else wp.zeros(sync_size(self.workers), dtype=wp.int32,
                                                           device=device)
        self.sync.zero_()
        self.epoch = 0
        self._tasks: list = [None] * self.workers
        self._errors: list = []
        self._cond = threading.Condition()
        self._requested = 0
        self._sleeping = [False] * self.workers
        self._closed = False
        self._done = [wp.launch(publish_kernel, 1, inputs=[self.sync, done_slot(k + 1), 0], device=device,
                                record_cmd=True) for k in range(self.workers)]
        self._threads = []
        for k in range(1, self.workers + 1):
            ok = wp.zeros(1, dtype=wp.int32, device=device)
            wait = wp.launch(worker_wait, 1, inputs=[self.sync, k, 0, wp.int64(IDLE_SPINS), ok], device=device,
                             record_cmd=True)
            t = threading.Thread(target=self._work, args=(k, wait, ok), name=f"warpdem-team-{k}",
                                 daemon=True)
            self._threads.append(t)
        for t in self._threads:
            t.start()

    def next_epoch(self) -> int:
        self.epoch += 1
        return self.epoch

    def report_done(self, worker: int, epoch: int):
        cmd = self._done[worker - 1]
        cmd.set_param_by_name("value", epoch)
        cmd.launch()

    def run_phase(self, epoch: int, tasks, main):
        with self._cond:
            for k, task in enumerate(tasks):
                self._tasks[k] = task
            self._requested = epoch
            if any(self._sleeping):
                self._cond.notify_all()
        main()
        if int(self.sync.numpy()[SLOT_FAILED * LINE]) != 0:
            raise RuntimeError("solver worker threads did not finish a phase (lost); see the log")
        if self._errors:
            err = self._errors.pop(0)
            self._errors.clear()
            raise err

    def _work(self, k: int, wait, ok):
        epoch = 1
        ok_host = ok.numpy()  # (a view on the CPU)
        while True:
            wait.set_param_by_name("epoch", epoch)
            wait.launch()
            if ok_host[0] == 0:
                # idle: sleep until a phase with this epoch is requested (or the team closes)
                with self._cond:
                    while self._requested < epoch and not self._closed:
                        self._sleeping[k - 1] = True
                        self._cond.wait()
                    self._sleeping[k - 1] = False
                if self._closed:
                    return
                continue
            if self._closed:
                return
            task = self._tasks[k - 1]
            try:
                task()
            except BaseException as err:  # noqa: BLE001 - handed to the main thread
                self._errors.append(err)
                self.report_done(k, epoch)
            epoch += 1

    def close(self):
        """Stop the workers (they leave at their next wake-up)."""
        with self._cond:
            self._closed = True
            self._cond.notify_all()
        # release any spinning worker: GO beyond every epoch
        wp.launch(publish_kernel, 1, inputs=[self.sync, SLOT_GO * LINE, 2 ** 30], device=self.sync.device)
