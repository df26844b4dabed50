"""warpdem: discrete element method on NVIDIA Warp for agricultural bulk materials."""

__version__ = "0.2.0.dev0"
