-- Predictor latency: scene in memory -> grasp, GPP and AWP apart, warm and cold atlas
local cli = require("cli")
local models = require("models")
return function(argv)
  local opt = cli.parse({
    command = "bench predict",
    usage = "[--model DIR] [--grippers LIST] [--scenes N] [--runs N] [--points N]",
    summary = "Times GraspModel::predict from a synthetic scene in memory to a grasp (GPP heatmap, peak,\n" ..
      "AWP over all 864 actions, ranking), one gripper at a time, at the model's resolution. Warm:\n" ..
      "the atlas and the gripper features are cached (what a robot loop sees); cold: the atlas is\n" ..
      "computed and the gripper encoded first. Target: median warm total <= 25 ms.",
    options = {
      { "model", arg = "DIR", help = "model folder", default = models.default },
      { "grippers", arg = "LIST", help = "comma-separated names or paths", default = "wsg50,robotiq_3f,delto_dg4f" },
      { "scenes", arg = "N", help = "synthetic test scenes", default = 4, type = "integer", min = 1, max = 1000 },
      { "runs", arg = "N", help = "timed predictions per scene and gripper", default = 25, type = "integer", min = 1, max = 10000 },
      { "points", arg = "N", help = "GPP peaks the AWP looks at", default = 1, type = "integer", min = 1, max = 64 },
    },
  }, argv)
  local model = xg.model.load(models.resolve(opt.model))
  local res_mm = model:meta().mm_per_px
  local scenes = {}
  for k = 1, opt.scenes do
    scenes[k] = xg.scene.synthetic({ split = "test", seed = 2000 + k, camera = false, res_mm = res_mm })
  end
  print(("bench predict: %d scenes x %d runs, %d thread(s), %.2f mm/px, points %d"):format(opt.scenes,
    opt.runs, xg.time.threads(), res_mm, opt.points))
  print(("%-14s %9s %9s %10s %10s %12s"):format("gripper", "gpp ms", "awp ms", "total ms", "p90 ms", "cold ms"))
  for _, name in ipairs(cli.list(opt.grippers)) do
    local gripper = xg.gripper.load(name)
    -- Cold: atlas computed (no cache) and the gripper features encoded by the first prediction.
    local t0 = xg.time.now()
    local atlas = gripper:atlas({ res_mm = res_mm, cache = false })
    model:predict(scenes[1], atlas, { points = opt.points })
    local cold = (xg.time.now() - t0) * 1000
    local gpp, awp, total = {}, {}, {}
    for _, s in ipairs(scenes) do
      model:predict(s, atlas, { points = opt.points })
      for _ = 1, opt.runs do
        local g = model:predict(s, atlas, { points = opt.points })
        gpp[#gpp + 1], awp[#awp + 1], total[#total + 1] = g.timing_ms.gpp, g.timing_ms.awp, g.timing_ms.total
      end
    end
    table.sort(total)
    print(("%-14s %9.1f %9.1f %10.1f %10.1f %12.0f"):format(gripper:name(), cli.median(gpp), cli.median(awp),
      cli.median(total), total[math.max(1, math.ceil(0.9 * #total))], cold))
  end
end
