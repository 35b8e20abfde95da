-- Atlas computation time per gripper (864 actions, mask + path, no cache)
local cli = require("cli")
return function(argv)
  local opt = cli.parse({
    command = "bench atlas",
    usage = "[--grippers LIST] [--runs N] [--res-mm 1.5]",
    summary = "Median wall time of Atlas computation (no cache) per gripper; targets: <= 1 s for a\n" ..
      "spec gripper, <= 3 s for a URDF gripper on a 2-core machine.",
    options = {
      { "grippers", arg = "LIST", help = "comma-separated names or paths",
        default = "2f-v1,robotiq_3f,barrett,delto_dg4f,franka-urdf,robotiq_3f-urdf,barrett-urdf" },
      { "runs", arg = "N", help = "timed runs per gripper", default = 5, type = "integer", min = 1, max = 100 },
      { "res-mm", arg = "MM", help = "resolution", default = 1.5, type = "number", min = 0.1, max = 50 },
    },
  }, argv)
  print(("bench atlas: %d runs each, %.2f mm/px, %d threads"):format(opt.runs, opt.res_mm, xg.time.threads()))
  print(("%-20s %-5s %8s %10s %10s %10s  %s"):format("gripper", "kind", "size px", "load ms", "median ms", "min ms", "target"))
  for _, name in ipairs(cli.list(opt.grippers)) do
    local t0 = xg.time.now()
    local g = xg.gripper.load(name)
    local load_ms = (xg.time.now() - t0) * 1000
    local times, size = {}, 0
    for r = 1, opt.runs do
      local t = xg.time.now()
      local a = g:atlas({ res_mm = opt.res_mm, cache = false })
      times[r] = (xg.time.now() - t) * 1000
      size = a:size()
      a:release()
    end
    local target = g:kind() == "urdf" and 3000 or 1000
    local median = cli.median(times)
    print(("%-20s %-5s %8d %10.1f %10.1f %10.1f  <= %d ms %s"):format(name, g:kind(), size, load_ms, median,
      math.min(table.unpack(times)), target, median <= target and "ok" or "MISSED"))
  end
end
