-- xg.grconvnet and GrConvNet from Lua: predict on a synthetic scene (in-bounds point, valid
-- indices, the gripper's own W(j)), maps, save/load, bad input; the shipped baseline; and
-- `xgrasp train --arch grconvnet` on a tiny dataset.
local H = dofile(xg.home .. "/tests/lua/helpers.lua")
local C = dofile(xg.home .. "/tests/lua/checks.lua")
local W = H.work

local function check_grasp(g, gripper, what)
  local u, v = g.point_px[1], g.point_px[2]
  H.expect(math.type(u) == "integer" and u >= 0 and u < 224 and v >= 0 and v < 224, what .. ": point in the scene")
  H.expect(g.angle_index >= 0 and g.angle_index < 72, what .. ": angle index " .. g.angle_index)
  H.expect(g.width_index >= 0 and g.width_index < 12, what .. ": width index " .. g.width_index)
  C.eq(g.angle_deg, 5 * g.angle_index, what .. ": angle_deg")
  local w = gripper:w_min_mm() + g.width_index / 11 * (gripper:w_max_mm() - gripper:w_min_mm())
  H.expect(math.abs(g.width_mm - w) < 1e-6, what .. ": width_mm is W(width_index)")
  H.expect(g.theta_deg > -90 - 1e-9 and g.theta_deg <= 90 + 1e-9, what .. ": theta in (-90, 90]")
  -- The index is θ's nearest 5° step (modulo 360°).
  local d = (g.theta_deg - g.angle_deg) % 360
  H.expect(math.min(d, 360 - d) <= 2.5 + 1e-6, what .. ": angle index nearest θ")
  H.expect(g.score >= 0 and g.score <= 1, what .. ": score")
  H.expect(g.timing_ms.total > 0 and g.timing_ms.net > 0, what .. ": timing")
  C.eq(g.gripper, gripper:name(), what .. ": gripper")
end

-- A random network: metadata, predictions for an Atlas and a Gripper alike, the maps.
local net = xg.grconvnet.create({ seed = 2, training_gripper = "2f-v1" })
local meta = net:meta()
C.eq(meta.kind, "grconvnet", "kind")
C.eq(meta.mm_per_px, 1.5, "resolution")
C.eq(meta.w_max_mm, 70, "default width unit")
H.expect(meta.parameters > 100000 and meta.parameters < 1000000, "parameter count " .. meta.parameters)
local scene = xg.scene.synthetic({ seed = 4, split = "test", camera = false })
local wsg = xg.gripper.load("wsg50")
local g1 = net:predict(scene, wsg)
check_grasp(g1, wsg, "random net, Gripper")
local g2 = net:predict(scene, (wsg:atlas()))
C.eq(g2.point_px[1], g1.point_px[1], "Atlas and Gripper: same point")
C.eq(g2.width_index, g1.width_index, "Atlas and Gripper: same width")
local wide = net:predict(scene, wsg, { width_margin = 11 })
C.eq(wide.width_index, 11, "width_margin widens, capped")
local maps = net:maps(scene)
for _, k in ipairs({ "quality", "cos2", "sin2", "width", "angle_deg", "width_mm" }) do
  H.expect(maps[k] and maps[k]:width() == 224 and maps[k]:height() == 224, "map " .. k)
end
local function range(img)  -- over every 4th pixel
  local lo, hi = math.huge, -math.huge
  for v = 0, 223, 4 do
    for u = 0, 223, 4 do
      local x = img:get(u, v)
      lo, hi = math.min(lo, x), math.max(hi, x)
    end
  end
  return lo, hi
end
local lo, hi = range(maps.quality)
H.expect(lo >= 0 and hi <= 1 and maps.quality:max() <= 1, "quality in [0, 1]")
lo, hi = range(maps.angle_deg)
H.expect(lo >= -90 and hi <= 90, "angle map in [-90, 90]")
local c, s2 = maps.cos2:get(50, 60), maps.sin2:get(50, 60)
H.expect(math.abs(maps.angle_deg:get(50, 60) - math.deg(math.atan(s2, c) / 2)) < 1e-3, "angle map is atan2 / 2")
H.expect(math.abs(maps.width_mm:get(50, 60) - 70 * maps.width:get(50, 60)) < 1e-3, "width_mm = width x w_max_mm")

-- Errors name the bad value.
C.fails_with("must be an Atlas or a Gripper", net.predict, net, scene, "wsg50")
C.fails_with("width_margin must be in [0, 11], got 12", net.predict, net, scene, wsg, { width_margin = 12 })
local coarse = xg.scene.synthetic({ seed = 4, res_mm = 2, camera = false })
C.fails_with("2 mm/px does not match the model's 1.5 mm/px", net.maps, net, coarse)
C.fails_with("does not match", net.predict, net, scene, (wsg:atlas({ res_mm = 2 })))
C.fails_with("scene_px must be a multiple of 4", xg.grconvnet.create, { scene_px = 222 })
C.fails_with("cannot read", xg.grconvnet.load, W .. "/none")
C.fails_with("has kind 'xgrasp'", xg.grconvnet.load, xg.home .. "/assets/models/default")

-- Save and load: the same maps.
net:save(W .. "/net")
local back = xg.grconvnet.load(W .. "/net")
local m2 = back:maps(scene)
for _, p in ipairs({ { 10, 10 }, { 112, 100 }, { 200, 30 } }) do
  C.eq(m2.cos2:get(p[1], p[2]), maps.cos2:get(p[1], p[2]), "cos2 across save/load")
  C.eq(m2.quality:get(p[1], p[2]), maps.quality:get(p[1], p[2]), "quality across save/load")
end

-- The shipped baseline: trained on 2f-v1 labels only, and its grasp for a 2-finger gripper on a
-- held-out scene has a feasible action at its point (the argmax of the quality map lands on an
-- object, not on the table).
local shipped = xg.grconvnet.load(xg.home .. "/assets/models/grconvnet")
C.eq(shipped:meta().training_gripper, "2f-v1", "shipped: training gripper")
C.eq(shipped:meta().w_max_mm, 70, "shipped: width unit")
local franka = xg.gripper.load("franka")
local rule = xg.label.rule(franka:atlas())
local on_object = 0
for seed = 0, 3 do
  local s = xg.scene.synthetic({ seed = 100 + seed, split = "test", camera = false })
  local g = shipped:predict(s, franka)
  check_grasp(g, franka, "shipped, seed " .. seed)
  local c = rule:check(s, g.point_px[1], g.point_px[2], g.angle_index, g.width_index)
  if c.feasible_actions > 0 then on_object = on_object + 1 end
end
H.expect(on_object >= 3, ("shipped: %d of 4 points have a feasible action"):format(on_object))
-- The predicted width's index: atlas:nearest_width_index (the rounding predict uses), the ends
-- beyond the range; a grasp's width_index is it (plus the margin, 0 here).
local fa = franka:atlas()
for j = 0, 11 do C.eq(fa:nearest_width_index(fa:width_mm(j)), j, "nearest_width_index(W(" .. j .. "))") end
local mid = (fa:width_mm(3) + fa:width_mm(4)) / 2
C.eq(fa:nearest_width_index(mid - 1e-6), 3, "just below the midpoint")
C.eq(fa:nearest_width_index(mid + 1e-6), 4, "just above the midpoint")
C.eq(fa:nearest_width_index(-50), 0, "below the range: the narrowest")
C.eq(fa:nearest_width_index(1e6), 11, "beyond the range: the widest")
C.fails_with("Atlas:nearest_width_index: width", fa.nearest_width_index, fa, 0 / 0)
do
  local s = xg.scene.synthetic({ seed = 100, split = "test", camera = false })
  local g = shipped:predict(s, franka)
  C.eq(g.width_index, fa:nearest_width_index(g.predicted_width_mm), "predict's width index")
end

-- xgrasp train --arch grconvnet on a tiny dataset; bad options are usage errors.
H.expect_run(0, "done", "dataset", "--out", W .. "/data", "--scenes", "3", "--grippers", "2f-v1",
  "--seed", "5", "--no-camera", "--stride-px", "6")
H.expect_run(2, "--arch must be scene, xgrasp or grconvnet, got 'resnet'", "train", "--arch", "resnet",
  "--data", W .. "/data", "--out", W .. "/x")
H.expect_run(2, "--gripper and --batch are options of --arch grconvnet", "train", "--gripper", "2f-v1",
  "--data", W .. "/data", "--out", W .. "/x")
H.expect_run(1, "no labels for gripper '3f-v1' (it has 2f-v1)", "train", "--arch", "grconvnet",
  "--gripper", "3f-v1", "--data", W .. "/data", "--out", W .. "/x")
local out = H.expect_run(0, "GR-ConvNet, 2 epochs", "train", "--arch", "grconvnet", "--data", W .. "/data",
  "--out", W .. "/g", "--epochs", "2", "--batch", "2", "--val-fraction", "0", "--seed", "1", "--notes", "tiny")
C.contains(out, "losses.png", "train prints where the curves are")
local rows = 0
for _ in io.lines(W .. "/g/losses.csv") do rows = rows + 1 end
C.eq(rows, 3, "losses.csv: header + 2 epochs")
local trained = xg.grconvnet.load(W .. "/g")
C.eq(trained:meta().notes, "tiny", "notes stored")
C.eq(trained:meta().training_gripper, "2f-v1", "training gripper stored")
check_grasp(trained:predict(scene, wsg), wsg, "tiny model")

-- xg.grconvnet.train: progress per step, resume keeps the epochs done.
local steps = 0
local h = xg.grconvnet.train({ data = W .. "/data", out = W .. "/g2", epochs = 1, batch = 3, val_fraction = 0,
  progress = function(p) steps = steps + 1; H.expect(p.steps == 1 and p.loss == p.loss, "progress") end })
C.eq(steps, 1, "one step per batch")
local h2 = xg.grconvnet.train({ data = W .. "/data", out = W .. "/g2", epochs = 2, batch = 3, val_fraction = 0,
  resume = true })
C.eq(#h2, 2, "resumed history")
C.eq(h2[1].train, h[1].train, "first epoch kept on resume")
C.fails_with("'progress' must be a function", xg.grconvnet.train, { data = W .. "/data", out = W .. "/g3",
  progress = 5 })
-- The XGrasp loader refuses a GR-ConvNet folder, saying what it is.
C.fails_with("not an XGrasp model", xg.model.load, xg.home .. "/assets/models/grconvnet")
print("test_grconvnet: ok")
