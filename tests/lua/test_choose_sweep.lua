-- Fleet choice, calibration and design sweeps: xgrasp choose, xg.choose, the calibration
-- library, xgrasp eval --calibrate / --choose / --reliability, xgrasp sweep.
local H = dofile(xg.home .. "/tests/lua/helpers.lua")
local cal = require("calibration")
local W = H.work .. "/choose"
xg.fs.mkdir(W)

-- Calibration: PAV gives a monotone map that fits a known step; ECE of a calibrated score is
-- small and of an overconfident one large.
local list = {}
for k = 1, 2000 do
  local s = (k % 20) / 20
  -- Success with probability 0.2 below 0.5 and 0.9 above: a uniform draw per pair from a
  -- multiplicative hash, independent of the score.
  local u = ((k * 7919) % 1000) / 1000
  list[#list + 1] = { score = s, success = u < (s < 0.5 and 0.2 or 0.9) }
end
local fit = cal.fit_isotonic(list)
for k = 2, #fit.y do H.expect(fit.y[k] >= fit.y[k - 1] and fit.x[k] > fit.x[k - 1], "isotonic map is monotone") end
H.expect(math.abs(cal.apply(fit, 0.1) - 0.2) < 0.06 and math.abs(cal.apply(fit, 0.9) - 0.9) < 0.06,
  ("map fits the steps: %.3f, %.3f"):format(cal.apply(fit, 0.1), cal.apply(fit, 0.9)))
local calibrated = {}
for k, p in ipairs(list) do calibrated[k] = { score = cal.apply(fit, p.score), success = p.success } end
H.expect(cal.reliability(calibrated, 10).ece < 0.01, "calibrated ECE")
local over = {}
for k, p in ipairs(list) do over[k] = { score = 1, success = p.success } end
local rate = 0
for _, p in ipairs(list) do rate = rate + (p.success and 1 or 0) / #list end
H.expect(math.abs(cal.reliability(over, 10).ece - (1 - rate)) < 1e-9, "all-1 scores: ECE = 1 - success rate")
-- Ranks for scores outside [0, 1].
H.expect(not cal.in_unit_range({ { score = -3 } }) and cal.normalise({ { score = -3 }, { score = 5 } })[2].score == 1, "rank scores")

-- A calibration file that is not monotone is refused, naming the file.
local bad_model = W .. "/badmodel"
xg.fs.mkdir(bad_model)
xg.json.write(bad_model .. "/calibration.json", { x = { 0, 1 }, y = { 0.9, 0.1 } })
local okb, err = pcall(cal.load, bad_model)
H.expect(not okb and tostring(err):find("not a monotone map", 1, true), tostring(err))

-- A bad geometry entry is refused too, naming it.
xg.json.write(bad_model .. "/calibration.json", { x = { 0, 1 }, y = { 0.1, 0.9 }, geometry = { x = { 0 }, y = { 2 } } })
okb, err = pcall(cal.load, bad_model)
H.expect(not okb and tostring(err):find("geometry entry", 1, true), tostring(err))

-- The search's confidence: the learned path's map; on a geometry fallback the geometry entry of
-- the search's own score (score / agreement), or without one the learned map times the agreement.
local two = { x = { 0.5, 1 }, y = { 0.6, 0.9 } }
H.expect(cal.search_confidence(two, { score = 0.7, agreement = 0.99, geometry_fallback = false }) == 0.9, "learned path")
H.expect(math.abs(cal.search_confidence(two, { score = 0.2, agreement = 0.25, geometry_fallback = true }) - 0.9 * 0.25) < 1e-12,
  "fallback without a geometry entry: times the agreement")
two.geometry = { x = { 0.5, 1 }, y = { 0.3, 0.55 } }
H.expect(cal.search_confidence(two, { score = 0.2, agreement = 0.25, geometry_fallback = true }) == 0.55,
  "fallback: the geometry entry of score / agreement (0.8)")
H.expect(cal.search_confidence(two, { score = 0.1, agreement = 0.25, geometry_fallback = true }) == 0.3, "own score 0.4")
H.expect(cal.search_confidence(two, { score = 0.1, agreement = 0, geometry_fallback = true }) == 0, "no agreement")

-- choose on a synthetic scene: a ranking of every gripper, sorted by confidence, and the picture.
H.expect_run(0, "scene", "scene", "--synthetic", "--seed", "5", "--out", W .. "/scene")
local fleet = "wsg50,robotiq_3f,delto_dg4f"
local out = H.expect_run(0, "chosen    ", "choose", "--scene", W .. "/scene", "--grippers", fleet, "--out", W .. "/c")
local doc = xg.json.read(W .. "/c/choice.json")
H.expect(#doc.ranking == 3, "one entry per gripper")
-- The shipped calibration measures lift rates: the ranking is by the lift confidence, which is
-- the confidence times the gripper's rate (so never above it).
for k = 1, #doc.ranking do
  local r = doc.ranking[k]
  H.expect(r.lift_confidence ~= nil and r.lift_confidence <= r.confidence + 1e-12, "lift confidence")
  if k > 1 then H.expect(r.lift_confidence <= doc.ranking[k - 1].lift_confidence, "ranked by lift confidence") end
end
H.expect(doc.chosen == doc.ranking[1].gripper and doc.calibrated == true, "chosen is the first, calibrated")
H.expect(doc.ranking[1].confidence > 0 and doc.ranking[1].confidence <= 1, "a probability")
H.expect(xg.image.load(W .. "/c/choice.png"):width() > 3 * 224, "side by side")
-- The same from Lua.
local c = xg.choose(xg.scene.load(W .. "/scene"), { "wsg50", "robotiq_3f", "delto_dg4f" })
H.expect(c.chosen == doc.chosen and #c.ranking == 3, "xg.choose agrees with xgrasp choose")
-- Physics confirms the top candidates.
H.expect_run(0, "physics:", "choose", "--scene", W .. "/scene", "--grippers", fleet, "--physics", "--top", "2", "--out", W .. "/cp")
-- Bad fleets.
H.expect_run(1, "unknown gripper 'nope'", "choose", "--scene", W .. "/scene", "--grippers", "wsg50,nope", "--out", W .. "/x")
H.expect_run(1, "listed twice", "choose", "--scene", W .. "/scene", "--grippers", "wsg50,wsg50", "--out", W .. "/x")
H.expect_run(2, "--grippers is required", "choose", "--scene", W .. "/scene", "--out", W .. "/x")

-- eval --calibrate on a few scenes writes a monotone map; eval --choose prints the comparison.
H.expect_run(0, "ECE", "eval", "--calibrate", "--scenes", "10", "--seed", "9150", "--views", "canonical",
  "--grippers", "wsg50,dh3", "--out", W .. "/cal.json")
local f = xg.json.read(W .. "/cal.json")
for k = 2, #f.y do H.expect(f.y[k] >= f.y[k - 1], "fitted map monotone") end
-- --geometry adds the height segmentation's map to that file and keeps the rest.
H.expect_run(0, "its geometry entry", "eval", "--calibrate", "--geometry", "--scenes", "10", "--seed", "9150",
  "--grippers", "wsg50,dh3", "--out", W .. "/cal.json")
local fg = cal.load_file(W .. "/cal.json")
H.expect(fg.geometry and fg.geometry.fitted_on.realism == true and #fg.geometry.x >= 1, "geometry entry")
H.expect(#fg.x == #f.x and fg.x[1] == f.x[1] and fg.fitted_on.seed == f.fitted_on.seed, "the learned map kept")
H.expect(fg.geometry.fitted_on.grasps + fg.geometry.fitted_on.none == 20, "10 scenes x 2 grippers")
H.expect(xg.fs.exists(W .. "/cal-geometry-fit.png"), "geometry fit diagram")
-- Refitting the learned map keeps the geometry entry (it was fitted on its own scenes).
H.expect_run(0, "kept      the geometry entry", "eval", "--calibrate", "--scenes", "10", "--seed", "9160",
  "--views", "canonical", "--grippers", "wsg50,dh3", "--physics-scenes", "0", "--out", W .. "/cal.json")
local fr = cal.load_file(W .. "/cal.json")
H.expect(fr.fitted_on.seed == 9160 and fr.geometry and #fr.geometry.x == #fg.geometry.x, "geometry kept on a refit")
H.expect_run(2, "does not exist", "eval", "--calibrate", "--geometry", "--scenes", "10", "--grippers", "wsg50",
  "--out", W .. "/none/cal.json")
local md = H.expect_run(0, "fleet average", "eval", "--choose", "--scenes", "4", "--physics-scenes", "2",
  "--grippers", "wsg50,robotiq_3f", "--out", W .. "/ec")
local rep = xg.json.read(W .. "/ec/choose.json")
H.expect(rep.scenes == 4 and rep.physics_scenes == 2 and #rep.per_scene == 4, "choose report")
-- The printed rates, recomputed from the per-scene records.
local den, chosen_ok, single = 0, 0, { wsg50 = 0, robotiq_3f = 0 }
for _, s in ipairs(rep.per_scene) do
  if s.any_rule then
    den = den + 1
    if s.chosen and s.rule.by_gripper[s.chosen] then chosen_ok = chosen_ok + 1 end
    for n in pairs(single) do single[n] = single[n] + (s.rule.by_gripper[n] and 1 or 0) end
  end
end
local r = rep.rule_any_success
H.expect(r.scenes == den, "denominator")
if den > 0 then
  H.expect(math.abs(r.chosen - 100 * chosen_ok / den) < 1e-9, "chosen rate")
  H.expect(math.abs(r.average - 100 * (single.wsg50 + single.robotiq_3f) / 2 / den) < 1e-9, "fleet average")
  H.expect(math.abs(r.best - 100 * math.max(single.wsg50, single.robotiq_3f) / den) < 1e-9, "best single")
end

-- eval --reliability redraws diagrams from a Table 1 folder.
H.expect_run(0, "wsg50", "eval", "--table", "1", "--scenes", "2", "--grippers", "wsg50", "--methods", "search,rule",
  "--out", W .. "/t1")
H.expect_run(0, "| canonical | search |", "eval", "--reliability", W .. "/t1")
H.expect(xg.fs.exists(W .. "/t1/reliability-canonical.png") and xg.fs.exists(W .. "/t1/reliability.json"), "diagrams")
H.expect_run(1, "trials.json", "eval", "--reliability", W .. "/nothing-here")

-- sweep: the spec files are written and load; on boxes (every side 15-150 mm) the success
-- (truth: some action passes on the true masks) never falls as the stroke grows, and a 20 mm
-- stroke takes fewer boxes than a 160 mm one.
H.expect_run(0, "2f-v1-stroke160", "sweep", "--gripper", "2f-v1", "--param", "stroke_mm=20:160:35", "--scenes", "12",
  "--families", "box", "--method", "truth", "--out", W .. "/sw")
local sw = xg.json.read(W .. "/sw/sweep.json")
local by_stroke = {}
for _, r in ipairs(sw.rows) do
  if r.family == "all" then by_stroke[#by_stroke + 1] = r end
end
H.expect(#by_stroke == 5, "five variants")
table.sort(by_stroke, function(a, b) return a.values.stroke_mm < b.values.stroke_mm end)
for k = 2, #by_stroke do
  H.expect(by_stroke[k].success >= by_stroke[k - 1].success, ("success falls from stroke %g to %g"):format(
    by_stroke[k - 1].values.stroke_mm, by_stroke[k].values.stroke_mm))
end
H.expect(by_stroke[#by_stroke].success > by_stroke[1].success, "wider strokes take the wide boxes")
local g160 = xg.gripper.load(W .. "/sw/grippers/2f-v1-stroke160.lua")
H.expect(math.abs(g160:w_max_mm() - 160) < 1e-9 and g160:check().max_width_error_mm <= 1.5, "variant spec is true to its widths")
H.expect(xg.fs.exists(W .. "/sw/sweep.png") and xg.fs.exists(W .. "/sw/sweep.csv"), "csv and plot")
-- Errors: an unknown parameter, a bad range, a rotary gripper's stroke.
H.expect_run(2, "unknown parameter 'stroke'", "sweep", "--gripper", "2f-v1", "--param", "stroke=1:2:1", "--out", W .. "/x")
H.expect_run(2, "need FROM <= TO", "sweep", "--gripper", "2f-v1", "--param", "stroke_mm=100:40:10", "--out", W .. "/x")
H.expect_run(2, "needs linear fingers", "sweep", "--gripper", "3f-v2", "--param", "stroke_mm=60:80:20", "--scenes", "1", "--out", W .. "/x")
print("choose and sweep: ok")
