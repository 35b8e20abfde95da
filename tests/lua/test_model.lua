-- xg.model, Model, Tensor and xg.json from Lua: shapes, unit embeddings, save/load round trip,
-- resolution mismatches and bad files as clear errors.
local H = dofile(xg.home .. "/tests/lua/helpers.lua")
local C = dofile(xg.home .. "/tests/lua/checks.lua")
local W = H.work

-- xg.json: a round trip keeps arrays, objects, integers, floats, booleans and strings.
local value = { name = "wsg50", point_px = { 10, 20 }, score = 0.25, ok = true, empty = {},
  nested = { list = { { a = 1 }, { a = 2 } } } }
xg.json.write(W .. "/v.json", value)
local back = xg.json.read(W .. "/v.json")
C.eq(back.name, "wsg50", "json string")
C.eq(back.point_px[2], 20, "json array")
C.eq(math.type(back.point_px[1]), "integer", "json integer stays integer")
C.eq(back.score, 0.25, "json float")
C.eq(back.ok, true, "json boolean")
C.eq(back.nested.list[2].a, 2, "json nesting")
C.eq(xg.json.decode(xg.json.encode({ 1, 2, 3 }))[3], 3, "encode/decode")
C.fails_with("is not valid JSON", xg.json.read, H.write(W .. "/bad.json", "{ nope"))
C.fails_with("cannot encode a function", xg.json.encode, { f = print })

-- A model with random weights: metadata, the 864 x 128 unit embeddings, and no prototype.
local model = xg.model.create({ seed = 3 })
local meta = model:meta()
C.eq(meta.mm_per_px, 1.5, "meta resolution")
C.eq(meta.trained, false, "untrained")
H.expect(meta.parameters.gpp > 10000 and meta.parameters.awp > 10000, "parameter counts")
local scene = xg.scene.synthetic({ seed = 4, split = "test", camera = false })
local gripper = xg.gripper.load("2f-v1")
local atlas = gripper:atlas()
local emb, ranking, dist = model:embeddings(scene, 112, 112, atlas)
local rows, cols = emb:size()
C.eq(rows, 864, "embedding rows")
C.eq(cols, 128, "embedding size")
for _, a in ipairs({ 0, 431, 863 }) do
  H.expect(math.abs(emb:dot(a, a) - 1) < 1e-4, "embedding " .. a .. " is not a unit vector")
end
H.expect(emb:dot(0, 500) < 1 - 1e-6, "two actions share an embedding")
C.eq(#emb:row(5), 128, "row length")
C.eq(#ranking, 0, "no ranking without a prototype")
C.eq(dist, nil, "no distances without a prototype")
C.fails_with("no prototype", model.predict, model, scene, atlas)
-- The heatmap is a float image at scene size in (0, 1).
local heat = model:heatmap(scene, gripper)  -- a Gripper works too: its atlas at the model's resolution
C.eq(heat:width(), 224, "heatmap width")
H.expect(heat:max() < 1 and heat:get(10, 10) > 0, "heatmap range")

-- Mismatches name both values.
C.fails_with("does not match", model.heatmap, model, scene, gripper:atlas({ res_mm = 2 }))
local coarse = xg.scene.synthetic({ seed = 4, res_mm = 2, camera = false })
C.fails_with("2 mm/px does not match the model's 1.5 mm/px", model.heatmap, model, coarse, atlas)
C.fails_with("outside the 224 x 224 scene", model.embeddings, model, scene, 300, 5, atlas)
C.fails_with("must be an Atlas or a Gripper", model.heatmap, model, scene, "wsg50")
C.fails_with("outside 864 x 128", emb.get, emb, 864, 0)

-- Save and load: the same embeddings; truncated, missing and foreign files are errors.
model:save(W .. "/m")
local again = xg.model.load(W .. "/m")
local emb2 = again:embeddings(scene, 112, 112, atlas)
H.expect(math.abs(emb2:get(17, 3) - emb:get(17, 3)) < 1e-6, "embeddings changed across save/load")
C.fails_with("cannot read", xg.model.load, W .. "/none")
os.execute("cp -r " .. H.quote(W .. "/m") .. " " .. H.quote(W .. "/cut") ..
  " && truncate -s 1000 " .. H.quote(W .. "/cut/weights.pt"))
C.fails_with("truncated or corrupt", xg.model.load, W .. "/cut")
os.execute("cp -r " .. H.quote(W .. "/m") .. " " .. H.quote(W .. "/v2") ..
  " && sed -i 's/\"version\": 2/\"version\": 3/' " .. H.quote(W .. "/v2/model.json"))
C.fails_with("model version 3", xg.model.load, W .. "/v2")
os.execute("cp -r " .. H.quote(W .. "/m") .. " " .. H.quote(W .. "/shape") ..
  " && sed -i 's/\"embedding\": 128/\"embedding\": 64/' " .. H.quote(W .. "/shape/model.json"))
C.fails_with("embedding 64", xg.model.load, W .. "/shape")
-- The point may also be a table, e.g. a grasp's point_px.
local emb3 = model:embeddings(scene, { 112, 112 }, atlas)
C.eq(emb3:get(17, 3), emb:get(17, 3), "embeddings at {u, v}")
print("ok")
