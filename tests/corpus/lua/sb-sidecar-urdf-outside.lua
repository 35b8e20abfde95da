xg.gripper.load(select(1, ...) .. '/out/sidecar.lua')
