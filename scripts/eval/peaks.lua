-- xgrasp eval --peaks: how `predict --method awp` should choose among the GPP's peaks. For each
-- heat blur, number of peaks and ranking, on validation scenes: how often the chosen point admits
-- a grasp ("point ok", the GPP's part), how often the grasp passes, and how often the best of the
-- peaks admits one (what a perfect ranking would reach), all by the decision rule on the true
-- masks (canonical view).
local cli = require("cli")
local predictors = require("predictors")
local progress = require("progress")
local ablation = require("ablation")

return function(argv)
  local opt = cli.parse({
    command = "eval --peaks",
    usage = "[--model DIR] [--split test] [--scenes 50] [--seed 40000] [--out FILE]",
    summary = "For every heat blur (--blurs), number of GPP peaks (1 to --max-points) and ranking (score,\n" ..
      "distance), predicts one grasp per scene and gripper and judges it by the decision rule: point ok\n" ..
      "(some action passes at the chosen point), success (the grasp passes) and best (some action\n" ..
      "passes at one of the peaks). The default scenes are validation scenes no reported table uses;\n" ..
      "--split test takes the seven novel grippers with test objects, train the five training ones\n" ..
      "with training objects. Prints the table; --out also writes it as JSON.",
    options = {
      { "model", arg = "DIR", help = "model folder (default: " .. predictors.default_model.awp .. ")" },
      { "split", arg = "NAME", help = "test (novel grippers, test objects) or train (training grippers and objects)", default = "test", choices = { "test", "train" } },
      { "scenes", arg = "N", help = "scenes", default = 50, type = "integer", min = 1, max = 100000 },
      { "seed", arg = "S", help = "first scene seed", default = 40000, type = "integer", min = 0 },
      { "blurs", arg = "LIST", help = "heat blurs (box radius, px)", default = "0,2,4" },
      { "max-points", arg = "N", help = "peaks 1..N", default = 4, type = "integer", min = 1, max = 16 },
      { "out", arg = "FILE", help = "also write the table as JSON here" },
    },
  }, argv)
  local blurs = {}
  for _, v in ipairs(cli.list(opt.blurs)) do
    local r = math.tointeger(tonumber(v))
    if not r or r < 0 or r > 32 then cli.fail("eval --peaks", ("--blurs: '%s' is not a radius in 0..32"):format(v)) end
    blurs[#blurs + 1] = r
  end
  local model_dir = predictors.model_dir("awp", opt.model)
  local model = xg.model.load(model_dir)
  local res = model:meta().mm_per_px
  local grippers = {}
  for _, name in ipairs(opt.split == "test" and ablation.NOVEL or ablation.TRAINING) do
    local atlas = xg.gripper.load(name):atlas({ res_mm = res })
    grippers[#grippers + 1] = { name = name, atlas = atlas, rule = xg.label.rule(atlas) }
  end
  local a = predictors.awp_defaults
  local cases, count = {}, {}
  for _, blur in ipairs(blurs) do
    for points = 1, opt.max_points do
      for _, rank in ipairs({ "score", "distance" }) do
        local key = ("%d/%d/%s"):format(blur, points, rank)
        cases[#cases + 1] = { key = key, blur = blur, points = points, rank = rank }
        count[key] = { point_ok = 0, success = 0, best = 0 }
      end
    end
  end
  local n = 0
  local bar = progress.new(opt.scenes * #grippers, "peaks", "grasps")
  for k = 0, opt.scenes - 1 do
    local scene = xg.scene.synthetic({ seed = opt.seed + k, split = opt.split, max_objects = 3, res_mm = res,
      camera = false })
    for _, g in ipairs(grippers) do
      n = n + 1
      for _, c in ipairs(cases) do
        local grasp = model:predict(scene, g.atlas, { top_k = 72 * c.points, points = c.points, rank = c.rank,
          heat_blur_px = c.blur, width_margin = a.width_margin, pick = a.pick, angle_window = a.angle_window })
        local check = g.rule:check(scene, grasp.point_px[1], grasp.point_px[2], grasp.angle_index,
          grasp.width_index)
        local t = count[c.key]
        if check.feasible_actions > 0 then t.point_ok = t.point_ok + 1 end
        if check.passes then t.success = t.success + 1 end
        -- The candidates hold every peak's (at most 72 each): does any peak admit a grasp?
        local any, seen = false, {}
        for _, cand in ipairs(grasp.candidates) do
          local at = cand.point_px[1] .. "," .. cand.point_px[2]
          if not seen[at] and not any then
            seen[at] = true
            any = g.rule:check(scene, cand.point_px[1], cand.point_px[2], 0, 0).feasible_actions > 0
          end
        end
        if any then t.best = t.best + 1 end
      end
      bar:step()
    end
  end
  bar:finish()
  print(("%s split, %d scenes from seed %d, %d grippers (%d grasps per case), model %s"):format(opt.split,
    opt.scenes, opt.seed, #grippers, n, model_dir))
  print(("%5s %6s %9s %9s %9s %9s"):format("blur", "peaks", "rank", "point ok", "success", "best"))
  local out = { split = opt.split, scenes = opt.scenes, seed = opt.seed, grasps = n, cases = {} }
  for _, c in ipairs(cases) do
    local t = count[c.key]
    local row = { blur = c.blur, points = c.points, rank = c.rank, point_ok = t.point_ok / n,
      success = t.success / n, best = t.best / n }
    out.cases[#out.cases + 1] = row
    print(("%5d %6d %9s %8.1f%% %8.1f%% %8.1f%%"):format(c.blur, c.points, c.rank, 100 * row.point_ok,
      100 * row.success, 100 * row.best))
  end
  if opt.out then
    xg.json.write(opt.out, out)
    print("wrote     " .. opt.out)
  end
end
