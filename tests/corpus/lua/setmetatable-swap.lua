local img = xg.image.load(select(2, ...) .. "/data/img.png")
local fake = setmetatable({}, getmetatable(img))
return fake:width()
