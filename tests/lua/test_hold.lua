-- The lift confidence: xg.predictor.hold_features, the logistic head (scripts/lib/hold_head.lua)
-- and `xgrasp hold fit / check` on physics labels from `xgrasp dataset --physics`.
local H = dofile(xg.home .. "/tests/lua/helpers.lua")
local head = require("hold_head")
local W = H.work

-- 1. The features of an action are the ones the search computes: the truth predictor searches
-- the true masks, so its grasp's hold features equal hold_features at the same action.
local scene = xg.scene.synthetic({ split = "test", seed = 3, camera = false })
local g = xg.gripper.load("robotiq_3f")
local truth = xg.predictor.load({ method = "truth" })
local grasp = truth:predict(scene, g, { hold_candidates = 4 })
H.expect(grasp.feasible and grasp.hold_features, "truth grasp with hold features")
local f = xg.predictor.hold_features(scene, g, { { grasp.point_px[1], grasp.point_px[2], grasp.angle_index,
  grasp.width_index } })[1]
for _, key in ipairs({ "contacts", "nested", "cone", "pad_mm", "depth_mm", "offset_mm", "torque_nm" }) do
  H.expect(math.abs(f[key] - grasp.hold_features[key]) < 1e-9, ("hold feature %s: %s vs %s"):format(key,
    tostring(f[key]), tostring(grasp.hold_features[key])))
end
H.expect(f.force_closure == grasp.hold_features.force_closure and math.abs(f.score - grasp.hold) < 1e-6, "closure, score (a float in the grasp)")
local ok, err = pcall(xg.predictor.hold_features, scene, g, { { 500, 10, 0, 0 } })
H.expect(not ok and tostring(err):find("outside the 224 x 224 scene", 1, true), tostring(err))
ok, err = pcall(xg.predictor.hold_features, scene, g, { { 10, 10, 72, 0 } })
H.expect(not ok and tostring(err):find("outside 72 angles x 12 widths", 1, true), tostring(err))

-- 2. The fit: on samples whose outcome follows one feature, that feature's weight is positive,
-- and (with an unpenalised bias) the mean confidence equals the success rate on the fit data.
local samples = {}
local state = 7
local function rand()
  state = (state * 48271) % 2147483647
  return state / 2147483647
end
for k = 1, 400 do
  local x = { 1 }
  for d = 2, #head.FEATURES do x[d] = rand() end
  local y = (x[2] + 0.3 * (rand() - 0.5) > 0.5) and 1 or 0
  samples[k] = { x = x, y = y }
