# One job after the other in this process's children (Hydra's basic launcher).
name: basic
overrides: []
