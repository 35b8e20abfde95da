-- xgrasp eval --calibrate: fits the default predictor's score to its observed success
-- (isotonic, on validation seeds) and stores the map with the model as calibration.json.
local cli = require("cli")
local cal = require("calibration")
local choose = require("choose")
local progress = require("progress")

local NOVEL = choose.novel

return function(argv)
  local command = "eval --calibrate"
  local opt = cli.parse({
    command = command,
    usage = "[--model DIR] [--scenes 300] [--seed 9150] [--grippers LIST] [--views canonical,camera] [--out FILE]",
    summary = "Runs the default predictor (search) on validation scenes (test objects, seeds S..S+N-1;\n" ..
      "no reported table uses them) for every gripper and view, judges every grasp by the decision\n" ..
      "rule on the true masks, and fits the isotonic map from the predictor's score to the observed\n" ..
      "success. Writes it as calibration.json in the model folder (or --out), which predict, choose\n" ..
      "and the tables then use for the calibrated score, and reliability-fit.png beside it.",
    options = {
      { "model", arg = "DIR", help = "scene network folder (default: the shipped one)" },
      { "scenes", arg = "N", help = "validation scenes", default = 300, type = "integer", min = 10, max = 100000 },
      { "seed", arg = "S", help = "first scene seed", default = 9150, type = "integer", min = 0 },
      { "grippers", arg = "LIST", help = "grippers", default = NOVEL },
      { "views", arg = "LIST", help = "canonical and/or camera", default = "canonical,camera" },
      { "out", arg = "FILE", help = "where to write the calibration (default: MODEL/calibration.json)" },
    },
  }, argv)
  local dir = require("predictors").model_dir("search", opt.model)
  local out = opt.out or (dir .. "/calibration.json")
  local predictor = xg.predictor.load({ method = "search", model = dir })
  local fleet = choose.fleet(cli.list(opt.grippers), predictor:mm_per_px())
  local views = cli.list(opt.views)
  local list = {}
  local bar = progress.new(opt.scenes * #views, "calibrate", "views")
  for k = 0, opt.scenes - 1 do
    local canonical, camera = xg.scene.synthetic({ split = "test", seed = opt.seed + k, res_mm = predictor:mm_per_px(),
      camera = true, reprojected = true })
    local by_view = { canonical = canonical, camera = camera }
    for _, view in ipairs(views) do
      local scene = by_view[view]
      if not scene then cli.fail(command, "--views: unknown view '" .. view .. "' (canonical, camera)") end
      local c = choose.choose(scene, fleet, { predictor = predictor })
      for _, r in ipairs(c.ranking) do
        local g = r.grasp
        local ok = g.feasible and r.entry.rule:check(scene, g.point_px[1], g.point_px[2], g.angle_index, g.width_index)
        list[#list + 1] = { score = r.score, success = ok == true }
      end
      bar:step()
    end
  end
  bar:finish()
  local fit = cal.fit_isotonic(list)
  local raw = cal.reliability(list, 10)
  local calibrated = {}
  for k, p in ipairs(list) do calibrated[k] = { score = cal.apply(fit, p.score), success = p.success } end
  local after = cal.reliability(calibrated, 10)
  fit.fitted_on = { scenes = opt.scenes, seed = opt.seed, views = views, grippers = cli.list(opt.grippers),
    grasps = #list, split = "test", command = "xgrasp eval --calibrate --scenes " .. opt.scenes .. " --seed " .. opt.seed }
  fit.ece_fit_raw, fit.ece_fit_calibrated = raw.ece, after.ece
  xg.json.write(out, fit)
  local png = out:gsub("[^/]*$", "") .. "reliability-fit.png"
  if png == "" then png = "reliability-fit.png" end
  cal.diagram({ { name = "score", bins = raw.bins }, { name = "calibrated", bins = after.bins } },
    "search score on the fit scenes"):save(png)
  local successes = 0
  for _, p in ipairs(list) do
    if p.success then successes = successes + 1 end
  end
  print(("fit       %d grasps (%d scenes x %d views x %d grippers), success %.1f %%"):format(#list, opt.scenes,
    #views, #fleet, 100 * successes / #list))
  print(("ECE       %.3f as scored, %.3f calibrated (on the fit scenes: held-out figures come from eval --table 1)"):format(raw.ece, after.ece))
  print(("map       %d steps from %.2f to %.2f"):format(#fit.x, fit.y[1], fit.y[#fit.y]))
  print("wrote     " .. out .. ", " .. png)
end
