"""Probe, not an engine variant: what the contact kernel would gain if the data a partner read
touches were packed into records (tools/PERFORMANCE.md entry 55).

    python tools/probe_partner_layout.py [--n 10000] [--rounds 9]

Pours the benchmark's box (tools/bench_vs_liggghts.py, one thread, 5,000 steps) and, on its
settled bed's half lists, times kernels that evaluate the same pair law (Hertz, Mindlin, type A;
a stand-alone copy of the engine's scatter loop without walls) alone, 50 launches per round,
alternating, CPU time:

* `unpacked`: the engine's layout, the partner read from 11 arrays and its loads in 3;
* `packed`: a sphere record (position, radius, clump, material; 24 B), a clump record (position,
  velocity, angular velocity, inertia, mass, contact count, active; 60 B): the engine's
  `SphereRecord` / `ClumpRecord` (entry 56), and a load record;
* `engine`: the solver's own contact pass (walls and the zeroing included), for scale;
* `views`: the engine's kernel on strided views into packed buffers (model constants in two
  records, the clump's position, velocity and angular velocity in a third, the loads in a fourth):
  what a change of allocation alone, no kernel code, would give;
* `pack pass`: one kernel copying the state into the records (the cost of packing every step).

It checks that every variant gives the unpacked kernel's loads bit for bit, and prints each
figure (best and median ms) and the ratios unpacked / packed and unpacked / views.
"""
import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np
import warp as wp

sys.path.insert(0, str(Path(__file__).resolve().parent))
import bench_vs_liggghts as bench  # noqa: E402
from profile_contact import make_sim  # noqa: E402

from warpdem.engine.contact.models import _hertz_normal, _mindlin_tangential, _rolling_type_a  # noqa: E402
from warpdem.engine.solver.kernels_contact import guard_inertia, pack_partner_records  # noqa: E402
from warpdem.types import ClumpRecord as ClumpRec  # noqa: E402
from warpdem.types import SphereRecord as SphereRec  # noqa: E402

ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
ap.add_argument("--n", type=int, default=10_000, help="spheres")
ap.add_argument("--rounds", type=int, default=9, help="alternating rounds of 50 launches")
args = ap.parse_args()
N, ROUNDS = args.n, args.rounds

positions, box = bench.initial_lattice(N)
sim = make_sim(positions, box, {"threads": 1})
sim.step(5000)
sim.solver.request_rebuild()
sim.step(20)
m, s, c = sim.model, sim.state, sim.contacts
slots = c.slots
lower = sim.solver._lower_count
dt = float(sim.dt)


@wp.func
def law(delta: float, n: wp.vec3, v_rel: wp.vec3, w_rel: wp.vec3, r_star: float, m_star: float,
        lever_i: float, lever_j: float, e_star: float, g_star: float, beta: float, mu_s: float,
        mu_r: float, shear: wp.vec3, dt: float, i_guard: float):
    vn = wp.dot(v_rel, n)
    vt = v_rel - vn * n
    f_rep, k_sec = _hertz_normal(delta, vn, r_star, m_star, e_star, beta)
    ft, sh = _mindlin_tangential(vt, n, delta, r_star, m_star, g_star, beta, mu_s, f_rep, shear, dt)
    ti, r0 = _rolling_type_a(n, w_rel, f_rep, k_sec, lever_i, r_star, 0.0, mu_r, wp.vec3(0.0), dt, i_guard)
    tj, r1 = _rolling_type_a(-n, -w_rel, f_rep, k_sec, lever_j, r_star, 0.0, mu_r, wp.vec3(0.0), dt, i_guard)
    return -f_rep * n + ft, ti, tj, sh


