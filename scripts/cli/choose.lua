-- Which of your grippers should pick this object: rank a fleet on one scene, write choice.json and a picture
local cli = require("cli")
local inputs = require("inputs")
local choose = require("choose")

local opt = cli.parse({
  command = "choose",
  usage = "(--scene DIR | --rgb F --depth F --intrinsics F.json | --cloud F.pcd | --mesh F --units U)\n" ..
    "        --grippers LIST [--physics [--top 3]] --out DIR",
  summary = "Predicts a grasp for every gripper of the fleet on the same scene (the scene network runs once,\n" ..
    "the exact rule search once per gripper) and ranks the grippers by the estimated chance that\n" ..
    "their grasp lifts the object: the predictor's score through the model's calibration (the rule's\n" ..
    "confidence) times the gripper's lift rate in MuJoCo (both in calibration.json, fitted by `xgrasp\n" ..
    "eval --calibrate` on validation scenes; docs/results/choose/ measures it).\n" ..
    "Writes choice.json (the ranking with each grasp and confidence, the chosen gripper and why) and\n" ..
    "choice.png (every gripper's grasp side by side, best first). With --physics the top candidates\n" ..
    "are tried in MuJoCo (synthetic scenes and --mesh scenes) and the first that lifts the object is\n" ..
    "chosen. Exit 0 with a choice, 3 when no gripper has a feasible grasp.",
  options = inputs.with({
    { "grippers", arg = "LIST", help = "comma-separated gripper names or spec/sidecar paths", required = true },
    { "out", arg = "DIR", help = "output folder (created)", required = true },
    { "physics", help = "confirm the top candidates in MuJoCo", flag = true },
    { "top", arg = "N", help = "with --physics: candidates tried, best first", default = 3, type = "integer", min = 1, max = 64 },
    { "model", arg = "DIR", help = "scene network (default: the shipped one)" },
  }),
  epilog = "Shipped grippers: " .. table.concat(xg.gripper.list(), ", ") ..
    "\nIn Lua: xg.choose(scene, {\"wsg50\", \"robotiq_3f\"}, {model = DIR}) -> {ranking, chosen, why}",
}, arg)

local predictor, fit = choose.predictor({ model = opt.model })
local scene = inputs.scene(opt, "choose", { size_px = 224, res_mm = predictor:mm_per_px() })
local names = cli.list(opt.grippers)
if #names == 0 then cli.fail("choose", "--grippers: give at least one gripper") end
local ok, fleet = pcall(choose.fleet, names, predictor:mm_per_px())
if not ok then
  io.stderr:write("xgrasp choose: " .. tostring(fleet) .. "\n")
  xg.exit(1)
end
local c = choose.choose(scene, fleet, { predictor = predictor, calibration = fit })

-- MuJoCo confirmation of the best candidates.
if opt.physics and c.chosen then
  local world
  if opt.mesh then
    local objects = inputs.mesh_objects(opt, "choose")
    world = xg.sim.synthetic(inputs.mesh_scene_options(opt, objects, { size_px = scene:width(), res_mm = scene:mm_per_px() }))
  else
    local okw, w = pcall(xg.sim.world, scene)
    if not okw then
      io.stderr:write("xgrasp choose: --physics needs a synthetic or --mesh scene: " .. tostring(w) .. "\n")
      xg.exit(1)
    end
    world = w
  end
  local confirmed
  for k = 1, math.min(opt.top, #c.ranking) do
    local r = c.ranking[k]
    if r.grasp.feasible then
      local res = xg.sim.trial(world, r.entry.gripper, r.grasp)
      r.physics = { success = res.success, outcome = res.outcome, lift_mm = res.lift_m * 1000 }
      if res.success and not confirmed then confirmed = r end
    end
  end
  if confirmed then
    if confirmed.gripper ~= c.chosen then
      c.why = ("%s lifted the object in MuJoCo; the higher-ranked %s did not"):format(confirmed.gripper, c.chosen)
    else
      c.why = c.why .. "; confirmed in MuJoCo"
    end
    c.chosen = confirmed.gripper
  else
    c.why = c.why .. ("; none of the top %d lifted the object in MuJoCo, the ranking stands"):format(math.min(opt.top, #c.ranking))
  end
end

xg.fs.mkdir(opt.out)
local doc = { scene = scene:name(), chosen = c.chosen, why = c.why, calibrated = c.calibrated,
  scene_ms = c.scene_ms, ranking = {} }
local panels = {}
for k, r in ipairs(c.ranking) do
  local g = r.grasp
  doc.ranking[k] = { rank = k, gripper = r.gripper, fingers = r.fingers, confidence = r.confidence,
    lift_confidence = r.lift_confidence, score = r.score,
    feasible = g.feasible, point_px = g.point_px, angle_deg = g.angle_deg, angle_index = g.angle_index,
    width_mm = g.width_mm, width_index = g.width_index, pose = g.pose, search_ms = g.timing_ms and g.timing_ms.gripper,
    physics = r.physics }
  local caption = g.feasible and ("%d. %s  %.0f%%  %.0f deg %.0f mm"):format(k, r.gripper, 100 * r.confidence,
    g.angle_deg, g.width_mm) or ("%d. %s  no feasible grasp"):format(k, r.gripper)
  if g.feasible then
    panels[#panels + 1] = xg.viz.footprints(scene, r.entry.atlas, g, { scale = 2, caption = caption })
  end
end
xg.json.write(opt.out .. "/choice.json", doc)
if #panels > 0 then xg.image.hconcat(panels):save(opt.out .. "/choice.png") end

print(("%-4s %-20s %10s %6s %8s %9s %8s"):format("rank", "gripper", "confidence", "lift", "score", "angle", "width"))
for k, r in ipairs(c.ranking) do
  local g = r.grasp
  if g.feasible then
    print(("%-4d %-20s %10.2f %6s %8.3f %7.0f d %5.1f mm%s"):format(k, r.gripper, r.confidence,
      r.lift_confidence and ("%.2f"):format(r.lift_confidence) or "-", r.score, g.angle_deg, g.width_mm,
      r.physics and ("  physics: %s"):format(r.physics.success and "lifted" or r.physics.outcome) or ""))
  else
    print(("%-4d %-20s %10.2f %6s %8s %9s %8s"):format(k, r.gripper, 0, "-", "-", "-", "none"))
  end
end
print("chosen    " .. (c.chosen or "none") .. ": " .. c.why)
print("wrote     " .. opt.out .. "/choice.json" .. (#panels > 0 and ", choice.png" or ""))
if not c.chosen then xg.exit(3) end
