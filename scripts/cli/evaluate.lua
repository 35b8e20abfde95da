-- Rule-based success of a model on held-out synthetic scenes, per gripper (novel grippers by default)
local cli = require("cli")
local progress = require("progress")

local NOVEL = "wsg50,franka,robotiq_3f,barrett,kinova_kg3,delto_dg3f,dh3"

local opt = cli.parse({
  command = "evaluate",
  usage = "[--model DIR] [--grippers LIST] [--scenes 20] [--seed 1000] [--out REPORT.json]",
  summary = "Renders held-out synthetic scenes (test objects unless --split train), predicts one grasp\n" ..
    "per scene and gripper with the model, and checks it with the decision rule (R1 no collision,\n" ..
    "R2 every finger reaches the object, R3 centred contact) against the ground-truth objects.\n" ..
    "Prints the success rate per gripper and overall; 'point ok' is the share of chosen points\n" ..
    "where some action passes (how often the GPP alone was right), 'chance' the success an action\n" ..
    "drawn at random would have at the same points (what the AWP adds is success over chance).",
  options = {
    { "model", arg = "DIR", help = "model folder", default = "assets/models/default" },
    { "grippers", arg = "LIST", help = "comma-separated gripper names or paths", default = NOVEL },
    { "scenes", arg = "N", help = "scenes per gripper", default = 20, type = "integer", min = 1, max = 100000 },
    { "seed", arg = "S", help = "first scene seed (scene k uses seed + k)", default = 1000, type = "integer", min = 0 },
    { "split", arg = "NAME", help = "object set: test or train", default = "test" },
    { "max-objects", arg = "N", help = "objects per scene at most", default = 3, type = "integer", min = 1, max = 20 },
    { "width-margin", arg = "STEPS", help = "width steps added to the action nearest the prototype", default = 3, type = "integer", min = 0, max = 11 },
    { "pick", arg = "RULE", help = "window (the angle whose neighbourhood is nearest the prototype) or nearest (the nearest action's angle)", default = "window", choices = { "window", "nearest" } },
    { "angle-window", arg = "STEPS", help = "pick window: angle steps (5°) either side scored with the pick", default = 1, type = "integer", min = 0, max = 35 },
    { "points", arg = "N", help = "GPP peaks the AWP looks at", default = 1, type = "integer", min = 1, max = 64 },
    { "out", arg = "FILE", help = "write the report as JSON" },
    { "min-success", arg = "F", help = "exit with status 1 when the overall success is below F", type = "number", min = 0, max = 1 },
    { "min-over-chance", arg = "X", help = "exit with status 1 when success is below X times chance", type = "number", min = 0 },
  },
}, arg)
if opt.split ~= "train" and opt.split ~= "test" then cli.fail("evaluate", "--split must be train or test") end

local model_dir = require("models").resolve(opt.model)
local model = xg.model.load(model_dir)
local res_mm = model:meta().mm_per_px
local grippers = {}
for _, name in ipairs(cli.list(opt.grippers)) do
  local g = xg.gripper.load(name)
  local atlas = g:atlas({ res_mm = res_mm })
  grippers[#grippers + 1] = { name = g:name(), fingers = g:fingers(), atlas = atlas,
    rule = xg.label.rule(atlas), ok = 0, point_ok = 0, chance = 0, n = 0, ms = {} }
end

local bar = progress.new(opt.scenes * #grippers, "evaluate", "grasps")
for k = 0, opt.scenes - 1 do
  local scene = xg.scene.synthetic({ seed = opt.seed + k, split = opt.split,
    max_objects = opt.max_objects, res_mm = res_mm, camera = false })
  for _, g in ipairs(grippers) do
    local grasp = model:predict(scene, g.atlas, { points = opt.points, top_k = 1,
      width_margin = opt.width_margin, pick = opt.pick, angle_window = opt.angle_window })
    local ok, feasible = g.rule:check(scene, grasp.point_px[1], grasp.point_px[2],
      grasp.angle_index, grasp.width_index)
    g.n = g.n + 1
    if ok then g.ok = g.ok + 1 end
    if feasible > 0 then g.point_ok = g.point_ok + 1 end
    g.chance = g.chance + feasible / 864
    g.ms[#g.ms + 1] = grasp.timing_ms.total
    bar:step()
  end
end
bar:finish()

local report = { model = model_dir, split = opt.split, scenes = opt.scenes, seed = opt.seed,
  points = opt.points, width_margin = opt.width_margin, pick = opt.pick, angle_window = opt.angle_window, grippers = {} }
local total_ok, total_n, total_chance = 0, 0, 0
print(("%-14s %7s %9s %9s %9s %10s"):format("gripper", "fingers", "success", "point ok", "chance", "median ms"))
for _, g in ipairs(grippers) do
  local row = { name = g.name, fingers = g.fingers, grasps = g.n, success = g.ok / g.n,
    point_ok = g.point_ok / g.n, chance = g.chance / g.n, median_ms = cli.median(g.ms) }
  report.grippers[#report.grippers + 1] = row
  total_ok, total_n, total_chance = total_ok + g.ok, total_n + g.n, total_chance + g.chance
  print(("%-14s %7d %8.1f%% %8.1f%% %8.1f%% %10.1f"):format(g.name, g.fingers, 100 * row.success,
    100 * row.point_ok, 100 * row.chance, row.median_ms))
end
report.success = total_ok / total_n
report.chance = total_chance / total_n
print(("%-14s %7s %8.1f%% %9s %8.1f%%   (%d of %d grasps)"):format("overall", "", 100 * report.success, "",
  100 * report.chance, total_ok, total_n))
if opt.out then
  xg.json.write(opt.out, report)
  print("report    " .. opt.out)
end
if opt.min_success and report.success < opt.min_success then
  io.stderr:write(("xgrasp evaluate: success %.1f%% is below the required %.1f%%\n"):format(
    100 * report.success, 100 * opt.min_success))
  xg.exit(1)
end
if opt.min_over_chance and report.success < opt.min_over_chance * report.chance then
  io.stderr:write(("xgrasp evaluate: success %.1f%% is below %.1f x chance (%.1f%%)\n"):format(
    100 * report.success, opt.min_over_chance, 100 * report.chance))
  xg.exit(1)
end