end
local w = head.fit(samples, 1.0)
H.expect(#w == #head.FEATURES and w[2] > 3, "the feature that decides gets a large positive weight: " .. tostring(w[2]))
local mean_p, mean_y = 0, 0
for _, s in ipairs(samples) do mean_p, mean_y = mean_p + head.predict(w, s.x), mean_y + s.y end
H.expect(math.abs(mean_p - mean_y) / #samples < 1e-6, ("mean confidence %.6f vs rate %.6f"):format(mean_p / 400, mean_y / 400))

-- 3. hold fit / check on real physics labels, and the confidence of a grasp.
local function dataset(dir, ...)
  H.expect_run(0, "physics ", "dataset", "--out", dir, "--no-camera", "--physics", "--physics-points", "3",
    "--threads", "1", ...)
end
dataset(W .. "/a", "--scenes", "3", "--grippers", "2f-v1,3f-v1", "--seed", "4")
dataset(W .. "/b", "--scenes", "2", "--split", "test", "--grippers", "wsg50,robotiq_3f", "--seed", "5")
local fit_out = H.expect_run(0, "validate ", "hold", "fit", "--data", W .. "/a", "--validate", W .. "/b",
  "--out", W .. "/hold.json")
local model = head.load(W .. "/hold.json")
H.expect(model and #model.weights == #head.FEATURES and model.validation.trials > 0, "head written")
H.expect(model.validation.ece >= 0 and model.validation.ece <= 1 and xg.fs.exists(W .. "/hold-reliability.png"),
  "validation ECE and diagram")
local check = H.expect_run(0, "check ", "hold", "check", "--data", W .. "/b", "--model", W .. "/hold.json")
H.expect(check:find(("ECE %.3f"):format(model.validation.ece), 1, true), "check agrees with fit:\n" .. check .. fit_out)
local h = {}
for k, v in pairs(grasp.hold_features) do h[k] = v end
h.score = grasp.hold
local c = head.confidence(model, h, g:fingers(), grasp.width_index)
H.expect(c > 0 and c < 1 and math.abs(c - head.predict(model.weights, head.features(h, g:fingers(), grasp.width_index))) < 1e-12,
  "a grasp's lift confidence")
H.expect(head.grasp_confidence(model, grasp, g:fingers()) == c, "grasp_confidence reads the grasp's own fields")

-- check --trials: the head on the grasps the search picked in an eval --table 2 run.
H.expect_run(0, "| wsg50 |", "eval", "--table", "2", "--objects", "2", "--simple", "1", "--attempts", "1",
  "--clutter", "0", "--grippers", "wsg50", "--methods", "search", "--out", W .. "/t2")
H.expect_run(0, "check     2 trials", "hold", "check", "--trials", W .. "/t2/results.json", "--model", W .. "/hold.json")
-- fit --calibrate: an isotonic map from the head's output to the outcomes of the search's grasps.
H.expect_run(0, "picks ", "hold", "fit", "--data", W .. "/a", "--calibrate", W .. "/t2/results.json",
  "--out", W .. "/hold-cal.json")
local mc = head.load(W .. "/hold-cal.json")
H.expect(mc.calibration and mc.calibration.trials == 2 and #mc.calibration.x >= 1, "calibration stored")
local raw = head.predict(mc.weights, head.features(h, g:fingers(), grasp.width_index))
H.expect(head.confidence(mc, h, g:fingers(), grasp.width_index) == require("calibration").apply(mc.calibration, raw),
  "the confidence goes through the map")
local broken = xg.json.read(W .. "/hold-cal.json")
broken.calibration.y[1] = 2
xg.json.write(W .. "/hold-broken.json", broken)
H.expect_run(2, "calibration must be a monotone map", "hold", "check", "--trials", W .. "/t2/results.json",
  "--model", W .. "/hold-broken.json")
H.expect_run(2, "is not the results.json of xgrasp eval --table 2", "hold", "check", "--trials", W .. "/hold.json",
  "--model", W .. "/hold.json")
H.expect_run(2, "give --data DIR[,DIR...] or --trials", "hold", "check", "--model", W .. "/hold.json")

-- predict reports the shipped head's lift confidence (assets/models/scene/hold.json) in grasp.json.
H.expect_run(0, "lift confidence", "predict", "--synthetic", "--gripper", "wsg50", "--out", W .. "/p")
local pj = xg.json.read(W .. "/p/grasp.json")
H.expect(type(pj.lift_confidence) == "number" and pj.lift_confidence > 0 and pj.lift_confidence < 1, "lift_confidence")

-- Bad input: clear errors, exit 2.
H.expect_run(2, "no head at", "hold", "check", "--data", W .. "/b", "--model", W .. "/none.json")
local bad = assert(io.open(W .. "/bad.json", "w"))
bad:write('{"format": "xgrasp-hold-head", "version": 1, "weights": [1, 2]}')
bad:close()
H.expect_run(2, "bad.json': weights must be 12 numbers", "hold", "check", "--data", W .. "/b", "--model", W .. "/bad.json")
xg.fs.mkdir(W .. "/empty")
H.expect_run(2, "has no physics labels", "hold", "fit", "--data", W .. "/empty", "--out", W .. "/x.json")
H.expect_run(2, "unknown action 'nope'", "hold", "nope")
-- A physics label file with an action outside the scene is refused naming the file.
local victim
for _, name in ipairs(xg.fs.list(W .. "/b/physics")) do
  local d = xg.json.read(W .. "/b/physics/" .. name)
  if not victim and #d.trials > 0 then victim = { name = name, doc = d } end
end
H.expect(victim ~= nil, "dataset b has a physics file with trials")
victim.doc.trials[1].u = 9999
xg.fs.mkdir(W .. "/c")
xg.fs.mkdir(W .. "/c/physics")
xg.fs.mkdir(W .. "/c/scenes")
xg.json.write(W .. "/c/physics/" .. victim.name, victim.doc)
H.expect_run(0, "", "scene", "--synthetic", "--seed", "1", "--out", ("%s/c/scenes/scene-%06d"):format(W, victim.doc.scene))
H.expect_run(2, victim.name .. "': xg.predictor.hold_features: actions[1]", "hold", "check", "--data", W .. "/c",
  "--model", W .. "/hold.json")
-- The search computes the same lift confidence in C++ (core/search/lift_head.h) from its model's
-- hold.json, reports it for every grasp, and with lift_weight ranks by it.
local search = xg.predictor.load({ method = "search", model = xg.home .. "/assets/models/scene" })
local shipped = head.load(xg.home .. "/assets/models/scene/hold.json")
local cam = xg.scene.synthetic({ split = "test", seed = 5, camera = false })
local sg = search:predict(cam, g, { top_k = 3, lift_weight = 0 })
H.expect(sg.feasible and type(sg.lift_confidence) == "number", "the search reports lift_confidence")
for _, c in ipairs(sg.candidates) do
  local lua_side = head.grasp_confidence(shipped, c, g:fingers())
  H.expect(math.abs(c.lift_confidence - lua_side) < 1e-6,
    ("C++ and Lua lift confidence: %s vs %s"):format(tostring(c.lift_confidence), tostring(lua_side)))
end
local ranked = search:predict(cam, g, { top_k = 3 })  -- lift_weight 1 by default
H.expect(ranked.feasible and ranked.lift_confidence >= sg.lift_confidence - 1e-6,
  ("ranked by it, the first grasp's lift confidence does not fall: %s vs %s"):format(
    tostring(ranked.lift_confidence), tostring(sg.lift_confidence)))
ok, err = pcall(search.predict, search, cam, g, { lift_weight = -1 })
H.expect(not ok and tostring(err):find("lift_weight must be in [0, 10]", 1, true), tostring(err))
-- The feature vector the head is fitted on is the search's own (core/search/lift_head.h).
local x = xg.predictor.lift_features({ contacts = 2, cone = 0.25, force_closure = true, pad_mm = 3, depth_mm = 20,
  offset_mm = 10, torque_nm = 0.05, score = 0.4 }, 2, 11)
local want = { 1, 0.75, 1, 0.5, 1, math.log(2), 0.5, 1, 0, 0.4, 1, 1 }
for k = 1, #want do H.expect(math.abs(x[k] - want[k]) < 1e-12, ("lift feature %d: %s vs %s"):format(k, x[k], want[k])) end
ok, err = pcall(xg.predictor.lift_features, {}, 5, 0)
H.expect(not ok and tostring(err):find("fingers must be 2, 3 or 4, got 5", 1, true), tostring(err))
ok, err = pcall(xg.predictor.lift_features, {}, 2, 12)
H.expect(not ok and tostring(err):find("width index 12 is outside 0..11", 1, true), tostring(err))
-- A model folder without hold.json: no lift confidence; with a broken one: an error naming it.
xg.fs.mkdir(W .. "/net")
for _, name in ipairs({ "model.json", "weights.pt", "inference.bin" }) do
  local src = assert(io.open(xg.home .. "/assets/models/scene/" .. name, "rb"))
  local dst = assert(io.open(W .. "/net/" .. name, "wb"))
  dst:write(src:read("a"))
  src:close()
  dst:close()
end
local bare = xg.predictor.load({ method = "search", model = W .. "/net" })
H.expect(bare:predict(cam, g).lift_confidence == nil, "no hold.json, no lift confidence")
local broken_head = assert(io.open(W .. "/net/hold.json", "w"))
broken_head:write('{"format": "xgrasp-hold-head", "version": 1, "weights": [1]}')
broken_head:close()
ok, err = pcall(xg.predictor.load, { method = "search", model = W .. "/net" })
H.expect(not ok and tostring(err):find("hold.json': weights must be 12 numbers", 1, true), tostring(err))
print("test_hold: ok")
