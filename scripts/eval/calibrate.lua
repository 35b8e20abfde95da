-- xgrasp eval --calibrate: fits the default predictor's score to its observed success
-- (isotonic, on validation seeds) and stores the map with the model as calibration.json.
local cli = require("cli")
local cal = require("calibration")
local choose = require("choose")
local progress = require("progress")

local NOVEL = choose.novel

-- The isotonic map of `list` ({score, success}), its reliability before (of `raw`, default
-- `list`: scores outside [0, 1] are given as ranks) and after, and how many succeeded.
local function fit_map(list, raw)
  local fit = cal.fit_isotonic(list)
  local before = cal.reliability(raw or list, 10)
  local calibrated = {}
  for k, p in ipairs(list) do calibrated[k] = { score = cal.apply(fit, p.score), success = p.success } end
  local after = cal.reliability(calibrated, 10)
  fit.ece_fit_raw, fit.ece_fit_calibrated = before.ece, after.ece
  local successes = 0
  for _, p in ipairs(list) do
    if p.success then successes = successes + 1 end
  end
  return fit, before, after, successes
end

-- --geometry: the search on its height segmentation (the fallback a disagreeing scene network
-- falls back to, forced here with min_agreement 1) on the camera views of realism scenes (real
-- sensors' noise, holes, tilts and appearances), judged by the rule on the true masks: the
-- isotonic map of the search's own score (before the agreement multiplies it) to that success,
-- merged into the calibration file as its "geometry" entry.
local function calibrate_geometry(opt, command, predictor, fleet, out)
  -- The rest of the file is kept (the geometry map joins the learned path's): it must be there.
  if not xg.fs.exists(out) then
    cli.fail(command, ("--geometry: '%s' does not exist (run eval --calibrate first)"):format(out))
  end
  local whole = cal.load_file(out)
  local list, none = {}, 0
  local options = require("predictors").options({}, { top_k = 1, min_agreement = 1 })
  local bar = progress.new(opt.scenes * #fleet, "calibrate geometry", "grasps")
  for k = 0, opt.scenes - 1 do
    local _, camera = xg.scene.synthetic({ split = "test", seed = opt.seed + k, res_mm = predictor:mm_per_px(),
      camera = true, reprojected = true, realism = true, max_objects = opt.max_objects,
      multi_fraction = opt.max_objects > 3 and 0.8 or nil })
    options.analysis = predictor:analyse(camera)
    for _, g in ipairs(fleet) do
      local grasp = predictor:predict(camera, g.atlas, options)
      if grasp.feasible then
        local ok = g.rule:check(camera, grasp.point_px[1], grasp.point_px[2], grasp.angle_index, grasp.width_index).passes
        local score = grasp.agreement and grasp.agreement > 0 and grasp.score / grasp.agreement or grasp.score
        list[#list + 1] = { score = score, success = ok == true }
      else
        none = none + 1
      end
      bar:step()
    end
  end
  bar:finish()
  if #list == 0 then cli.fail(command, "--geometry: no feasible grasp on any scene") end
  local fit, raw, after, successes = fit_map(list)
  fit.fitted_on = { scenes = opt.scenes, seed = opt.seed, views = { "camera" }, realism = true,
    max_objects = opt.max_objects,
    grippers = cli.list(opt.grippers), grasps = #list, none = none, split = "test",
    command = ("xgrasp eval --calibrate --geometry --scenes %d --seed %d --max-objects %d"):format(opt.scenes,
      opt.seed, opt.max_objects) }
  whole.geometry = fit
  xg.json.write(out, whole)
  local png = out:gsub("%.json$", "") .. "-geometry-fit.png"
  cal.diagram({ { name = "score", bins = raw.bins }, { name = "calibrated", bins = after.bins } },
    "search on the height segmentation, realism camera views"):save(png)
  print(("fit       %d grasps (%d scenes x %d grippers, %d without a feasible grasp), success %.1f %%"):format(
    #list, opt.scenes, #fleet, none, 100 * successes / #list))
  print(("ECE       %.3f as scored, %.3f calibrated (on the fit scenes)"):format(raw.ece, after.ece))
  print(("map       %d steps from %.2f to %.2f"):format(#fit.x, fit.y[1], fit.y[#fit.y]))
  print("wrote     " .. out .. " (its geometry entry), " .. png)
end

return function(argv)
  local command = "eval --calibrate"
  local opt = cli.parse({
    command = command,
    usage = "[--method search] [--model DIR] [--scenes 300] [--seed 9150] [--grippers LIST] [--views canonical,camera]\n" ..
      "        [--physics-scenes 100] [--out FILE]",
    summary = "Runs the default predictor (search) on validation scenes (test objects, seeds S..S+N-1;\n" ..
      "no reported table uses them) for every gripper and view, judges every grasp by the decision\n" ..
      "rule on the true masks, and fits the isotonic map from the predictor's score to the observed\n" ..
      "success. On the first --physics-scenes scenes every gripper's feasible canonical grasp is also\n" ..
      "tried in MuJoCo: its lift rate per gripper, which choose multiplies in to rank by the chance of a\n" ..
      "physical lift. Writes calibration.json in the model folder (or --out), which predict, choose and\n" ..
      "the tables then use, and <name>-fit.png beside it.",
    options = {
      { "method", arg = "NAME", help = "whose score: search (default) or any other method of eval --table 1 ("
        .. table.concat(require("methods").names, ", ") .. "); theirs go beside their model (calibration-<method>.json) or to assets/calibration/", default = "search" },
      { "model", arg = "DIR", help = "scene network folder (default: the shipped one)" },
      { "scenes", arg = "N", help = "validation scenes", default = 300, type = "integer", min = 10, max = 100000 },
      { "seed", arg = "S", help = "first scene seed", default = 9150, type = "integer", min = 0 },
      { "grippers", arg = "LIST", help = "grippers", default = NOVEL },
      { "views", arg = "LIST", help = "canonical and/or camera", default = "canonical,camera" },
      { "physics-scenes", arg = "N", help = "the first N scenes' canonical grasps also in MuJoCo: each gripper's lift rate (0: none)", default = 100, type = "integer", min = 0, max = 100000 },
      { "out", arg = "FILE", help = "where to write the calibration (default: MODEL/calibration.json)" },
      { "max-objects", arg = "N", help = "--geometry: objects per scene at most (more than one in 80 % of the scenes when N > 3, as in a bin; the dataset's 3 otherwise, 40 %)", default = 3, type = "integer", min = 1, max = 20 },
      { "geometry", help = "fit the search on its height segmentation instead (what it falls back to where the scene network disagrees with the measured heights, as on real frames), on the camera views of realism scenes, and add it to the calibration file as its geometry entry", flag = true },
    },
  }, argv)
  local methods = require("methods")
  local dir = require("predictors").model_dir("search", opt.model)
  local predictor = xg.predictor.load({ method = "search", model = dir })
  local fleet = choose.fleet(cli.list(opt.grippers), predictor:mm_per_px())
  local method, ctx
  if opt.method ~= "search" then
    method = methods.parse(opt.method, command)[1]
    ctx = methods.context({ methods = { method }, search = predictor, threads = 1 })
  end
  local out = opt.out or (method and cal.path_for(method.name, ctx) or (dir .. "/calibration.json"))
  if opt.geometry then
    if opt.method ~= "search" then cli.fail(command, "--geometry: only for --method search") end
    return calibrate_geometry(opt, command, predictor, fleet, out)
  end
  local views = cli.list(opt.views)
  local list = {}
  local lifts = {}
  for _, g in ipairs(fleet) do lifts[g.name] = { trials = 0, lifted = 0 } end
  local n_phys = math.min(opt.physics_scenes, opt.scenes)
  local bar = progress.new(opt.scenes * #views, "calibrate", "views")
  for k = 0, opt.scenes - 1 do
    local canonical, camera = xg.scene.synthetic({ split = "test", seed = opt.seed + k, res_mm = predictor:mm_per_px(),
      camera = true, reprojected = true })
    local by_view = { canonical = canonical, camera = camera }
    for _, view in ipairs(views) do
      local scene = by_view[view]
      if not scene then cli.fail(command, "--views: unknown view '" .. view .. "' (canonical, camera)") end
      if method then
        -- Another method's own score; a "none" answer has no score (its confidence is 0).
        for _, g in ipairs(fleet) do
          local grasp = method.predict(ctx, scene, g)
          if not grasp.none then
            if type(grasp.score) ~= "number" then cli.fail(command, opt.method .. " gives its grasps no score") end
            local ok = g.rule:check(scene, grasp.point_px[1], grasp.point_px[2], grasp.angle_index, grasp.width_index).passes
            list[#list + 1] = { score = grasp.score, success = ok == true }
          end
        end
      end
      local c = (not method) and choose.choose(scene, fleet, { predictor = predictor }) or { ranking = {} }
      for _, r in ipairs(c.ranking) do
        local g = r.grasp
        local ok = g.feasible and r.entry.rule:check(scene, g.point_px[1], g.point_px[2], g.angle_index, g.width_index).passes
        list[#list + 1] = { score = r.score, success = ok == true }
      end
      if not method and view == "canonical" and k < n_phys then
        -- The same grasps in MuJoCo (the scene is synthetic: its world is rebuilt from it).
        for name, ok in pairs(choose.lift_trials(xg.sim.world(scene), c.ranking, 1)) do
          local l = lifts[name]
          l.trials = l.trials + 1
          if ok then l.lifted = l.lifted + 1 end
        end
      end
      bar:step()
    end
  end
  bar:finish()
  local fit, raw, after, successes = fit_map(list, cal.in_unit_range(list) and list or cal.normalise(list))
  fit.fitted_on = { scenes = opt.scenes, seed = opt.seed, views = views, grippers = cli.list(opt.grippers),
    grasps = #list, split = "test", method = opt.method,
    command = ("xgrasp eval --calibrate --method %s --scenes %d --seed %d --views %s"):format(opt.method, opt.scenes,
      opt.seed, table.concat(views, ",")) }
  if n_phys > 0 and not method then
    -- Lift rate per gripper of its feasible grasps, with one success and one failure added
    -- (Laplace) so that a few trials do not give 0 or 1.
    fit.physics = { scenes = n_phys, grippers = {} }
    local all_t, all_l = 0, 0
    for name, l in pairs(lifts) do
      fit.physics.grippers[name] = { trials = l.trials, lifted = l.lifted, rate = (l.lifted + 1) / (l.trials + 2) }
      all_t, all_l = all_t + l.trials, all_l + l.lifted
    end
    fit.physics.rate = (all_l + 1) / (all_t + 2)
  end
  local folder = out:match("^(.*)/[^/]*$")
  if folder and folder ~= "" then xg.fs.mkdir(folder) end
  -- The height segmentation's map (eval --calibrate --geometry) is fitted on its own scenes and
  -- does not depend on this one: a file that has it keeps it.
  local kept_geometry = false
  if not method and xg.fs.exists(out) then
    local ok, old = pcall(cal.load_file, out)
    if ok and type(old) == "table" and old.geometry then fit.geometry, kept_geometry = old.geometry, true end
  end
  xg.json.write(out, fit)
  local png = out:gsub("%.json$", "") .. "-fit.png"
  cal.diagram({ { name = "score", bins = raw.bins }, { name = "calibrated", bins = after.bins } },
    opt.method .. " score on the fit scenes"):save(png)
  print(("fit       %d grasps (%d scenes x %d views x %d grippers), success %.1f %%"):format(#list, opt.scenes,
    #views, #fleet, 100 * successes / #list))
  print(("ECE       %.3f as scored, %.3f calibrated (on the fit scenes: held-out figures come from eval --table 1)"):format(raw.ece, after.ece))
  print(("map       %d steps from %.2f to %.2f"):format(#fit.x, fit.y[1], fit.y[#fit.y]))
  if kept_geometry then print(("kept      the geometry entry of %s (eval --calibrate --geometry refits it)"):format(out)) end
  if fit.physics then
    local names = {}
    for name in pairs(fit.physics.grippers) do names[#names + 1] = name end
    table.sort(names)
    for _, name in ipairs(names) do
      local l = fit.physics.grippers[name]
      print(("lift      %-12s %d of %d feasible grasps lifted in MuJoCo (rate %.3f)"):format(name, l.lifted, l.trials, l.rate))
    end
  end
  print("wrote     " .. out .. ", " .. png)
end
