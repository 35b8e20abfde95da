local img = xg.image.load(select(2, ...) .. "/data/img.png")
local mt = getmetatable(img)
for _, b in ipairs({ 1, "x", {}, io.stdout, xg.gripper.load("2f-v1") }) do pcall(mt.__gc, b) pcall(mt.__close, b) end
collectgarbage()
print("ok")
