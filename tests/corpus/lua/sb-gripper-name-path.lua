local g = xg.gripper.load(select(1, ...) .. '/out/sidecar.lua')
g:atlas{ cache_dir = select(1, ...) .. '/out/cache' }
