"""What every CPU-only native snippet (``wp.func_native``) does in a CUDA build.

The native routines read raw host pointers, use the host's atomics and clang's vector
extensions: they exist for the CPU only, and the host never takes a path that calls them on
a GPU. Should one be reached there all the same, it must not compile to a silent no-op (the
kernel would then run on, missing its work): each snippet is wrapped by `cpu_only`, whose CUDA
branch traps, which aborts the launch with an error the host sees at its next synchronisation.
"""

from __future__ import annotations

#: the CUDA branch of a CPU-only snippet (PTX `trap;`)
CUDA_TRAP = "__trap();"


def cpu_only(body: str) -> str:
    """`body` (C++ of a ``wp.func_native`` snippet) for CPU builds; a trap in CUDA builds."""
    return f"#if !defined(__CUDA_ARCH__)\n{body}\n#else\n{CUDA_TRAP}\n#endif\n"