@wp.kernel(enable_backward=False)
def unpacked(sphere_clump: wp.array(dtype=wp.int32), sphere_radius: wp.array(dtype=float),
             sphere_material: wp.array(dtype=wp.int32), clump_mass: wp.array(dtype=float),
             clump_inertia: wp.array(dtype=wp.vec3), pe: wp.array(dtype=float), pg: wp.array(dtype=float),
             pb: wp.array(dtype=float), pm: wp.array(dtype=float), pr: wp.array(dtype=float), nmat: int,
             clump_position: wp.array(dtype=wp.vec3), clump_velocity: wp.array(dtype=wp.vec3),
             clump_angular_velocity: wp.array(dtype=wp.vec3), clump_active: wp.array(dtype=wp.int32),
             clump_contact_count: wp.array(dtype=wp.int32), sphere_position: wp.array(dtype=wp.vec3),
             neighbour_count: wp.array(dtype=wp.int32), neighbour_index: wp.array(dtype=wp.int32),
             lower_count: wp.array(dtype=wp.int32), shear: wp.array(dtype=wp.vec3), slots: int, ns: int, dt: float,
             force_out: wp.array(dtype=wp.vec3), torque_out: wp.array(dtype=wp.vec3), count_out: wp.array(dtype=wp.int32)):
    for i in range(ns):
        ci = sphere_clump[i]
        force = force_out[i]
        torque = torque_out[i]
        contacts = count_out[i]
        pi = sphere_position[i]
        ri = sphere_radius[i]
        xi = clump_position[ci]
        vi = clump_velocity[ci]
        wi = clump_angular_velocity[ci]
        mi = clump_mass[ci]
        inert_i = clump_inertia[ci]
        imin_i = wp.min(inert_i[0], wp.min(inert_i[1], inert_i[2]))
        n_i = float(wp.max(clump_contact_count[ci], 1))
        mat_i = sphere_material[i]
        for k in range(i * slots + lower_count[i], i * slots + neighbour_count[i]):
            j = neighbour_index[k]
            rj = sphere_radius[j]
            dvec = sphere_position[j] - pi
            r_sum = ri + rj
            d2 = wp.dot(dvec, dvec)
            touch = int(0)
            cj = int(0)
            dist = float(0.0)
            if d2 < r_sum * r_sum:
                cj = sphere_clump[j]
                dist = wp.sqrt(d2)
                if dist > 0.0 and clump_active[cj] != 0:
                    touch = 1
            if touch == 0:
                shear[k] = wp.vec3(0.0)
            else:
                delta = r_sum - dist
                n = dvec / dist
                cp = pi + n * (ri - 0.5 * delta)
                xj = clump_position[cj]
                wj = clump_angular_velocity[cj]
                v_rel = (vi + wp.cross(wi, cp - xi)) - (clump_velocity[cj] + wp.cross(wj, cp - xj))
                mj = clump_mass[cj]
                li = wp.length(cp - xi)
                lj = wp.length(cp - xj)
                ig = guard_inertia(imin_i, clump_inertia[cj], n_i, clump_contact_count[cj])
                p = mat_i * nmat + sphere_material[j]
                f, ti, tj, sh = law(delta, n, v_rel, wi - wj, ri * rj / r_sum, mi * mj / (mi + mj), li, lj,
                                    pe[p], pg[p], pb[p], pm[p], pr[p], shear[k], dt, ig)
                shear[k] = sh
                force += f
                torque += wp.cross(cp - xi, f) + ti
                contacts += 1
                force_out[j] = force_out[j] - f
                torque_out[j] = torque_out[j] + wp.cross(cp - xj, -f) + tj
                count_out[j] = count_out[j] + 1
        force_out[i] = force
        torque_out[i] = torque
        count_out[i] = contacts


@wp.struct
class LoadRec:
    force: wp.vec3
    torque: wp.vec3
    count: wp.int32


