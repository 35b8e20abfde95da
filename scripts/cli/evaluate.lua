-- Rule-based success of a predictor on held-out synthetic scenes, per gripper and view
local cli = require("cli")
local progress = require("progress")
local predictors = require("predictors")

local NOVEL = "wsg50,franka,robotiq_3f,barrett,kinova_kg3,delto_dg3f,dh3"

local opt = cli.parse({
  command = "evaluate",
  usage = "[--method search|awp|truth] [--model DIR] [--views canonical,camera] [--grippers LIST]\n" ..
    "        [--scenes 20] [--seed 1000] [--out REPORT.json]",
  summary = "Renders held-out synthetic scenes (test objects unless --split train), predicts one grasp\n" ..
    "per scene, gripper and view, and checks it with the decision rule (R1 no collision, R2 every\n" ..
    "finger reaches the object, R3 centred contact) against the ground-truth objects. Views:\n" ..
    "canonical (the clean top-down render) and camera (the noisy perspective RGB-D frame through\n" ..
    "the cloud pipeline, judged on the same true objects). Prints per view and gripper: success,\n" ..
    "'point ok' (the chosen point has some action that passes), 'chance' (the success of an\n" ..
    "action drawn at random at the same point), 'bound' (scenes where some action passes at some\n" ..
    "point of the true objects: an exhaustive search, the most any method can reach), 'none'\n" ..
    "(the predictor said no action is feasible) and the median time per grasp (the scene network's\n" ..
    "pass counted in full for every gripper).",
  options = predictors.with({
    { "views", arg = "LIST", help = "canonical, camera or both (comma-separated)", default = "canonical" },
    { "grippers", arg = "LIST", help = "comma-separated gripper names or paths", default = NOVEL },
    { "scenes", arg = "N", help = "scenes per gripper", default = 20, type = "integer", min = 1, max = 100000 },
    { "seed", arg = "S", help = "first scene seed (scene k uses seed + k)", default = 1000, type = "integer", min = 0 },
    { "split", arg = "NAME", help = "object set: test or train", default = "test", choices = { "test", "train" } },
    { "max-objects", arg = "N", help = "objects per scene at most", default = 3, type = "integer", min = 1, max = 20 },
    { "realism", help = "draw each scene's appearance, sensor model and camera pose as `dataset --realism` does (the camera view then has real sensors' noise, holes and tilts)", flag = true },
    { "no-bound", help = "skip the exhaustive search on the true masks ('bound')", flag = true },
    { "out", arg = "FILE", help = "write the report as JSON" },
    { "min-success", arg = "F", help = "exit with status 1 when the overall success (every view) is below F", type = "number", min = 0, max = 1 },
    { "min-over-chance", arg = "X", help = "exit with status 1 when success is below X times chance", type = "number", min = 0 },
  }),
}, arg)

local views = cli.list(opt.views)
local want_camera = false
for _, v in ipairs(views) do
  if v ~= "canonical" and v ~= "camera" then cli.fail("evaluate", "--views: unknown view '" .. v .. "' (canonical, camera)") end
  want_camera = want_camera or v == "camera"
end
if #views == 0 then cli.fail("evaluate", "--views: no view given") end

local predictor = predictors.load(opt)
local res_mm = predictor:mm_per_px()
local bound = (not opt.no_bound) and xg.predictor.load({ method = "truth", res_mm = res_mm }) or nil

local grippers = {}
for _, name in ipairs(cli.list(opt.grippers)) do
  local g = xg.gripper.load(name)
  local atlas = g:atlas({ res_mm = res_mm })
  grippers[#grippers + 1] = { name = g:name(), fingers = g:fingers(), atlas = atlas, rule = xg.label.rule(atlas),
    bound = 0 }
end
local stats = {}
for _, v in ipairs(views) do
  stats[v] = {}
  for _, g in ipairs(grippers) do stats[v][g.name] = { ok = 0, point_ok = 0, chance = 0, n = 0, none = 0, ms = {} } end
end

