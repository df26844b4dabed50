"""Where the fused one-thread step spends its time, instruction by instruction (Linux `perf`).

    python tools/profile_fused_perf.py [--n 10000] [--steps 2000] [--before 5000] [--top 30] [--regions 0x200]

Pours and settles the benchmark's box (tools/bench_vs_liggghts.py, one thread; `--before` steps,
0 for the free fall at the pour's start, after 50 steps), then samples
the process with `perf record -e cpu-clock` while it runs `--steps` fused steps. Warp loads its
CPU kernels from an object file into memory of its own (no symbols for perf), so this maps each
sample to the fused kernel's object file in Warp's kernel cache: the sample's address less the
kernel's entry point (Warp's hook) is an offset into the object's code, which `objdump -d` lists.
It prints the share of samples in the fused kernel, the hottest regions of `--regions` bytes and
the hottest instructions with the one before each (cpu-clock samples land on the instruction
after a stall). Tools needed: `perf` and `objdump` (Debian linux-perf, binutils); perf's
software clock works in VMs without hardware counters. tools/PERFORMANCE.md entry 58 reads
such a profile.
"""
import argparse
import bisect
import collections
import ctypes
import glob
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import bench_vs_liggghts as bench  # noqa: E402
from profile_contact import make_sim  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=10_000, help="spheres")
    ap.add_argument("--steps", type=int, default=2000, help="fused steps sampled")
    ap.add_argument("--before", type=int, default=5000, help="steps run before sampling (5000: the settled bed)")
    ap.add_argument("--top", type=int, default=30, help="hottest instructions shown")
    ap.add_argument("--regions", type=lambda v: int(v, 0), default=0x200, help="region size [bytes]")
    args = ap.parse_args()
    for tool in ("perf", "objdump"):
        if shutil.which(tool) is None:
            sys.exit(f"{tool} not found: install it (Debian: linux-perf, binutils)")

    import warp as wp

    from warpdem.engine.solver.kernels_step import fused_steps_kernel

    positions, box = bench.initial_lattice(args.n)
    sim = make_sim(positions, box, {"threads": 1})
    sim.step(max(args.before, 50))   # (at least a few: the fused kernel is loaded by its first launch)
    if args.before > 0:
        sim.solver.request_rebuild()
        sim.step(20)

    kernel = fused_steps_kernel(sim.solver.law)
    module_exec = next(iter(kernel.module.execs.values()))
    entry = ctypes.cast(module_exec.get_kernel_hooks(kernel).forward, ctypes.c_void_p).value
    mangled = module_exec.get_kernel_mangled_name(kernel)
    objects = [o for o in glob.glob(os.path.join(wp.config.kernel_cache_dir, "wp_fused_steps_kernel*", "*.o"))
               if mangled + "_cpu_forward" in subprocess.run(["objdump", "-t", o], capture_output=True,
                                                             text=True).stdout]
    if not objects:
        sys.exit(f"no object file in {wp.config.kernel_cache_dir} holds {mangled}_cpu_forward")
    symbols = subprocess.run(["objdump", "-t", objects[0]], capture_output=True, text=True).stdout
    entry_offset = next(int(line.split()[0], 16) for line in symbols.splitlines()
                        if line.endswith(mangled + "_cpu_forward"))
    base = entry - entry_offset

    with tempfile.TemporaryDirectory() as tmp:
        data = os.path.join(tmp, "perf.data")
        perf = subprocess.Popen(["perf", "record", "-e", "cpu-clock", "-F", "2999", "-p", str(os.getpid()),
                                 "-o", data], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        time.sleep(1.0)   # (perf attaches)
        t0 = time.perf_counter()
        sim.step(args.steps)
        elapsed = time.perf_counter() - t0
        perf.send_signal(signal.SIGINT)
        perf.wait()
        ips = [int(x, 16) for x in subprocess.run(["perf", "script", "-i", data, "-F", "ip"], capture_output=True,
                                                  text=True).stdout.split()]
    listing = subprocess.run(["objdump", "-d", "--no-show-raw-insn", objects[0]], capture_output=True,
                             text=True).stdout
    code = {}
    for line in listing.splitlines():
        m = re.match(r"\s+([0-9a-f]+):\s+(.*)", line)
        if m:
            code[int(m.group(1), 16)] = m.group(2).strip()
    offsets = sorted(code)
    size = offsets[-1] + 16 if offsets else 0
    inside = collections.Counter(ip - base for ip in ips if 0 <= ip - base < size)
    total = sum(inside.values())
    print(f"{args.n} spheres, {args.steps} fused steps: {args.n * args.steps / elapsed / 1e6:.2f} M particle-steps/s "
          f"(sampled); {len(ips)} samples, {total} ({100 * total / max(len(ips), 1):.1f} %) in the fused kernel "
          f"({objects[0]})")
    if not total:
        return
    regions = collections.Counter()
    for off, k in inside.items():
        regions[off // args.regions] += k
    print(f"\nregions of {args.regions:#x} bytes with >= 1 % of the kernel's samples:")
    for r in sorted(regions):
        if regions[r] >= 0.01 * total:
            print(f"  {r * args.regions:#7x}-{(r + 1) * args.regions - 1:#7x} {100 * regions[r] / total:5.1f} %")
    print(f"\nthe {args.top} hottest instructions (and the one before each):")
    for off, k in inside.most_common(args.top):
        i = bisect.bisect_left(offsets, off)
        before = code.get(offsets[i - 1], "") if i > 0 else ""
        print(f"  {off:#7x} {100 * k / total:5.2f} %  {code.get(off, '?')[:60]:60s} | {before[:60]}")


if __name__ == "__main__":
    main()
