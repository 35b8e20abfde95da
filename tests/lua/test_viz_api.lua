-- xg.viz from Lua: the images' sizes follow their options, and bad input (NaN scores, an empty
-- score list, an empty or mismatched image, bad series) raises an error naming the function.
local C = dofile(xg.home .. "/tests/lua/checks.lua")

local scene = xg.scene.synthetic({ seed = 5, camera = false })
local atlas = xg.gripper.load("kinova_kg3"):atlas()
local heat = xg.image.load(xg.home .. "/tests/golden/heatmap_overlay.png")  -- any BGR image

-- Heatmap from the model's float map.
local model = xg.model.load(xg.home .. "/assets/models/default")
local map = model:heatmap(scene, atlas)
local img = xg.viz.heatmap(map, scene, { auto_range = true, scale = 1, title = "GPP", label = "heat" })
C.eq(img:width(), 224 + 72, "heatmap width at scale 1")
C.eq(img:height(), 224 + 26, "heatmap height with a title")
C.fails_with("must be CV_32F", xg.viz.heatmap, heat)
C.fails_with("BGR at the map's size", xg.viz.heatmap, map, xg.viz.text_panel({ "x" }, { width = 50, height = 50 }))

-- Footprints of a 3-finger gripper, and bad actions.
local g = { point_px = { 112, 112 }, angle_index = 10, width_index = 11 }
C.eq(xg.viz.footprints(scene, atlas, g, { scale = 2 }):width(), 448, "footprints width")
C.fails_with("outside 72 x 12", xg.viz.footprints, scene, atlas, { point_px = { 1, 1 }, angle_index = 72, width_index = 0 })
C.fails_with("outside the 224 x 224 scene", xg.viz.footprints, scene, atlas, { point_px = { -1, 1 }, angle_index = 0, width_index = 0 })

-- Score maps: 864 numbers; NaN, too few and non-lists are errors.
local scores = {}
for a = 1, 864 do scores[a] = (a % 12) / 11 end
C.eq(xg.viz.score_map(scores, { chosen = { 3, 4 } }):height(), 12 + 12 * 16 + 44, "score map without title")
scores[100] = 0 / 0
C.fails_with("action (8, 3)", xg.viz.score_map, scores)
C.fails_with("864", xg.viz.score_map, {})
C.fails_with("864", xg.viz.score_map, { 1, 2, 3 })
C.fails_with("list of 864", xg.viz.score_map, nil)

-- Plots and bars.
C.fails_with("series 'a' has 2 x values and 1 y values", xg.viz.scatter_plot, { series = { { name = "a", x = { 1, 2 }, y = { 1 } } } })
C.fails_with("groups", xg.viz.bar_chart, { series = {} })
C.fails_with("has 1 values for 2 groups", xg.viz.bar_chart, { groups = { "a", "b" }, series = { { name = "m", values = { 1 } } } })
C.eq(xg.viz.bar_chart({ groups = { "a", "b" }, series = { { name = "m", values = { 1, 2 } } } }):width(), 720, "bar chart width")
C.fails_with("at least 40 x 20", xg.viz.text_panel, { "x" }, { width = 10, height = 10 })
C.fails_with("must be a string", xg.viz.text_panel, { {} })

-- No images to put side by side.
C.fails_with("no images", xg.image.hconcat, {})
print("viz api test passed")