@wp.kernel(enable_backward=False)
def packed(sph: wp.array(dtype=SphereRec), clu: wp.array(dtype=ClumpRec), pe: wp.array(dtype=float),
           pg: wp.array(dtype=float), pb: wp.array(dtype=float), pm: wp.array(dtype=float), pr: wp.array(dtype=float),
           nmat: int, neighbour_count: wp.array(dtype=wp.int32), neighbour_index: wp.array(dtype=wp.int32),
           lower_count: wp.array(dtype=wp.int32), shear: wp.array(dtype=wp.vec3), slots: int, ns: int, dt: float,
           loads: wp.array(dtype=LoadRec)):
    for i in range(ns):
        si = sph[i]
        ci = clu[si.clump]
        li_rec = loads[i]
        force = li_rec.force
        torque = li_rec.torque
        contacts = li_rec.count
        pi = si.position
        ri = si.radius
        imin_i = wp.min(ci.inertia[0], wp.min(ci.inertia[1], ci.inertia[2]))
        n_i = float(wp.max(ci.contact_count, 1))
        for k in range(i * slots + lower_count[i], i * slots + neighbour_count[i]):
            j = neighbour_index[k]
            sj = sph[j]
            dvec = sj.position - pi
            r_sum = ri + sj.radius
            d2 = wp.dot(dvec, dvec)
            touch = int(0)
            dist = float(0.0)
            cjr = ClumpRec()
            if d2 < r_sum * r_sum:
                cjr = clu[sj.clump]
                dist = wp.sqrt(d2)
                if dist > 0.0 and cjr.active != 0:
                    touch = 1
            if touch == 0:
                shear[k] = wp.vec3(0.0)
            else:
                rj = sj.radius
                delta = r_sum - dist
                n = dvec / dist
                cp = pi + n * (ri - 0.5 * delta)
                v_rel = (ci.velocity + wp.cross(ci.angular_velocity, cp - ci.position)) - (cjr.velocity + wp.cross(cjr.angular_velocity, cp - cjr.position))
                li = wp.length(cp - ci.position)
                lj = wp.length(cp - cjr.position)
                ig = guard_inertia(imin_i, cjr.inertia, n_i, cjr.contact_count)
                p = si.material * nmat + sj.material
                f, ti, tj, sh = law(delta, n, v_rel, ci.angular_velocity - cjr.angular_velocity, ri * rj / r_sum, ci.mass * cjr.mass / (ci.mass + cjr.mass),
                                    li, lj, pe[p], pg[p], pb[p], pm[p], pr[p], shear[k], dt, ig)
                shear[k] = sh
                force += f
                torque += wp.cross(cp - ci.position, f) + ti
                contacts += 1
                lj_rec = loads[j]
                lj_rec.force = lj_rec.force - f
                lj_rec.torque = lj_rec.torque + wp.cross(cp - cjr.position, -f) + tj
                lj_rec.count = lj_rec.count + 1
                loads[j] = lj_rec
        out = LoadRec()
        out.force = force
        out.torque = torque
        out.count = contacts
        loads[i] = out


ns = m.sphere_count
cc = c.clump_contact_count if c.clump_contact_count is not None else sim.solver._clump_contact_count
law_in = [m.pair_e_star, m.pair_g_star, m.pair_beta, m.pair_mu_s, m.pair_mu_r, m.material_count]
shear_a = wp.clone(c.shear)
shear_b = wp.clone(c.shear)
fo = wp.zeros(ns, dtype=wp.vec3); to = wp.zeros(ns, dtype=wp.vec3); co = wp.zeros(ns, dtype=wp.int32)
u_in = [m.sphere_clump, m.sphere_radius, m.sphere_material, m.clump_mass, m.clump_inertia, *law_in,
        s.clump_position, s.clump_velocity, s.clump_angular_velocity, s.clump_active, cc, s.sphere_position,
        c.neighbour_count, c.neighbour_index, lower, shear_a, slots, ns, dt, fo, to, co]
