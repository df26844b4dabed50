# Live browser viewer: `warpdem viewer=viser` serves the running simulation on http://host:port
# (printed at start). Pushes at most update_hz times per wall-clock second.
_target_: warpdem.viewer.simulation_viewer.SimulationViewer
port: 8080
host: 127.0.0.1
update_hz: 10.0
color_by: type   # type | speed | height | contacts
