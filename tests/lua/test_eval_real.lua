-- `xgrasp eval --real DIR` on real-frame folders this test writes: two boxes on a table seen
-- from above by a 160 x 120 depth camera, with the ground truth as an 8-bit mask, a 16-bit label
-- image and a background capture (with a hole in its depth and specks in the frame's). Checks
-- the ground truth the frames give (xg.cloud.frame_labels), that it lands in the scene where its
-- depth does (xg.scene.from_rgbd{labels}), the report's truths (the rule on the masks passes, the
-- object count from the background difference), and that bad folders are errors naming the file.
local H = dofile(xg.home .. "/tests/lua/helpers.lua")
local bytes = dofile(xg.home .. "/tests/corpus/lib.lua")

-- The camera: 0.6 m above the table, looking straight down (image right = world +x, image down =
-- world -y), 500 px focal length: the table seen is 0.48 x 0.36 m, more than the 336 mm canvas,
-- at 1.2 mm per pixel (finer than the scene's 1.5 mm, so every scene pixel gets a point).
local W, HT, F, CX, CY, Z = 400, 300, 500, 199.5, 149.5, 0.6
local SCALE = 0.0001 -- depth units (0.1 mm), as the real frames
local BOXES = { -- centre x, y and half sizes (metres), height (metres), colour (R, G, B)
  { x = -0.06, y = 0.0, hx = 0.025, hy = 0.018, h = 0.04, rgb = { 200, 40, 40 } }, -- 1430 image px
  { x = 0.06, y = 0.03, hx = 0.02, hy = 0.015, h = 0.03, rgb = { 40, 40, 200 } }, -- 920 image px
}

-- The box a pixel sees (its top), or nil for the table.
local function box_at(u, v)
  for k, b in ipairs(BOXES) do
    local d = Z - b.h
    local x, y = (u - CX) / F * d, -(v - CY) / F * d
    if math.abs(x - b.x) <= b.hx and math.abs(y - b.y) <= b.hy then return k, d end
  end
  return nil, Z
end

local function depth_units(u, v)
  local _, d = box_at(u, v)
  return math.floor(d / SCALE + 0.5)
end

local function write_frame(dir, o)
  o = o or {}
  xg.fs.mkdir(dir)
  local camera = { fx = F, fy = F, cx = CX, cy = CY, width = W, height = HT, depth_scale = SCALE,
    world_from_camera = { 1, 0, 0, 0, 0, -1, 0, 0, 0, 0, -1, Z, 0, 0, 0, 1 } }
  H.write(dir .. "/camera.json", xg.json.encode(camera))
  H.write(dir .. "/depth.png", bytes.png(W, HT, 0, 16, function(u, v)
    -- A hole in the first box (missing depth) and specks 5 cm above the table (sensor noise).
    if u >= 140 and u < 143 and v >= 148 and v < 151 then return 0 end
    if (u == 20 and v == 280) or (u == 380 and v == 20) then return math.floor((Z - 0.05) / SCALE) end
    return depth_units(u, v)
  end))
  H.write(dir .. "/rgb.png", bytes.png(W, HT, 2, 8, function(u, v)
    local k = box_at(u, v)
    return k and BOXES[k].rgb or { 120, 120, 110 }
  end))
  if o.mask == 8 then
    H.write(dir .. "/mask.png", bytes.png(o.mask_w or W, o.mask_h or HT, 0, 8, function(u, v)
      return box_at(u, v) and 255 or 0
    end))
  elseif o.mask == "ids8" then  -- an 8-bit label image: one grey value per box
    H.write(dir .. "/mask.png", bytes.png(W, HT, 0, 8, function(u, v)
      local k = box_at(u, v)
      return k and 40 * k or 0
    end))
  elseif o.mask == 16 then
    H.write(dir .. "/mask.png", bytes.png(W, HT, 0, 16, function(u, v) return box_at(u, v) or 0 end))
  elseif o.background then
    -- The empty view: the table everywhere, its depth missing in a patch under the second box.
    H.write(dir .. "/background.depth.png", bytes.png(W, HT, 0, 16, function(u, v)
      if u >= 248 and u < 255 and v >= 118 and v < 125 then return 0 end
      return math.floor(Z / SCALE + 0.5)
    end))
    H.write(dir .. "/background.color.png", bytes.png(W, HT, 2, 8, function() return { 120, 120, 110 } end))
  end
end

local root = H.work .. "/frames"
write_frame(root .. "/boxes-mask", { mask = 8 })
write_frame(root .. "/boxes-labels", { mask = 16 })
write_frame(root .. "/boxes-background", { background = true })
write_frame(H.work .. "/frames-ids8/boxes-ids8", { mask = "ids8" })
H.write(root .. "/README.md", "frames written by test_eval_real.lua\n")

-- The ground truth of each kind: two instances, largest first, where the boxes are.
local expected_px = { 0, 0 }
for v = 0, HT - 1 do
  for u = 0, W - 1 do
    local k = box_at(u, v)
    if k then expected_px[k] = expected_px[k] + 1 end
  end
end
for _, name in ipairs({ "boxes-mask", "boxes-labels", "boxes-background", "boxes-ids8" }) do
  local d = (name == "boxes-ids8" and (H.work .. "/frames-ids8") or root) .. "/" .. name
  local bg = name == "boxes-background"
  local labels, info = xg.cloud.frame_labels({ depth = d .. "/depth.png", camera = d .. "/camera.json",
    rgb = d .. "/rgb.png", mask = (not bg) and (d .. "/mask.png") or nil,
    background_depth = bg and (d .. "/background.depth.png") or nil,
    background_rgb = bg and (d .. "/background.color.png") or nil })
  H.expect(info.objects == 2, ("%s: %d objects, expected 2"):format(name, info.objects))
  H.expect(info.source == (bg and "background" or "mask"), name .. ": source " .. tostring(info.source))
  H.expect(labels:width() == W and labels:height() == HT, name .. ": label image size")
  for k = 1, 2 do
    local n = 0
    for v = 0, HT - 1 do
      for u = 0, W - 1 do
        if labels:get(u, v) == k then n = n + 1 end
      end
    end
    -- The specks are cleaned; the background's depth hole under box 2 is filled (the colour
    -- differs there too); the 3 x 3 depth hole in box 1 is found by colour.
    H.expect(math.abs(n - expected_px[k]) <= 2, ("%s: label %d has %d px, the box %d"):format(name, k, n, expected_px[k]))
  end
  H.expect(labels:get(20, 280) == 0 and labels:get(380, 20) == 0, name .. ": specks are not objects")
