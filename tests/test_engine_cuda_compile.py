"""Every kernel of the engine compiles for CUDA (NVRTC, ahead of time: no GPU or driver needed),
for sm_90: the solver's modules (the step clock's kernels among them), the GPU schedule's pair
and gather kernels and the CPU's fused steps composed for the study's laws. The CPU-only native code (engine/native/: the team's
atomics, the vector law, the native integration and listing) compiles to a trap in CUDA builds:
left in as C++, the team's atomics break every one of these modules on a GPU, which only a
compile test shows on a machine without one."""

from __future__ import annotations

import pytest
import warp as wp

from warpdem.engine.contact.models import ContactLaw, RollingTypeA, RollingTypeC, SJKRCohesion
from warpdem.engine.contact.models_effects import BlendedRolling, ViscoelasticHertzNormal
from warpdem.engine.native import team
from warpdem.engine.solver import kernels_broadphase, kernels_integrate, kernels_step, kernels_walls
from warpdem.engine.solver.kernels_contact import contact_funcs
from warpdem.engine.solver.kernels_step import fused_steps_kernel

LAWS = {
    "Hertz-Mindlin": ContactLaw(),
    "type A": ContactLaw(rolling=RollingTypeA()),
    "type C + SJKR": ContactLaw(rolling=RollingTypeC(), cohesion=SJKRCohesion()),
    "effects": ContactLaw(normal=ViscoelasticHertzNormal(1e-3), rolling=BlendedRolling(0.5)),
}


def modules():
    out = {"integrate": kernels_integrate, "broadphase": kernels_broadphase, "walls": kernels_walls,
           "team": team, "step clock": kernels_step}
    for name, law in LAWS.items():
        funcs = contact_funcs(law)
        out[f"pair kernel, {name}"] = funcs.pair_forces.module
        out[f"gather kernel, {name}"] = funcs.gather_forces.module
        out[f"fused steps, {name}"] = fused_steps_kernel(law).module
    return out


def _compile(module, tmp_path):
    wp.compile_aot_module(module, arch=90, module_dir=str(tmp_path), use_ptx=True)


@pytest.fixture(scope="module")
def nvrtc(tmp_path_factory):
    @wp.kernel
    def probe(a: wp.array(dtype=float)):
        a[wp.tid()] = 1.0

    try:
        _compile(probe.module, tmp_path_factory.mktemp("probe"))
    except Exception as error:   # (a Warp build without NVRTC)
        pytest.skip(f"no CUDA compiler in this Warp build: {error}")


@pytest.mark.parametrize("name", list(modules()))
def test_gpu_path_compiles_for_cuda(name, nvrtc, tmp_path):
    _compile(modules()[name], tmp_path)
    assert list(tmp_path.glob("*.ptx")), f"{name}: no PTX written"
