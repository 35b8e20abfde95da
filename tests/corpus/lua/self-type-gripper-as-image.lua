local img = xg.image.load(select(2, ...) .. '/data/img.png')
local g = xg.gripper.load('2f-v1')
return getmetatable(img).__index.width(g)
