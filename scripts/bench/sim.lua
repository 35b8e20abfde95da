-- Physics trial cost: wall time per MuJoCo trial, one at a time and in parallel on all cores
local cli = require("cli")
return function(argv)
  local opt = cli.parse({
    command = "bench sim",
    usage = "[--grippers LIST] [--scenes N] [--runs N] [--threads N]",
    summary = "Times xg.sim.trial (model build + the whole grasp sequence: descend, close, lift 10 cm,\n" ..
      "hold 1 s, shake) on synthetic test scenes with the rule's reference grasp for each gripper,\n" ..
      "one trial at a time (median and p90 wall ms per trial, build and run apart), then the same\n" ..
      "trials through xg.sim.trials on all threads (trials per second). Target: median <= 50 ms.",
    options = {
      { "grippers", arg = "LIST", help = "comma-separated names or paths", default = "wsg50,robotiq_3f,barrett" },
      { "scenes", arg = "N", help = "synthetic test scenes", default = 8, type = "integer", min = 1, max = 1000 },
      { "runs", arg = "N", help = "timed serial passes over all trials", default = 2, type = "integer", min = 1, max = 100 },
      { "threads", arg = "N", help = "threads for the parallel pass (0 = all cores)", default = 0, type = "integer", min = 0, max = 1024 },
    },
  }, argv)
  local jobs = {}
  local grippers = cli.list(opt.grippers)
  for k = 1, opt.scenes do
    local world = xg.sim.synthetic({ split = "test", seed = 3000 + k })
    local scene = world:scene()
    for _, name in ipairs(grippers) do
      local g = xg.gripper.load(name)
      local rule = xg.label.rule(g:atlas({ res_mm = scene:mm_per_px() }))
      jobs[#jobs + 1] = { world = world, gripper = g, grasp = xg.sim.rule_grasp(rule, world) }
    end
  end
  print(("bench sim: %d trials (%d scenes x %d grippers), %d thread(s) available"):format(#jobs,
    opt.scenes, #grippers, xg.time.threads()))
  local wall, build, run, steps, ok = {}, {}, {}, {}, 0
  for _ = 1, opt.runs do
    for _, j in ipairs(jobs) do
      local t0 = xg.time.now()
      local r = xg.sim.trial(j.world, j.gripper, j.grasp)
      wall[#wall + 1] = (xg.time.now() - t0) * 1000
      build[#build + 1], run[#run + 1], steps[#steps + 1] = r.build_ms, r.run_ms, r.steps
      if r.success then ok = ok + 1 end
    end
  end
  local sorted = {}
  for k, v in ipairs(wall) do sorted[k] = v end
  table.sort(sorted)
  local p90 = sorted[math.max(1, math.ceil(0.9 * #sorted))]
  print(("serial    median %.1f ms per trial (build %.1f + run %.1f), p90 %.1f ms, median %d steps; %.0f%% lifted"):format(
    cli.median(wall), cli.median(build), cli.median(run), p90, cli.median(steps), 100 * ok / #wall))
  local t0 = xg.time.now()
  local results = xg.sim.trials(jobs, { threads = opt.threads })
  local dt = xg.time.now() - t0
  local errors = 0
  for _, r in ipairs(results) do
    if r.error then errors = errors + 1 end
  end
  local total_ms = 0
  for _, v in ipairs(wall) do total_ms = total_ms + v end
  local serial_rate = 1000 * #wall / total_ms  -- mean, not median: the same mix of trials
  print(("parallel  %d trials in %.2f s on %d thread(s): %.1f trials/s (serial %.1f trials/s, x%.2f)%s"):format(
    #jobs, dt, opt.threads > 0 and opt.threads or xg.time.threads(), #jobs / dt, serial_rate,
    (#jobs / dt) / serial_rate, errors > 0 and (", %d errors"):format(errors) or ""))
end
