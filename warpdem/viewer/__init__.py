"""Browser viewer (viser): live streaming of a run and replay of results.h5.

Importing this package imports nothing of viser's; warpdem.viewer.live / .replay do.
"""
