_target_: warpdem.config.DeviceSpec
name: cuda:0
threads: 1
