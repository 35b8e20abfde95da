-- `xgrasp eval --table 1` on a tiny experiment: results.json (method -> gripper -> {sr, n, ms_mean,
-- ms_median}), trials.json, the markdown table and the scatter plot; bad options fail clearly.
local H = dofile(xg.home .. "/tests/lua/helpers.lua")

H.expect_run(0, "--scenes", "eval", "--table", "1", "--help")
H.expect_run(2, "--methods: unknown method 'centroid' (available: search, awp, centroid_awp, grconvnet, grconvnet_awp, analytic_pcl, truth; also search_score)",
  "eval", "--table", "1", "--scenes", "1", "--methods", "awp,centroid", "--out", H.work .. "/x")
H.expect_run(2, "--scenes", "eval", "--table", "1", "--scenes", "0", "--out", H.work .. "/x")

-- xg.scene.segment (what centroid_awp and analytic_pcl see): on single-object scenes one segment
-- that covers (nearly) the ground-truth mask; bad options are errors naming the option.
for seed = 2, 4 do
  local scene = xg.scene.synthetic({ split = "test", seed = seed, max_objects = 1, camera = false })
  local seg, labels, segments = xg.scene.segment(scene, { min_height_mm = 2 })
  local gt = scene:objects()[1].pixels
  H.expect(#segments == 1, ("seed %d: %d segments of one object"):format(seed, #segments))
  H.expect(math.abs(segments[1].pixels - gt) <= 0.1 * gt, ("seed %d: %d px vs %d"):format(seed, segments[1].pixels, gt))
  H.expect(labels:width() == 224 and seg:objects()[1].family == "segment" and seg:mask(1):count() == segments[1].pixels,
    "segmented scene")
end
local ok, err = pcall(xg.scene.segment, xg.scene.synthetic({ split = "test", seed = 0, camera = false }),
  { cluster_tolerance_mm = -1 })
H.expect(not ok and tostring(err):find("cluster_tolerance_mm", 1, true), tostring(err))

-- Two scenes, two grippers, every method (the default).
local out = H.work .. "/t1"
local text = H.expect_run(0, "| Method | wsg50 | delto_dg4f |", "eval", "--table", "1", "--scenes", "2",
  "--grippers", "wsg50,delto_dg4f", "--views", "canonical", "--out", out)
local methods = { "search", "awp", "centroid_awp", "grconvnet", "grconvnet_awp", "analytic_pcl", "truth" }
local r = xg.json.read(out .. "/results.json")
for _, m in ipairs(methods) do
  H.expect(type(r[m]) == "table", "results.json lacks method " .. m)
  for _, g in ipairs({ "wsg50", "delto_dg4f" }) do
    local e = r[m][g]
    H.expect(type(e) == "table", ("results.json lacks %s/%s"):format(m, g))
    H.expect(e.n == 2, ("%s/%s: n = %s, expected 2"):format(m, g, tostring(e.n)))
    H.expect(e.sr >= 0 and e.sr <= 1, ("%s/%s: sr %s outside [0, 1]"):format(m, g, tostring(e.sr)))
    H.expect(e.ms_mean > 0 and e.ms_median > 0, ("%s/%s: times"):format(m, g))
    H.expect(e.errors == 0, ("%s/%s: %d errors"):format(m, g, e.errors))
  end
end
local n = 0
for _ in pairs(r) do n = n + 1 end
H.expect(n == #methods, "results.json holds exactly the methods run, got " .. n)

-- Every trial is listed, and its success is the rule at its grasp against the ground truth.
local t = xg.json.read(out .. "/trials.json")
H.expect(t.format == "xgrasp-eval-table1" and t.scenes == 2 and #t.trials == 2 * 2 * #methods, "trials.json")
H.expect(t.grconvnet and t.grconvnet:find("assets/models/grconvnet", 1, true), "trials.json names the GR-ConvNet")
local ok_count = {}
for _, tr in ipairs(t.trials) do
  H.expect(type(tr.success) == "boolean" and tr.error == nil, "trial outcome")
  local key = tr.method .. "/" .. tr.gripper
  ok_count[key] = (ok_count[key] or 0) + (tr.success and 1 or 0)
end
for _, m in ipairs(methods) do
  for _, g in ipairs({ "wsg50", "delto_dg4f" }) do
    H.expect(math.abs(ok_count[m .. "/" .. g] / 2 - r[m][g].sr) < 1e-9, "sr matches the trials")
  end
end
-- Recheck one trial's success with the rule directly.
local first = t.trials[1]
local scene = xg.scene.synthetic({ split = "test", seed = first.scene_seed, camera = false })
local rule = xg.label.rule(xg.gripper.load(first.gripper):atlas({ res_mm = 1.5 }))
H.expect((not first.none and rule:check(scene, first.point_px[1], first.point_px[2], first.angle_index,
  first.width_index).passes) == first.success,
  "trial success is RuleAtlas:check on the ground truth")

local md = assert(io.open(out .. "/table1.md")):read("a")
H.expect(md:find("| awp (GPP + AWP) |", 1, true) and md:find("| search (scene network + rule) |", 1, true)
  and md:find("| centroid_awp (Centroid + AWP) |", 1, true) and md:find("| analytic_pcl (PCL masks) |", 1, true)
  and md:find("| truth (GT masks) *(reference)* |", 1, true), md)
H.expect(md:find("| grconvnet (GR-ConvNet) |", 1, true) and md:find("| grconvnet_awp (GR-ConvNet + AWP) |", 1, true), md)

-- GR-ConvNet + AWP takes GR-ConvNet's point: the same pixel in every scene and gripper.
local point = {}
for _, tr in ipairs(t.trials) do
  if tr.method == "grconvnet" then point[tr.scene_seed .. "/" .. tr.gripper] = tr.point_px end
end
for _, tr in ipairs(t.trials) do
  if tr.method == "grconvnet_awp" then
    local p = point[tr.scene_seed .. "/" .. tr.gripper]
    H.expect(p and p[1] == tr.point_px[1] and p[2] == tr.point_px[2], "grconvnet_awp uses GR-ConvNet's point")
  end
end
-- A GR-ConvNet folder that is not one is an error naming it.
H.expect_run(1, "model.json", "eval", "--table", "1", "--scenes", "1", "--methods", "grconvnet", "--grconvnet",
  H.work .. "/nowhere", "--out", H.work .. "/x")
H.expect(text:find("success_vs_time.png", 1, true), text)
local png = xg.image.load(out .. "/success_vs_time.png")
H.expect(png:width() > 100 and png:height() > 100, "scatter plot size")
H.expect(xg.fs.exists(out .. "/success_by_gripper.png"), "bar chart")
H.expect(not xg.fs.exists(out .. "/results-camera.json"), "no camera view asked for")

-- The camera view: xg.scene.synthetic{reprojected = true} gives the noisy perspective frame on the
-- canonical grid, with the rendered scene's ground-truth masks.
local canon, view = xg.scene.synthetic({ split = "test", seed = 5, reprojected = true })
H.expect(view and view:width() == canon:width() and view:height() == canon:height(), "camera view grid")
H.expect(#view:objects() == #canon:objects() and view:mask(1):count() == canon:mask(1):count(), "same masks")
local near, raised = 0, 0
for v = 0, 223, 2 do
  for u = 0, 223, 2 do
    local a = canon:height_mm(u, v)
    if a and a > 2 then
      raised = raised + 1
      local b = view:height_mm(u, v)
      if b and math.abs(a - b) < 3 then near = near + 1 end
    end
  end
end
H.expect(raised > 50 and near > 0.6 * raised, ("object heights seen by the camera: %d of %d"):format(near, raised))
local ok_v, err_v = pcall(xg.scene.synthetic, { seed = 1, camera = false, reprojected = true })
H.expect(not ok_v and tostring(err_v):find("needs camera", 1, true), tostring(err_v))
H.expect_run(2, "--views: unknown view 'noisy'", "eval", "--table", "1", "--scenes", "1", "--views", "noisy",
  "--out", H.work .. "/x")
local outc = H.work .. "/t1c"
local textc = H.expect_run(0, "## Camera view", "eval", "--table", "1", "--scenes", "1", "--grippers", "wsg50",
  "--methods", "awp,truth", "--out", outc)
H.expect(textc:find("avg (novel), camera view", 1, true), textc)
local rc = xg.json.read(outc .. "/results-camera.json")
local r1 = xg.json.read(outc .. "/results.json")
H.expect(rc.awp.wsg50.n == 1 and rc.truth.wsg50.n == 1, "camera-view results")
H.expect(rc.truth.wsg50.sr == r1.truth.wsg50.sr, "the GT-mask reference sees the same masks in both views")
local views_seen = {}
for _, tr in ipairs(xg.json.read(outc .. "/trials.json").trials) do views_seen[tr.view] = (views_seen[tr.view] or 0) + 1 end
H.expect(views_seen.canonical == 2 and views_seen.camera == 2, "trials per view")
-- --keep-others reruns one method: the other rows come from the earlier trials unchanged, and a
-- run of other scenes is refused, naming the file. The kept trials may carry the previous
-- release's names (rule here): they are read as the new ones, and --methods xgrasp warns.
local trials_path = outc .. "/trials.json"
local old_run = assert(io.open(trials_path)):read("a")
local f = assert(io.open(trials_path, "w"))
f:write((old_run:gsub('"method": "truth"', '"method": "rule"')))
f:close()
local kept, kept_err = H.expect_run(0, "rerun with --keep-others", "eval", "--table", "1", "--scenes", "1",
  "--grippers", "wsg50", "--methods", "xgrasp", "--keep-others", "--out", outc)
H.expect(kept_err:find("method 'xgrasp' is now 'awp'", 1, true), kept_err)
H.expect(kept:find("for awp, rerun with --keep-others", 1, true), kept)
H.expect(kept:find("truth (GT masks)", 1, true), kept)
local rk = xg.json.read(outc .. "/results-camera.json")
H.expect(rk.truth.wsg50.sr == rc.truth.wsg50.sr and rk.truth.wsg50.n == 1 and rk.awp.wsg50.n == 1, "kept rows")
local tk = xg.json.read(outc .. "/trials.json")
H.expect(#tk.trials == 4 and tk.rerun[1] == "awp" and #tk.methods == 2, "trials of both methods, once each")
H.expect_run(2, "trials.json' has 1 scenes from seed 0", "eval", "--table", "1", "--scenes", "2", "--grippers",
  "wsg50", "--methods", "awp", "--keep-others", "--out", outc)
H.expect_run(2, "--keep-others: no earlier run", "eval", "--table", "1", "--scenes", "1", "--methods", "awp",
  "--keep-others", "--out", H.work .. "/none")
print("test_eval_table1: ok")
