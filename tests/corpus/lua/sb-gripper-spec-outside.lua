local g = xg.gripper.load(select(2, ...) .. '/data/spec.lua')
print(g:name())
