-- Decision-rule labelling speed: (point, gripper) evaluations of all 864 actions per second per core
local cli = require("cli")
return function(argv)
  local opt = cli.parse({
    command = "bench labels",
    usage = "[--grippers LIST] [--scenes N] [--runs N] [--threads N]",
    summary = "Labels synthetic test scenes (points sampled as the dataset samples them: every 3 px\n" ..
      "within 18 mm of an object) and reports evaluations of all 864 actions per second on one\n" ..
      "thread (target >= 20000 per core at 1.5 mm/px). Scene set-up is outside the timing.",
    options = {
      { "grippers", arg = "LIST", help = "comma-separated names or paths",
        default = "2f-v1,wsg50,robotiq_3f,barrett,delto_dg4f,franka-urdf" },
      { "scenes", arg = "N", help = "synthetic scenes", default = 8, type = "integer", min = 1, max = 1000 },
      { "runs", arg = "N", help = "timed runs (median)", default = 3, type = "integer", min = 1, max = 50 },
      { "threads", arg = "N", help = "threads (1 = per core)", default = 1, type = "integer", min = 1, max = 256 },
    },
  }, argv)
  local scenes = {}
  for k = 1, opt.scenes do
    scenes[k] = xg.scene.synthetic({ split = "test", seed = 1000 + k, max_objects = 3, camera = false })
  end
  print(("bench labels: %d scenes, %d runs, %d thread(s), 1.50 mm/px"):format(opt.scenes, opt.runs, opt.threads))
  print(("%-20s %8s %10s %12s %14s  %s"):format("gripper", "points", "feasible", "median ms", "evals/s/core", "target"))
  for _, name in ipairs(cli.list(opt.grippers)) do
    local rule = xg.label.rule(xg.gripper.load(name):atlas())
    local times, points, feasible = {}, 0, 0
    for r = 1, opt.runs do
      local t0 = xg.time.now()
      points, feasible = 0, 0
      for _, s in ipairs(scenes) do
        local res = rule:label(s, { threads = opt.threads })
        points = points + res.points
        feasible = feasible + res.feasible_points
      end
      times[r] = xg.time.now() - t0
    end
    local median = cli.median(times)
    local rate = points / median / opt.threads
    print(("%-20s %8d %10d %12.1f %14.0f  >= 20000 %s"):format(name, points, feasible, median * 1000, rate,
      rate >= 20000 and "ok" or "MISSED"))
  end
end
