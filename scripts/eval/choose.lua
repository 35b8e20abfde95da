-- xgrasp eval --choose: does `xgrasp choose` pick a gripper that succeeds? Against the fleet's
-- average single gripper and its best single gripper, by the decision rule on held-out scenes
-- and, on the first of them, in MuJoCo; plus the calibration of the chooser's confidence.
local cli = require("cli")
local cal = require("calibration")
local choose = require("choose")
local progress = require("progress")

local NOVEL = choose.novel

local function pct(a, b) return b > 0 and 100 * a / b or 0 / 0 end

-- Rates of a study: chosen, average single gripper, best single gripper, over `den` scenes.
local function rates(scenes, key, names, den_key)
  local den, chosen, single = 0, 0, {}
  for _, n in ipairs(names) do single[n] = 0 end
  for _, s in ipairs(scenes) do
    if s[den_key] then
      den = den + 1
      if s[key].chosen then chosen = chosen + 1 end
      for _, n in ipairs(names) do
        if s[key].by_gripper[n] then single[n] = single[n] + 1 end
      end
    end
  end
  local sum, best, best_name = 0, -1, nil
  for _, n in ipairs(names) do
    sum = sum + single[n]
    if single[n] > best then best, best_name = single[n], n end
  end
  return { scenes = den, chosen = pct(chosen, den), average = pct(sum / #names, den), best = pct(best, den),
    best_gripper = best_name, single = (function()
      local t = {}
      for _, n in ipairs(names) do t[n] = pct(single[n], den) end
      return t
    end)() }
end

return function(argv)
  local command = "eval --choose"
  local opt = cli.parse({
    command = command,
    usage = "--out DIR [--scenes 200] [--seed 20000] [--physics-scenes 50] [--grippers LIST] [--model DIR]",
    summary = "For every held-out scene (test objects, seeds S..S+N-1), xgrasp choose's ranking of the fleet\n" ..
      "(scene network once, rule search per gripper, calibrated confidence), every gripper's grasp judged\n" ..
      "by the decision rule on the true masks. Prints and writes (choose.json, README.md) how often the\n" ..
      "chosen gripper succeeds, against the fleet's average single gripper and its best single gripper,\n" ..
      "over the scenes where any gripper's grasp succeeds and over the scenes where some gripper has a\n" ..
      "feasible action on the true masks; then the same with MuJoCo trials on the first scenes; and the\n" ..
      "calibration (ECE) of the confidence against the rule and against physics.",
    options = {
      { "out", arg = "DIR", help = "output folder", required = true },
      { "scenes", arg = "N", help = "held-out scenes", default = 200, type = "integer", min = 1, max = 100000 },
      { "seed", arg = "S", help = "first scene seed (no choice was made on 20000+)", default = 20000, type = "integer", min = 0 },
      { "physics-scenes", arg = "N", help = "the first N scenes also in MuJoCo (0: none)", default = 50, type = "integer", min = 0, max = 100000 },
      { "grippers", arg = "LIST", help = "the fleet", default = NOVEL },
      { "model", arg = "DIR", help = "scene network (default: the shipped one, with its calibration.json)" },
      { "top", arg = "K", help = "physics: the candidates `choose --physics` confirms, best first", default = 3, type = "integer", min = 1, max = 64 },
      { "threads", arg = "N", help = "physics threads (0: all cores)", default = 0, type = "integer", min = 0, max = 1024 },
    },
  }, argv)
  local predictor, fit = choose.predictor({ model = opt.model })
  local fleet = choose.fleet(cli.list(opt.grippers), predictor:mm_per_px())
  local names = {}
  for _, g in ipairs(fleet) do names[#names + 1] = g.name end
  local truth = xg.predictor.load({ method = "truth", res_mm = predictor:mm_per_px() })
  local n_phys = math.min(opt.physics_scenes, opt.scenes)

  local scenes, conf_rule, conf_phys = {}, {}, {}
  local bar = progress.new(opt.scenes, "choose", "scenes")
  local t_start = xg.time.now()
  for k = 0, opt.scenes - 1 do
    local seed = opt.seed + k
    local world, scene
    if k < n_phys then
      world = xg.sim.synthetic({ split = "test", seed = seed, res_mm = predictor:mm_per_px() })
      scene = world:scene()
    else
      scene = xg.scene.synthetic({ split = "test", seed = seed, res_mm = predictor:mm_per_px(), camera = false })
    end
    local c = choose.choose(scene, fleet, { predictor = predictor, calibration = fit })
    local rec = { seed = seed, chosen = c.chosen, ranking = {}, rule = { by_gripper = {} } }
    local bound_analysis = truth:analyse(scene)
    for _, r in ipairs(c.ranking) do
      local g = r.grasp
      local ok = g.feasible and r.entry.rule:check(scene, g.point_px[1], g.point_px[2], g.angle_index, g.width_index).passes or false
      rec.rule.by_gripper[r.gripper] = ok
      rec.ranking[#rec.ranking + 1] = { gripper = r.gripper, confidence = r.confidence,
        lift_confidence = r.lift_confidence, score = r.score,
        feasible = g.feasible, point_px = g.point_px, angle_index = g.angle_index, width_index = g.width_index, rule = ok }
      conf_rule[#conf_rule + 1] = { score = r.confidence, success = ok }
      if not rec.any_bound then
        local b = truth:predict(scene, r.entry.atlas, { top_k = 1, analysis = bound_analysis, grow_px = 0, shrink_px = 0,
          stride_px = 2, max_points = 0 })
        rec.any_bound = b.feasible
      end
    end
    rec.rule.chosen = c.chosen ~= nil and rec.rule.by_gripper[c.chosen] or false
    for _, n in ipairs(names) do rec.any_rule = rec.any_rule or rec.rule.by_gripper[n] end
    if world then
      rec.physics = { by_gripper = {} }
      local lifted = choose.lift_trials(world, c.ranking, opt.threads)
      for _, n in ipairs(names) do rec.physics.by_gripper[n] = lifted[n] == true end
      for _, r in ipairs(c.ranking) do
        conf_phys[#conf_phys + 1] = { score = r.lift_confidence or r.confidence, success = rec.physics.by_gripper[r.gripper] }
        for _, e in ipairs(rec.ranking) do
          if e.gripper == r.gripper then e.physics = rec.physics.by_gripper[r.gripper] end
        end
      end
      rec.physics.chosen = c.chosen ~= nil and rec.physics.by_gripper[c.chosen] or false
      -- What `xgrasp choose --physics --top K` picks: the first of the top K that lifts the
      -- object, else the top one.
      local confirmed = c.chosen
      for i = 1, math.min(opt.top, #c.ranking) do
        local r = c.ranking[i]
        if r.grasp.feasible and rec.physics.by_gripper[r.gripper] then
          confirmed = r.gripper
          break
        end
      end
      rec.physics_confirmed = { by_gripper = rec.physics.by_gripper, chosen_gripper = confirmed,
        chosen = confirmed ~= nil and rec.physics.by_gripper[confirmed] or false }
      for _, n in ipairs(names) do rec.any_physics = rec.any_physics or rec.physics.by_gripper[n] end
    end
    scenes[#scenes + 1] = rec
    bar:step()
  end
  bar:finish()

  local phys_scenes = {}
  for k = 1, n_phys do phys_scenes[k] = scenes[k] end
  local report = {
    scenes = opt.scenes, seed = opt.seed, grippers = names, calibrated = fit ~= nil,
    rule_any_success = rates(scenes, "rule", names, "any_rule"),
    rule_any_feasible = rates(scenes, "rule", names, "any_bound"),
    physics_scenes = n_phys,
    physics_any_success = n_phys > 0 and rates(phys_scenes, "physics", names, "any_physics") or nil,
    physics_confirmed = n_phys > 0 and rates(phys_scenes, "physics_confirmed", names, "any_physics") or nil,
    top = opt.top,
    ece_rule = cal.reliability(conf_rule, 10).ece,
    ece_physics = n_phys > 0 and cal.reliability(conf_phys, 10).ece or nil,
    wall_s = xg.time.now() - t_start,
    per_scene = scenes,
  }
  xg.fs.mkdir(opt.out)
  xg.json.write(opt.out .. "/choose.json", report)
  cal.diagram({ { name = "confidence vs rule", bins = cal.reliability(conf_rule, 10).bins },
    n_phys > 0 and { name = "lift confidence vs physics", bins = cal.reliability(conf_phys, 10).bins } or nil },
    "xgrasp choose: confidence"):save(opt.out .. "/reliability.png")

  local cmd = ("xgrasp eval --choose --scenes %d --seed %d --physics-scenes %d --top %d --out %s"):format(opt.scenes,
    opt.seed, n_phys, opt.top, opt.out)
  local lines = { "# Fleet choice: `xgrasp choose` against single grippers", "",
    ("%d held-out scenes (test objects, seeds %d-%d), the fleet %s; the scene network runs once per scene, the rule "
      .. "search once per gripper, and the gripper with the highest %s is chosen."):format(opt.scenes, opt.seed,
      opt.seed + opt.scenes - 1, table.concat(names, ", "),
      (fit and fit.physics) and "lift confidence (the calibrated confidence times the gripper's lift rate in MuJoCo on "
        .. "validation scenes, `xgrasp eval --calibrate`)" or (fit and "calibrated confidence" or "score")), "",
    "```sh", cmd, "```", "",
    "| judged by | over the scenes where | scenes | chosen gripper | fleet average | best single gripper |",
    "|---|---|---:|---:|---:|---:|" }
  local function row(judge, where, r)
    lines[#lines + 1] = ("| %s | %s | %d | %.1f %% | %.1f %% | %.1f %% (%s) |"):format(judge, where, r.scenes, r.chosen,
      r.average, r.best, r.best_gripper)
  end
  row("rule", "any gripper's grasp passes", report.rule_any_success)
  row("rule", "some gripper has a feasible action (true masks)", report.rule_any_feasible)
  if n_phys > 0 then
    row("MuJoCo, ranking only", "any gripper's grasp lifts the object", report.physics_any_success)
    row(("MuJoCo, `choose --physics --top %d`"):format(opt.top), "any gripper's grasp lifts the object", report.physics_confirmed)
  end
  lines[#lines + 1] = ""
  lines[#lines + 1] = ("Calibration (10 bins, every gripper's grasp): the confidence's ECE against the rule %.3f%s."):format(
    report.ece_rule, n_phys > 0 and ("; the lift confidence's against MuJoCo %.3f (%d scenes)"):format(report.ece_physics, n_phys) or "")
  lines[#lines + 1] = ""
  lines[#lines + 1] = "Single grippers over the scenes where any gripper's grasp passes the rule:"
  lines[#lines + 1] = ""
  for _, n in ipairs(names) do
    lines[#lines + 1] = ("- %s: %.1f %%"):format(n, report.rule_any_success.single[n])
  end
  lines[#lines + 1] = ("\nWall time %.0f s."):format(report.wall_s)
  local md = table.concat(lines, "\n") .. "\n"
  cli.write_text(opt.out .. "/README.md", md)
  io.write(md)
  print("wrote     " .. opt.out .. "/choose.json, README.md, reliability.png")
end
