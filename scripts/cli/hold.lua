-- Fit and check the lift confidence: a logistic head over the hold score's exact features,
-- trained on MuJoCo outcomes (`xgrasp dataset --physics`).
local cli = require("cli")
local cal = require("calibration")
local head = require("hold_head")
local progress = require("progress")

local action = arg[1]
local rest = {}
for k = 2, #arg do rest[#rest + 1] = arg[k] end
local usage = "usage: xgrasp hold fit --data DIR[,DIR...] [--validate DIR[,DIR...]] [--out FILE] [--ridge L]\n" ..
  "       xgrasp hold check --data DIR[,DIR...] [--model FILE] [--out PNG]"
if action == nil or action == "--help" or action == "-h" then
  print(usage .. "\n\n" ..
    "The lift confidence of the search's grasps: the chance that MuJoCo lifts and holds what the\n" ..
    "rule accepts, from the hold score's exact features (friction cone, force closure, pad length,\n" ..
    "pressed depth, the weight's torque, fingers reaching and nested; core/search/hold.h).\n" ..
    "fit learns a logistic head on the physics labels of datasets made with `xgrasp dataset\n" ..
    "--physics` (training grippers and objects), reports its expected calibration error (ECE) on\n" ..
    "--validate (other seeds, objects and grippers) with a reliability diagram beside --out, and\n" ..
    "writes the head (default: assets/models/scene/hold.json, which predict reads to report\n" ..
    "lift_confidence). check reports a head's ECE on any physics labels.\n\n" ..
    "Run `xgrasp hold fit --help` or `xgrasp hold check --help` for the options.")
  xg.exit(action == nil and 2 or 0)
end
if action ~= "fit" and action ~= "check" then
  cli.fail("hold", ("unknown action '%s' (fit or check)\n%s"):format(tostring(action), usage))
end

local opt = cli.parse({
  command = "hold " .. action,
  usage = action == "fit" and "--data DIR[,DIR...] [--validate DIR[,DIR...]] [--out FILE] [--ridge L]"
    or "--data DIR[,DIR...] [--model FILE] [--out PNG]",
  summary = action == "fit" and "Fits the lift confidence on physics labels (xgrasp dataset --physics) and checks it on --validate."
    or "Reports a lift-confidence head's ECE and reliability on physics labels.",
  options = {
    { "data", arg = "DIR[,DIR...]", help = "datasets with physics labels (DIR/physics/)", required = true },
    { "validate", arg = "DIR[,DIR...]", help = "fit: held-out datasets with physics labels, for the ECE" },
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
        local gripper = xg.gripper.load(doc.gripper)
        g = { gripper = gripper, fingers = gripper:fingers() }
        grippers[doc.gripper] = g
      end
      local scene = xg.scene.load(("%s/scenes/scene-%06d"):format(f.dir, doc.scene))
      local actions = {}
      for k, t in ipairs(doc.trials) do actions[k] = { t.u, t.v, t.angle_index, t.width_index } end
      local feats = xg.predictor.hold_features(scene, g.gripper, actions)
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

local function report(weights, samples, title, png)
  local list, held, conf = {}, 0, 0
  local per = {}
  for k, s in ipairs(samples) do
    local p = head.predict(weights, s.x)
    list[k] = { score = p, success = s.y == 1 }
    held, conf = held + s.y, conf + p
    local g = per[s.gripper] or { n = 0, held = 0, conf = 0 }
    per[s.gripper] = g
    g.n, g.held, g.conf = g.n + 1, g.held + s.y, g.conf + p
  end
  local r = cal.reliability(list, 10)
  print(("%-9s %d trials, %.1f%% held, mean confidence %.3f, ECE %.3f"):format(title, #samples,
    100 * held / #samples, conf / #samples, r.ece))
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
    bins = r.bins }
end

if action == "fit" then
  local data = cli.list(opt.data)
  local train = samples_of(data, "fit")
  local weights = head.fit(train, opt.ridge)
  local out = opt.out or "assets/models/scene/hold.json"
  local stem = out:gsub("%.json$", "")
  local doc = { format = head.FORMAT, version = head.VERSION, features = head.FEATURES, weights = weights,
    ridge = opt.ridge, fitted_on = { data = data, fit = nil } }
  doc.fitted_on.fit = report(weights, train, "fit", nil)
  doc.fitted_on.fit.bins = nil
  if opt.validate then
    local held_out = samples_of(cli.list(opt.validate), "validate")
    doc.validation = report(weights, held_out, "validate", stem .. "-reliability.png")
    doc.validation.data = cli.list(opt.validate)
  end
  doc.command = "xgrasp hold fit --data " .. opt.data .. (opt.validate and (" --validate " .. opt.validate) or "") ..
    (opt.ridge ~= 1.0 and (" --ridge " .. opt.ridge) or "")
  xg.json.write(out, doc)
  print("wrote     " .. out)
else
  local ok, model = pcall(head.load, opt.model)
  if not ok then cli.fail("hold check", tostring(model)) end
  if not model then cli.fail("hold check", ("no head at '%s' (run xgrasp hold fit)"):format(opt.model)) end
  report(model.weights, samples_of(cli.list(opt.data), "check"), "check", opt.out)
end