# pack
sph_np = np.zeros(ns, dtype=np.dtype(SphereRec.numpy_dtype()))
sph_np["position"] = s.sphere_position.numpy(); sph_np["radius"] = m.sphere_radius.numpy()
sph_np["clump"] = m.sphere_clump.numpy(); sph_np["material"] = m.sphere_material.numpy()
ncl = s.clump_position.shape[0]
clu_np = np.zeros(ncl, dtype=np.dtype(ClumpRec.numpy_dtype()))
clu_np["position"] = s.clump_position.numpy(); clu_np["velocity"] = s.clump_velocity.numpy(); clu_np["angular_velocity"] = s.clump_angular_velocity.numpy()
clu_np["inertia"] = m.clump_inertia.numpy(); clu_np["mass"] = m.clump_mass.numpy()
clu_np["contact_count"] = cc.numpy(); clu_np["active"] = s.clump_active.numpy()
sph = wp.array(sph_np, dtype=SphereRec); clu = wp.array(clu_np, dtype=ClumpRec)
loads = wp.zeros(ns, dtype=LoadRec)
p_in = [sph, clu, *law_in, c.neighbour_count, c.neighbour_index, lower, shear_b, slots, ns, dt, loads]
print("sizes", np.dtype(SphereRec.numpy_dtype()).itemsize, np.dtype(ClumpRec.numpy_dtype()).itemsize, np.dtype(LoadRec.numpy_dtype()).itemsize)

def run_u():
    fo.zero_(); to.zero_(); co.zero_(); wp.launch(unpacked, dim=1, inputs=u_in)
def run_p():
    loads.zero_(); wp.launch(packed, dim=1, inputs=p_in)
def run_engine():
    sim.solver.compute_forces(s, c, dt)

# same results (one launch each from the same history)
run_u(); run_p(); wp.synchronize()
L = loads.numpy()
print("same force", np.array_equal(L["force"], fo.numpy()), "same torque", np.array_equal(L["torque"], to.numpy()),
      "same count", np.array_equal(L["count"], co.numpy()), "contacts", int(co.numpy().sum()))
eng_shear = wp.clone(c.shear)
times = {"unpacked": [], "packed": [], "engine": []}
fns = {"unpacked": run_u, "packed": run_p, "engine": run_engine}
for r in range(ROUNDS):
    for name in (("unpacked", "packed", "engine") if r % 2 == 0 else ("engine", "packed", "unpacked")):
        f = fns[name]
        t0 = time.process_time()
        for _ in range(50):
            f()
        wp.synchronize()
        times[name].append((time.process_time() - t0) / 50 * 1e3)
for k, v in times.items():
    print(f"{k:9s} best {min(v):.3f} ms median {statistics.median(v):.3f} ms")
ratios = [u / p for u, p in zip(times["unpacked"], times["packed"])]
print("unpacked / packed per round: median %.3f (%.3f-%.3f)" % (statistics.median(ratios), min(ratios), max(ratios)))


@wp.kernel(enable_backward=False)
def pack(sphere_clump: wp.array(dtype=wp.int32), sphere_radius: wp.array(dtype=float),
         sphere_material: wp.array(dtype=wp.int32), clump_mass: wp.array(dtype=float),
         clump_inertia: wp.array(dtype=wp.vec3), clump_position: wp.array(dtype=wp.vec3),
         clump_velocity: wp.array(dtype=wp.vec3), clump_angular_velocity: wp.array(dtype=wp.vec3),
         clump_active: wp.array(dtype=wp.int32), clump_contact_count: wp.array(dtype=wp.int32),
         sphere_position: wp.array(dtype=wp.vec3), ns: int, nc: int,
         sph: wp.array(dtype=SphereRec), clu: wp.array(dtype=ClumpRec)):
    pack_partner_records(sphere_clump, sphere_radius, sphere_material, clump_mass, clump_inertia, clump_position,
                         clump_velocity, clump_angular_velocity, clump_active, clump_contact_count, sphere_position,
                         0, ns, 0, nc, sph, clu)


pk_in = [m.sphere_clump, m.sphere_radius, m.sphere_material, m.clump_mass, m.clump_inertia, s.clump_position,
         s.clump_velocity, s.clump_angular_velocity, s.clump_active, cc, s.sphere_position, ns, ncl, sph, clu]