end
-- Depth alone (no colours): the same two objects.
do
  local d = root .. "/boxes-background"
  local _, info = xg.cloud.frame_labels({ depth = d .. "/depth.png", camera = d .. "/camera.json",
    background_depth = d .. "/background.depth.png" })
  H.expect(info.objects == 2 and info.colour == false, "depth-only background difference: " .. info.objects)
end

-- The labels travel with the depth: every ground-truth pixel of the scene shows its box's top.
do
  local d = root .. "/boxes-labels"
  local labels = xg.cloud.frame_labels({ depth = d .. "/depth.png", camera = d .. "/camera.json", mask = d .. "/mask.png" })
  local scene = xg.scene.from_rgbd({ depth = d .. "/depth.png", camera = d .. "/camera.json", rgb = d .. "/rgb.png",
    labels = labels, name = "boxes" })
  H.expect(scene:name() == "boxes", "from_rgbd names the scene")
  local objs = scene:objects()
  H.expect(#objs == 2 and objs[1].label == 1 and objs[2].label == 2, "scene objects: " .. #objs)
  for k = 1, 2 do
    local mask = scene:mask(k)
    local n, tall = 0, 0
    for v = 0, scene:height() - 1 do
      for u = 0, scene:width() - 1 do
        if mask:get(u, v) ~= 0 then
          n = n + 1
          local h = scene:height_mm(u, v)
          if h and math.abs(h - BOXES[k].h * 1000) < 3 then tall = tall + 1 end
        end
      end
    end
    local area = (2 * BOXES[k].hx * 1000 / 1.5) * (2 * BOXES[k].hy * 1000 / 1.5)
    H.expect(math.abs(n - area) < 0.15 * area, ("box %d: %d scene px, its footprint %.0f"):format(k, n, area))
    H.expect(tall == n, ("box %d: %d of %d mask pixels at the box's height"):format(k, tall, n))
  end
  local ok, err = pcall(xg.scene.from_rgbd, { depth = d .. "/depth.png", camera = d .. "/camera.json", labels = "x" })
  H.expect(not ok and tostring(err):find("labels must be an Image", 1, true), tostring(err))
end

-- The command: help, then the three frames with two grippers and the four default methods.
H.expect_run(0, "--min-passes", "eval", "--real", "--help")
local out = H.work .. "/report"
local text = H.expect_run(0, "| truth *(reference)* |", "eval", "--real", root, "--grippers", "wsg50,franka",
  "--out", out, "--min-passes", "truth=1")
H.expect(text:find("| search |", 1, true) and text:find("| awp |", 1, true) and text:find("| analytic_pcl |", 1, true),
  "every default method in the table\n" .. text)
local r = xg.json.read(out .. "/report.json")
H.expect(r.format == "xgrasp-eval-real" and #r.frames == 3 and #r.trials == 3 * 2 * 4, "report.json: frames and trials")
for _, fr in ipairs(r.frames) do
  H.expect(fr.objects_image == 2 and fr.objects_scene == 2,
    ("frame %s: %d objects in the image, %d in the scene"):format(fr.name, fr.objects_image, fr.objects_scene))
  H.expect(fr.pose == true and fr.valid_fraction > 0.99, "frame " .. fr.name .. ": pose and measured pixels")
end
local by_name = {}
for _, fr in ipairs(r.frames) do by_name[fr.name] = fr end
H.expect(by_name["boxes-background"].ground_truth == "background" and by_name["boxes-background"].colour == true,
  "the background frame's ground truth")
local rule = r.results.truth.overall
H.expect(rule.pass_rate == 1 and rule.on_object_rate == 1 and rule.feasible_rate == 1 and rule.unseen == 0,
  ("the rule on the masks passes everywhere: %s"):format(xg.json.encode(rule)))
for _, m in ipairs({ "search", "awp", "analytic_pcl", "truth" }) do
  local e = r.results[m]
  H.expect(e and e.overall.n == 6, "report: method " .. m)
  H.expect(e.overall.ece >= 0 and e.overall.ece <= 1, m .. ": ECE in [0, 1]")
  for _, g in ipairs({ "wsg50", "franka" }) do
    local s = e.grippers[g]
    H.expect(s.n == 3 and s.pass_rate >= 0 and s.pass_rate <= 1 and s.errors == 0, ("%s/%s"):format(m, g))
  end
end
-- Every trial's pass is the rule at its grasp; the figures are the trials'.
local passes = {}
for _, t in ipairs(r.trials) do
  H.expect(type(t.passes) == "boolean" and t.error == nil, "trial outcome")
  if t.passes then
    H.expect(t.feasible and t.on_object, "a passing grasp has its centre on an object")
    passes[t.method] = (passes[t.method] or 0) + 1
  end
end
H.expect(passes.truth == 6, "truth passes in every trial")
H.expect(math.abs((passes.search or 0) / 6 - r.results.search.overall.pass_rate) < 1e-9, "search pass rate from its trials")
H.expect(xg.fs.exists(out .. "/table.md") and xg.fs.exists(out .. "/overlays/boxes-mask-wsg50.png"), "table.md and overlays")
H.expect(#xg.fs.list(out .. "/overlays", ".png") == 3 * 2, "one overlay sheet per frame and gripper")

-- One frame folder alone, one method, --frames.
H.expect_run(0, "| truth *(reference)* |", "eval", "--real", root .. "/boxes-mask", "--grippers", "wsg50",
  "--methods", "truth", "--out", H.work .. "/one", "--no-overlays")
H.expect(#xg.json.read(H.work .. "/one/report.json").trials == 1, "one frame, one gripper, one method")
-- (the previous release's name, with a warning naming the new one, for the method and the floor)
H.expect_run(0, "method 'rule' is now 'truth'", "eval", "--real", root, "--frames", "boxes-background", "--grippers",
  "wsg50", "--methods", "rule", "--min-passes", "rule=0", "--out", H.work .. "/bg", "--no-overlays")
H.expect(#xg.json.read(H.work .. "/bg/report.json").frames == 1, "--frames picks one frame")

-- --depth-only: the methods' scene has no colour (grey where measured, as predict without --rgb);
-- the ground truth is the same (the background capture's colour difference still counts).
do
  package.path = xg.home .. "/scripts/lib/?.lua;" .. package.path
  local real = require("real_frames")
  local f = real.files(root .. "/boxes-background", "test")
  local with = real.load(f, "test", { size_px = 224, res_mm = 1.5 })
  local without = real.load(f, "test", { size_px = 224, res_mm = 1.5, depth_only = true })
  local u, v = 72, 112 -- the first (red) box's centre: world (-60, 0) mm
  local a, b, c = with:rgb():get(u, v)
  H.expect(math.max(a, b, c) - math.min(a, b, c) > 100, ("with colour the red box is red: %d %d %d"):format(a, b, c))
  a, b, c = without:rgb():get(u, v)
  H.expect(a == b and b == c, ("depth only: no colour on the box: %d %d %d"):format(a, b, c))
  H.expect(with:mask():count() == without:mask():count() and with:mask():count() > 0, "the same ground truth")
  H.expect_run(0, "Depth only: the methods saw no colour", "eval", "--real", root, "--frames", "boxes-background",
    "--grippers", "wsg50", "--methods", "search,truth", "--depth-only", "--out", H.work .. "/depth", "--no-overlays")
  local d = xg.json.read(H.work .. "/depth/report.json")
  H.expect(d.depth_only == true and d.results.truth.overall.pass_rate == 1, "report: depth_only, truth passes")
end

-- bench predict --real times the same frame folders: one scene per frame, a row per gripper.
do
  local text = H.expect_run(0, "3 real frames of", "bench", "predict", "--real", root, "--grippers", "wsg50", "--runs", "1")
  H.expect(text:find("\nwsg50%s+%d"), "a timed row for wsg50\n" .. text)
  H.expect_run(0, "(depth only)", "bench", "predict", "--real", root .. "/boxes-mask", "--depth-only", "--grippers",
    "wsg50", "--runs", "1")
  H.expect_run(2, "--depth-only needs --real", "bench", "predict", "--depth-only")
end

-- Usage errors.
H.expect_run(2, "--frames: no frame 'nope'", "eval", "--real", root, "--frames", "nope", "--out", H.work .. "/x")
H.expect_run(2, "--methods: unknown method 'magic'", "eval", "--real", root, "--methods", "magic", "--out", H.work .. "/x")
H.expect_run(2, "--min-passes: 'truth=2'", "eval", "--real", root, "--methods", "truth", "--min-passes", "truth=2",
  "--out", H.work .. "/x")
H.expect_run(2, "does not exist", "eval", "--real", H.work .. "/nowhere", "--out", H.work .. "/x")

-- A colour image of another size than the depth is not registered to it: the frame is judged
-- without its colour, with a warning naming both files, not refused.
local odd = H.work .. "/odd-rgb"
write_frame(odd .. "/frame", { mask = 8 })
H.write(odd .. "/frame/rgb.png", bytes.png(80, 60, 2, 8, function() return { 120, 120, 110 } end))
H.expect_run(0, "frame/rgb.png' is 80 x 60 but '" .. odd .. "/frame/depth.png' is", "eval", "--real", odd,
  "--methods", "search,truth", "--grippers", "wsg50", "--no-overlays", "--out", H.work .. "/odd-out")
H.expect(xg.json.read(H.work .. "/odd-out/report.json").results.truth.overall.passes == 1, "judged without colour")

-- Bad folders: each error names the file.
local function bad(name, setup, needle)
  local dir = H.work .. "/bad-" .. name
  write_frame(dir .. "/frame", { mask = 8 })
  setup(dir .. "/frame")
  H.expect_run(2, needle, "eval", "--real", dir, "--methods", "truth", "--grippers", "wsg50", "--out", H.work .. "/x")
end
bad("camera", function(d) os.remove(d .. "/camera.json") end, "frame/camera.json' is missing")
bad("depth", function(d) os.remove(d .. "/depth.png") end, "frame/depth.png' (or depth.tiff) is missing")
bad("truth", function(d) os.remove(d .. "/mask.png") end, "no ground truth: '" .. H.work .. "/bad-truth/frame/mask.png'")
bad("mask-size", function(d)
  H.write(d .. "/mask.png", bytes.png(80, 60, 0, 8, function() return 255 end))
end, "frame/mask.png' is 80 x 60")
bad("depth-corrupt", function(d) H.write(d .. "/depth.png", "not a png") end, "frame/depth.png")
bad("mask-corrupt", function(d) H.write(d .. "/mask.png", "not a png") end, "frame/mask.png")
bad("background", function(d)
  os.remove(d .. "/mask.png")
  H.write(d .. "/background.depth.png", bytes.png(80, 60, 0, 16, function() return 6000 end))
end, "background.depth.png")
print("eval --real: ok")
