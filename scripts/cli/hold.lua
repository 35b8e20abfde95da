-- Fit and check the lift confidence: a logistic head over the hold score's exact features,
-- trained on MuJoCo outcomes (`xgrasp dataset --physics`).
local cli = require("cli")
local cal = require("calibration")
local head = require("hold_head")
local progress = require("progress")

local action = arg[1]
local rest = {}
for k = 2, #arg do rest[#rest + 1] = arg[k] end
local usage = "usage: xgrasp hold fit --data DIR[,DIR...] [--validate DIR[,DIR...]] [--calibrate results.json,...] [--out FILE] [--ridge L]\n" ..
  "       xgrasp hold check (--data DIR[,DIR...] | --trials results.json) [--model FILE] [--out PNG]"
if action == nil or action == "--help" or action == "-h" then
  local write = action == nil and function(t) io.stderr:write(t .. "\n") end or print
  write(usage .. "\n\n" ..
    "The lift confidence of the search's grasps: the chance that MuJoCo lifts and holds what the\n" ..
    "rule accepts, from the hold score's exact features (friction cone, force closure, pad length,\n" ..
    "pressed depth, the weight's torque, fingers reaching and nested; core/search/hold.h).\n" ..
    "fit learns a logistic head on the physics labels of datasets made with `xgrasp dataset\n" ..
    "--physics` (training grippers and objects), reports its expected calibration error (ECE) on\n" ..
    "--validate (other seeds, objects and grippers) with a reliability diagram beside --out, and\n" ..
    "writes the head (default: assets/models/scene/hold.json, which predict reads to report\n" ..
    "lift_confidence). --calibrate maps its output onto the outcomes of the search's own grasps\n" ..
    "(eval --table 2 runs on validation seeds). check reports a head's ECE, AUC and Brier score on\n" ..
    "physics labels or on an eval --table 2 run's search grasps (--trials).\n\n" ..
    "Run `xgrasp hold fit --help` or `xgrasp hold check --help` for the options.")
  xg.exit(action == nil and 2 or 0)
end
if action ~= "fit" and action ~= "check" then
  cli.fail("hold", ("unknown action '%s' (fit or check)\n%s"):format(tostring(action), usage))
end

local opt = cli.parse({
  command = "hold " .. action,
  usage = action == "fit" and "--data DIR[,DIR...] [--validate DIR[,DIR...]] [--calibrate results.json,...] [--out FILE] [--ridge L]"
    or "(--data DIR[,DIR...] | --trials results.json) [--model FILE] [--out PNG]",
  summary = action == "fit" and "Fits the lift confidence on physics labels (xgrasp dataset --physics) and checks it on --validate."
    or "Reports a lift-confidence head's ECE and reliability on physics labels.",
  options = {
    { "data", arg = "DIR[,DIR...]", help = "datasets with physics labels (DIR/physics/)" },
    { "trials", arg = "FILE", help = "check: instead of --data, the search's grasps of an `eval --table 2` run (its results.json, which keeps each grasp's hold features): the head on the grasps the search picks" },
    { "validate", arg = "DIR[,DIR...]", help = "fit: held-out datasets with physics labels, for the ECE" },
    { "calibrate", arg = "FILE[,FILE...]", help = "fit: the search's grasps of `eval --table 2` runs on validation seeds (their results.json): an isotonic map from the head's output to their outcomes, so the confidence is calibrated on the grasps the search picks" },
    { "model", arg = "FILE", help = "check: the head", default = "assets/models/scene/hold.json" },
    { "out", arg = "FILE", help = "fit: where to write the head (default: assets/models/scene/hold.json); check: the reliability diagram PNG" },
    { "ridge", arg = "L", help = "fit: L2 penalty on the weights (not the bias)", default = 1.0, type = "number", min = 0, max = 1e6 },
  },
}, rest)

