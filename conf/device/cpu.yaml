_target_: warpdem.config.DeviceSpec
name: cpu
threads: 1
