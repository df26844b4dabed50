"""The CPU's optional native layer: every piece of native code the engine has, in one folder.

Each routine here is C++ inside a ``wp.func_native`` (raw host pointers, the host's atomics,
clang's vector extensions) and has a plain-Warp twin in ``engine/solver/`` that it is tested
against bit for bit (tests/test_engine_cpu_native.py, tests/test_engine_vector_law.py):

| here | what it does | plain-Warp twin |
|---|---|---|
| `team.py` | host threads that hand a step's phases to each other by spinning | the thread pool (SolverDEM._run_parallel) |
| `vector_law.py` | the Hertz-Mindlin law on eight pairs per instruction | the composed law (contact/models.py) in kernels_contact.scatter_range |
| `lone_spheres.py` | the integration of lone spheres | kernels_integrate.integrate_range |
| `half_lists.py` | half neighbour lists from the dense cell list | the cell-list loop of kernels_broadphase.build_neighbours |

The layer is switched by one user option, ``device.cpu_native: auto|off`` (SolverDEM's
`cpu_native`; environment variable WARPDEM_CPU_NATIVE). With ``off`` the solver runs the
sequence a GPU runs (solver_dem.py), none of this code.

None of it exists on a GPU: the solver never takes a path that reaches it there, and should one
be reached all the same it must not compile to a silent no-op (the kernel would run on, missing
its work). Each snippet is wrapped by `cpu_only`, whose CUDA branch traps, which aborts the
launch with an error the host sees at its next synchronisation.
"""

from __future__ import annotations

#: the CUDA branch of a CPU-only snippet (PTX `trap;`)
CUDA_TRAP = "__trap();"


def cpu_only(body: str) -> str:
    """`body` (C++ of a ``wp.func_native`` snippet) for CPU builds; a trap in CUDA builds."""
    return f"#if !defined(__CUDA_ARCH__)\n{body}\n#else\n{CUDA_TRAP}\n#endif\n"
