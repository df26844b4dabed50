_target_: warpdem.config.DeviceSpec
name: cpu
threads: 1
sort_interval: null   # steps between storage sorts by cell (null: every 1,000 from 4,096 spheres; 0: never)
cpu_native: auto       # the CPU's native layer: auto, or off (the plain-Warp schedule a GPU runs: one native thread's results whatever the threads, slower)
