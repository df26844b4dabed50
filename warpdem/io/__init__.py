"""Results files: HDF5 (h5py + NumPy only, no Warp), an XDMF sidecar and VTU export for ParaView; LIGGGHTS files."""