local options = predictors.options(opt, { top_k = 1 })
local bar = progress.new(opt.scenes * #grippers * #views, "evaluate", "grasps")
for k = 0, opt.scenes - 1 do
  local canonical, camera = xg.scene.synthetic({ seed = opt.seed + k, split = opt.split,
    max_objects = opt.max_objects, res_mm = res_mm, camera = want_camera, reprojected = want_camera,
    realism = opt.realism or nil })
  local scenes = { canonical = canonical, camera = camera }
  local bound_analysis = bound and bound:analyse(canonical)
  for _, g in ipairs(grippers) do
    if bound then
      -- Every 2nd pixel first; only where that finds nothing, every pixel (the same answer, faster).
      local b = bound:predict(canonical, g.atlas, { top_k = 1, analysis = bound_analysis, grow_px = 0, shrink_px = 0,
        stride_px = 2, max_points = 0 })
      if not b.feasible then
        b = bound:predict(canonical, g.atlas, { top_k = 1, analysis = bound_analysis, grow_px = 0, shrink_px = 0,
          stride_px = 1, max_points = 0 })
      end
      if b.feasible then g.bound = g.bound + 1 end
    end
  end
  for _, view in ipairs(views) do
    local scene = scenes[view]
    local analysis = predictor:analyse(scene)
    for _, g in ipairs(grippers) do
      local s = stats[view][g.name]
      options.analysis = analysis
      local grasp = predictor:predict(scene, g.atlas, options)
      s.n = s.n + 1
      s.ms[#s.ms + 1] = grasp.timing_ms.total
      if grasp.feasible then
        local c = g.rule:check(canonical, grasp.point_px[1], grasp.point_px[2], grasp.angle_index,
          grasp.width_index)
        if c.passes then s.ok = s.ok + 1 end
        if c.feasible_actions > 0 then s.point_ok = s.point_ok + 1 end
        s.chance = s.chance + c.feasible_actions / 864
      else
        s.none = s.none + 1
      end
      bar:step()
    end
  end
end
bar:finish()

local report = { settings = predictors.settings(opt), split = opt.split, scenes = opt.scenes, seed = opt.seed,
  realism = opt.realism or nil,
  max_objects = opt.max_objects, views = {} }
local worst = 1
for _, view in ipairs(views) do
  print(("view %s (%s)"):format(view, report.settings.method))
  print(("%-14s %7s %9s %9s %9s %9s %6s %10s"):format("gripper", "fingers", "success", "point ok", "chance",
    "bound", "none", "median ms"))
  local r = { grippers = {} }
  local ok, n, chance, sum_sr = 0, 0, 0, 0
  for _, g in ipairs(grippers) do
    local s = stats[view][g.name]
    local row = { fingers = g.fingers, n = s.n, sr = s.ok / s.n, point_ok = s.point_ok / s.n, chance = s.chance / s.n,
      none = s.none, bound = bound and g.bound / opt.scenes or nil, ms_median = cli.median(s.ms) }
    r.grippers[g.name] = row
    ok, n, chance, sum_sr = ok + s.ok, n + s.n, chance + s.chance, sum_sr + row.sr
    print(("%-14s %7d %8.1f%% %8.1f%% %8.1f%% %9s %6d %10.1f"):format(g.name, g.fingers, 100 * row.sr,
      100 * row.point_ok, 100 * row.chance, row.bound and ("%.1f%%"):format(100 * row.bound) or "-", s.none,
      row.ms_median))
  end
  r.overall = sum_sr / #grippers  -- the average over grippers
  r.success = ok / n
  r.chance = chance / n
  r.grasps, r.successes = n, ok
  report.views[view] = r
  print(("%-14s %7s %8.1f%% %9s %8.1f%%   (%d of %d grasps)"):format("overall", "", 100 * r.overall, "",
    100 * r.chance, ok, n))
  worst = math.min(worst, r.overall)
  if opt.min_over_chance and r.success < opt.min_over_chance * r.chance then
    io.stderr:write(("xgrasp evaluate: %s view: success %.1f%% is below %.1f x chance (%.1f%%)\n"):format(
      view, 100 * r.success, opt.min_over_chance, 100 * r.chance))
    report.failed = true
  end
end
-- Kept at the top level too, for scripts written against the one-view report.
report.success = report.views[views[1]].success
report.chance = report.views[views[1]].chance
if opt.out then
  xg.json.write(opt.out, report)
  print("report    " .. opt.out)
end
if opt.min_success and worst < opt.min_success then
  io.stderr:write(("xgrasp evaluate: success %.1f%% is below the required %.1f%%\n"):format(
    100 * worst, 100 * opt.min_success))
  xg.exit(1)
end
if report.failed then xg.exit(1) end
