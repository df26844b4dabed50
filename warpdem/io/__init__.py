"""Results files: HDF5 (h5py + NumPy only, no Warp) with an XDMF sidecar for ParaView."""