wp.launch(pack, dim=1, inputs=pk_in); wp.synchronize()
print("pack reproduces the records:", np.array_equal(sph.numpy(), sph_np), np.array_equal(clu.numpy(), clu_np))
pt = []
for r in range(ROUNDS):
    t0 = time.process_time()
    for _ in range(50):
        wp.launch(pack, dim=1, inputs=pk_in)
    wp.synchronize()
    pt.append((time.process_time() - t0) / 50 * 1e3)
print(f"pack pass best {min(pt):.3f} ms median {statistics.median(pt):.3f} ms")


def views(fields, n, device="cpu"):
    """fields: [(name, dtype, nfloats)] packed into one buffer of n records; returns (buf, {name: strided view})."""
    k = sum(f[2] for f in fields)
    buf = wp.zeros((n, k), dtype=float, device=device)
    out, off = {}, 0
    for name, dt_, nf in fields:
        out[name] = wp.array(ptr=buf.ptr + 4 * off, dtype=dt_, shape=(n,), strides=(4 * k,), device=device)
        off += nf
    return buf, out


bs, sc = views([("radius", float, 1), ("clump", wp.int32, 1), ("material", wp.int32, 1)], ns)
sc["radius"].assign(m.sphere_radius.numpy()); sc["clump"].assign(m.sphere_clump.numpy()); sc["material"].assign(m.sphere_material.numpy())
bc, cconst = views([("mass", float, 1), ("inertia", wp.vec3, 3)], ncl)
cconst["mass"].assign(m.clump_mass.numpy()); cconst["inertia"].assign(m.clump_inertia.numpy())
bst, cst = views([("x", wp.vec3, 3), ("v", wp.vec3, 3), ("w", wp.vec3, 3)], ncl)
cst["x"].assign(s.clump_position.numpy()); cst["v"].assign(s.clump_velocity.numpy()); cst["w"].assign(s.clump_angular_velocity.numpy())
bl, ld = views([("f", wp.vec3, 3), ("t", wp.vec3, 3), ("n", wp.int32, 1)], ns)
print("views round-trip:", np.array_equal(sc["radius"].numpy(), m.sphere_radius.numpy()), np.array_equal(cst["w"].numpy(), s.clump_angular_velocity.numpy()))
shear_c = wp.clone(c.shear)
v_in = [sc["clump"], sc["radius"], sc["material"], cconst["mass"], cconst["inertia"], *law_in,
        cst["x"], cst["v"], cst["w"], s.clump_active, cc, s.sphere_position,
        c.neighbour_count, c.neighbour_index, lower, shear_c, slots, ns, dt, ld["f"], ld["t"], ld["n"]]
def run_v():
    ld["f"].zero_(); ld["t"].zero_(); ld["n"].zero_(); wp.launch(unpacked, dim=1, inputs=v_in)
shear_a.assign(c.shear); shear_c.assign(c.shear)
run_u(); run_v(); wp.synchronize()
print("views give the same loads:", np.array_equal(ld["f"].numpy(), fo.numpy()), np.array_equal(ld["t"].numpy(), to.numpy()), np.array_equal(ld["n"].numpy(), co.numpy()))
tt = {"unpacked": [], "views": []}
for r in range(ROUNDS):
    for name, f in ((("unpacked", run_u), ("views", run_v)) if r % 2 == 0 else (("views", run_v), ("unpacked", run_u))):
        t0 = time.process_time()
        for _ in range(50):
            f()
        wp.synchronize()
        tt[name].append((time.process_time() - t0) / 50 * 1e3)
for k, v in tt.items():
    print(f"{k:9s} best {min(v):.3f} ms median {statistics.median(v):.3f} ms")
ratios = [u / p for u, p in zip(tt["unpacked"], tt["views"])]
print("unpacked / views per round: median %.3f (%.3f-%.3f)" % (statistics.median(ratios), min(ratios), max(ratios)))
