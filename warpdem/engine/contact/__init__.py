"""Contact law: sub-models (warpdem.engine.contact.models) composed by a cached kernel factory
(warpdem.engine.solver.kernels_contact.contact_kernel)."""