-- Every physics trial of the datasets as {x, y, gripper}: the scene rebuilt from its folder, the
-- features computed on its true masks (the labels' own), the outcome MuJoCo's.
local function samples_of(dirs, what)
  local out, files = {}, {}
  for _, dir in ipairs(dirs) do
    if not xg.fs.exists(dir .. "/physics") then
      cli.fail("hold " .. action, ("%s: '%s' has no physics labels (run xgrasp dataset --physics)"):format(what, dir))
    end
    for _, name in ipairs(xg.fs.list(dir .. "/physics")) do
      if name:match("%.json$") then files[#files + 1] = { dir = dir, name = name } end
    end
  end
  table.sort(files, function(a, b) return a.dir .. "/" .. a.name < b.dir .. "/" .. b.name end)
  local grippers = {}
  local bar = progress.new(#files, what, "files")
  for _, f in ipairs(files) do
    local path = f.dir .. "/physics/" .. f.name
    local ok, doc = pcall(xg.json.read, path)
    if not ok or type(doc) ~= "table" or doc.format ~= "xgrasp-physics-labels" then
      cli.fail("hold " .. action, ("%s: '%s' is not a physics label file"):format(what, path))
    end
    if doc.trials and #doc.trials > 0 then
      local g = grippers[doc.gripper]
      if not g then
        local ok_g, gripper = pcall(xg.gripper.load, doc.gripper)
        if not ok_g then cli.fail("hold " .. action, ("%s: '%s': gripper: %s"):format(what, path, tostring(gripper))) end
        g = { gripper = gripper, fingers = gripper:fingers() }
        grippers[doc.gripper] = g
      end
      local ok_scene, scene = pcall(xg.scene.load, ("%s/scenes/scene-%06d"):format(f.dir, tonumber(doc.scene) or -1))
      if not ok_scene then cli.fail("hold " .. action, ("%s: '%s': its scene: %s"):format(what, path, tostring(scene))) end
      local actions = {}
      for k, t in ipairs(doc.trials) do actions[k] = { t.u, t.v, t.angle_index, t.width_index } end
      local ok_feats, feats = pcall(xg.predictor.hold_features, scene, g.gripper, actions)
      if not ok_feats then cli.fail("hold " .. action, ("%s: '%s': %s"):format(what, path, tostring(feats))) end
      for k, t in ipairs(doc.trials) do
        if not t.error then
          out[#out + 1] = { x = head.features(feats[k], g.fingers, t.width_index), y = t.success and 1 or 0,
            gripper = doc.gripper }
        end
      end
    end
    bar:step()
  end
  bar:finish()
  if #out == 0 then cli.fail("hold " .. action, ("%s: no physics trial in %s"):format(what, table.concat(dirs, ", "))) end
  return out
end

local function report(model, samples, title, png)
  local list, held, conf = {}, 0, 0
  local per = {}
  for k, s in ipairs(samples) do
    local p = head.probability(model, s.x)
    list[k] = { score = p, success = s.y == 1 }
    held, conf = held + s.y, conf + p
    local g = per[s.gripper] or { n = 0, held = 0, conf = 0 }
    per[s.gripper] = g
    g.n, g.held, g.conf = g.n + 1, g.held + s.y, g.conf + p
  end
  local r = cal.reliability(list, 10)
  -- How well it tells held from dropped, not only how calibrated (a constant at the held rate is
  -- calibrated too): the AUC (the chance a held trial scores above a dropped one, ties half) and
  -- the Brier score against that constant's.
  local order = {}
  for k = 1, #list do order[k] = k end
  table.sort(order, function(a, b) return list[a].score < list[b].score end)
  local rank_sum, pos, k = 0, 0, 1
  while k <= #order do
    local e = k
    while e < #order and list[order[e + 1]].score == list[order[k]].score do e = e + 1 end
    for t = k, e do
      if list[order[t]].success then rank_sum, pos = rank_sum + (k + e) / 2, pos + 1 end
    end
    k = e + 1
  end
  local neg = #list - pos
  local auc = (pos > 0 and neg > 0) and (rank_sum - pos * (pos + 1) / 2) / (pos * neg) or 0 / 0
  local rate, brier, brier0 = held / #samples, 0, 0
  for _, p in ipairs(list) do
    local y = p.success and 1 or 0
    brier, brier0 = brier + (p.score - y) ^ 2, brier0 + (rate - y) ^ 2
  end
  brier, brier0 = brier / #list, brier0 / #list
  print(("%-9s %d trials, %.1f%% held, mean confidence %.3f, ECE %.3f, AUC %.3f, Brier %.3f (the held rate alone: %.3f)"):format(
    title, #samples, 100 * held / #samples, conf / #samples, r.ece, auc, brier, brier0))
  local names = {}
  for name in pairs(per) do names[#names + 1] = name end
  table.sort(names)
  for _, name in ipairs(names) do
    local g = per[name]
    print(("          %-12s %5d trials, %.1f%% held, mean confidence %.3f"):format(name, g.n, 100 * g.held / g.n, g.conf / g.n))
  end
  if png then
    cal.diagram({ { name = "lift confidence", bins = r.bins } }, title .. ": lift confidence against MuJoCo"):save(png)
    print("wrote     " .. png)
  end
  return { trials = #samples, held_rate = held / #samples, mean_confidence = conf / #samples, ece = r.ece,
    auc = auc, brier = brier, brier_constant = brier0, bins = r.bins }
end

-- The search's trials of an eval --table 2 run, as samples (grasps with hold features; "no
-- feasible grasp" and trials that could not run are left out: they have no lift to predict).
local function samples_of_trials(path)
  local ok, run = pcall(xg.json.read, path)
  if not ok or type(run) ~= "table" or run.format ~= "xgrasp-eval-table2" then
    cli.fail("hold " .. action, ("'%s' is not the results.json of xgrasp eval --table 2"):format(path))
  end
  local out, fingers = {}, {}
  for _, t in ipairs(run.trials or {}) do
    local gr = t.grasp
    if t.method == "search" and t.kind ~= "clutter" and not t.none and not t.error and gr and gr.hold_features then
      fingers[t.gripper] = fingers[t.gripper] or xg.gripper.load(t.gripper):fingers()
      out[#out + 1] = { x = head.grasp_features(gr, fingers[t.gripper]), y = t.success and 1 or 0,
        gripper = t.gripper }
    end
  end
  if #out == 0 then cli.fail("hold " .. action, ("'%s' has no search grasp with hold features"):format(path)) end
  return out
end

if action == "fit" and not opt.data then cli.fail("hold fit", "--data is required") end
if action == "check" and not opt.data == not opt.trials then
  cli.fail("hold check", "give --data DIR[,DIR...] or --trials results.json")
end

-- What a written head records of its inputs: their names, not where they lay on this machine.
local function names_of(list)
  local out = {}
  for k, path in ipairs(cli.list(list)) do
    -- A folder by its name; a file by its folder and name (RUN/results.json).
    out[k] = path:match("%.json$") and (path:match("([^/]+/[^/]+)$") or path) or (path:match("([^/]+)/*$") or path)
  end
  return out
end

if action == "fit" then
  local data = cli.list(opt.data)
  local train = samples_of(data, "fit")
  local weights = head.fit(train, opt.ridge)
  local out = opt.out or "assets/models/scene/hold.json"
  local stem = out:gsub("%.json$", "")
  local doc = { format = head.FORMAT, version = head.VERSION, features = head.FEATURES, weights = weights,
    ridge = opt.ridge, fitted_on = { data = names_of(opt.data), fit = nil } }
  doc.fitted_on.fit = report(doc, train, "fit", nil)
  doc.fitted_on.fit.bins = nil
  if opt.validate then
    local held_out = samples_of(cli.list(opt.validate), "validate")
    doc.validation = report(doc, held_out, "validate", stem .. "-reliability.png")
    doc.validation.data = names_of(opt.validate)
  end
  if opt.calibrate then
    -- The search's picks are not the labels' points: an isotonic map from the head's output to
    -- their outcomes (the head's ranking kept, its probabilities those of the search's grasps).
    local picks = {}
    for _, file in ipairs(cli.list(opt.calibrate)) do
      for _, p in ipairs(samples_of_trials(file)) do picks[#picks + 1] = p end
    end
    report(doc, picks, "picks raw", nil)
    local pairs_ = {}
    for k, p in ipairs(picks) do pairs_[k] = { score = head.predict(weights, p.x), success = p.y == 1 } end
    doc.calibration = cal.fit_isotonic(pairs_)
    doc.calibration.fitted_on = names_of(opt.calibrate)
    doc.calibration.trials = #picks
    report(doc, picks, "picks", stem .. "-picks-fit.png")
  end
  local function joined(list) return table.concat(names_of(list), ",") end
  doc.command = "xgrasp hold fit --data " .. joined(opt.data) .. (opt.validate and (" --validate " .. joined(opt.validate)) or "") ..
    (opt.calibrate and (" --calibrate " .. joined(opt.calibrate)) or "") .. (opt.ridge ~= 1.0 and (" --ridge " .. opt.ridge) or "")
  xg.json.write(out, doc)
  print("wrote     " .. out)
else
  local ok, model = pcall(head.load, opt.model)
  if not ok then cli.fail("hold check", tostring(model)) end
  if not model then cli.fail("hold check", ("no head at '%s' (run xgrasp hold fit)"):format(opt.model)) end
  report(model, opt.trials and samples_of_trials(opt.trials) or samples_of(cli.list(opt.data), "check"), "check",
    opt.out)
end
