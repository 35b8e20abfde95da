-- xg.object: procedural families, the split, mesh export and user meshes in synthetic scenes.
local H = dofile(xg.home .. "/tests/lua/helpers.lua")
local W = H.work

local all, train, test = xg.object.families(), xg.object.families("train"), xg.object.families("test")
H.expect(#all == 18 and #test == 18 and #train == 12, ("families %d / %d / %d"):format(#all, #train, #test))
local simple, complex = 0, 0
for _, f in ipairs(train) do
  H.expect(not f.test_only, f.name .. " is held out but in train")
  if f.complex then complex = complex + 1 else simple = simple + 1 end
end
H.expect(simple > 0 and complex > 0, "train has simple and complex families")

local mug = xg.object.procedural("mug", 7)
H.expect(mug:family() == "mug" and mug:complex() and mug:parts() > 1)
local x, y, z = mug:size_mm()
for _, d in ipairs({ x, y, z }) do H.expect(d >= 3 and d <= 200, "mug size " .. d) end

-- Export: one OBJ, and per-part STL files for physics; they load back as meshes.
local files = mug:save(W .. "/mug.obj")
H.expect(#files == 1 and xg.fs.exists(W .. "/mug.obj"))
local parts = mug:save(W .. "/mug.stl", { parts = true })
H.expect(#parts == mug:parts(), ("%d part files for %d parts"):format(#parts, mug:parts()))
local back = xg.object.load(W .. "/mug.obj")
H.expect(back:triangles() == mug:triangles(), "OBJ round trip keeps the triangles")
local bx = back:size_mm()
H.expect(math.abs(bx - x) < 0.01, "OBJ round trip keeps the size")

-- A user mesh in millimetres, with a scale, in a synthetic scene.
local box = xg.object.procedural("box", 3)
box:save(W .. "/box.stl")
local scaled = xg.object.load(W .. "/box.stl", { scale = 0.5 })
H.expect(math.abs(scaled:size_mm() - box:size_mm() / 2) < 0.01, "scale applies")
local scene = xg.scene.synthetic({ seed = 1, objects = { scaled }, camera = false })
local objs = scene:objects()
H.expect(#objs >= 1 and objs[1].family == "user_mesh" and objs[1].pixels > 0, "user mesh in the scene")

-- Bad meshes: clear errors naming the file.
H.write(W .. "/empty.stl", "")
local ok, err = pcall(xg.object.load, W .. "/empty.stl")
H.expect(not ok and err:find("empty.stl", 1, true), tostring(err))
ok, err = pcall(xg.object.load, W .. "/missing.obj")
H.expect(not ok and err:find("missing.obj", 1, true), tostring(err))
ok, err = pcall(xg.object.load, W .. "/box.stl", { scale = -1 })
H.expect(not ok and err:find("scale"), tostring(err))
ok, err = pcall(xg.object.procedural, "teapot", 1)
H.expect(not ok and err:find("teapot"), tostring(err))
print("test_objects: ok")
