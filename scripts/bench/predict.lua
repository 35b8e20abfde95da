-- Predictor latency: scene in memory -> grasp, per gripper, warm, optionally with one core busy
local cli = require("cli")
local predictors = require("predictors")
return function(argv)
  local opt = cli.parse({
    command = "bench predict",
    usage = "[--method search|awp] [--model DIR] [--grippers LIST] [--scenes N [--workspace-mm W,H] | --real DIR [--depth-only]]\n" ..
      "        [--runs N] [--busy-core]",
    summary = "Times the predictor end to end from a synthetic scene in memory to a grasp, one gripper at\n" ..
      "a time, after a warm-up per gripper (atlas cached and compiled, first-call allocations done).\n" ..
      "search: 'scene' is the scene network's pass (once per scene), 'gripper' the rule search, 'total'\n" ..
      "their sum (what one gripper costs); 'reuse' is the total for another gripper on a scene whose\n" ..
      "pass is already done (the gripper part alone). awp: the whole GPP + AWP per gripper. Medians and\n" ..
      "p90 over scenes x runs. --busy-core repeats the measurement with a child process keeping one\n" ..
      "core busy (a robot computer doing other work) and prints the ratio to the idle medians.\n" ..
      "--real DIR times real RGB-D frame folders instead (as `eval --real` reads them: each frame\n" ..
      "levelled and reprojected first, its ground truth unused), every frame folder one scene.\n" ..
      "Targets: search median total <= 15 ms, busy <= 2x idle; on real frames p90 <= 25 ms too.",
    options = predictors.with({
      { "grippers", arg = "LIST", help = "comma-separated names or paths", default = "wsg50,robotiq_3f,delto_dg4f" },
      { "scenes", arg = "N", help = "synthetic test scenes", default = 4, type = "integer", min = 1, max = 1000 },
      { "runs", arg = "N", help = "timed predictions per scene and gripper", default = 10, type = "integer", min = 1, max = 10000 },
      { "busy-core", help = "also measure with one core kept busy by another process", flag = true },
      { "real", arg = "DIR", help = "time real frame folders (rgb.png, depth.png, camera.json, ...; docs/guide-your-camera.md) instead of synthetic scenes" },
      { "depth-only", help = "with --real: the frames without their colour", flag = true },
      { "workspace-mm", arg = "W,H", help = "synthetic scenes of this workspace (e.g. 600,400 for a whole tote: 400 x 267 px at 1.5 mm/px) with up to 8 objects, instead of the 224 px square" },
    }),
  }, argv)
  local predictor = predictors.load(opt)
  local res_mm = predictor:mm_per_px()
  local scenes = {}
  if opt.real then
    scenes = require("real_frames").scenes(opt.real, "bench predict",
      { size_px = 224, res_mm = res_mm, depth_only = opt.depth_only or false })
    opt.scenes = #scenes
  else
    if opt.depth_only then cli.fail("bench predict", "--depth-only needs --real") end
    local size = { camera = false, res_mm = res_mm }
    if opt.workspace_mm then
      local w, h = opt.workspace_mm:match("^%s*([%d.]+)%s*,%s*([%d.]+)%s*$")
      w, h = tonumber(w), tonumber(h)
      if not w or not h then cli.fail("bench predict", ("--workspace-mm: '%s' is not W,H in mm"):format(opt.workspace_mm)) end
      size.width_px, size.height_px = math.floor(w / res_mm + 0.5), math.floor(h / res_mm + 0.5)
      if math.min(size.width_px, size.height_px) < 32 or math.max(size.width_px, size.height_px) > 4096 then
        cli.fail("bench predict", ("--workspace-mm: %s mm is %d x %d px, outside 32-4096 px a side"):format(
          opt.workspace_mm, size.width_px, size.height_px))
      end
      size.max_objects = 8
    end
    for k = 1, opt.scenes do
      local o = { split = "test", seed = 2000 + k }
      for key, v in pairs(size) do o[key] = v end
      scenes[k] = xg.scene.synthetic(o)
    end
  end
  local options = predictors.options(opt, { top_k = 1 })
  local function p90(list)
    local s = {}
    for k, v in ipairs(list) do s[k] = v end
    table.sort(s)
    return s[math.max(1, math.ceil(0.9 * #s))]
  end
  local grippers = {}
  for _, name in ipairs(cli.list(opt.grippers)) do
    local g = xg.gripper.load(name)
    local t0 = xg.time.now()
    local atlas = g:atlas({ res_mm = res_mm, cache = false })
    predictor:predict(scenes[1], atlas, options)
    grippers[#grippers + 1] = { name = g:name(), atlas = atlas, cold = (xg.time.now() - t0) * 1000 }
  end
  local function measure(label)
    local fixed = tonumber(os.getenv("XGRASP_THREADS") or "")
    if fixed and fixed < 1 then fixed = nil end  -- as the product reads it: only N >= 1 fixes the count
    print(("%s: %s, %d %s x %d runs, threads %s, %.2f mm/px"):format(label, predictor:method(), opt.scenes,
      opt.real and ("real frames of " .. opt.real .. (opt.depth_only and " (depth only)" or ""))
        or ("scenes of %d x %d px"):format(scenes[1]:width(), scenes[1]:height()),
      opt.runs, fixed and ("%d ($XGRASP_THREADS)"):format(fixed) or "auto (the cores other processes leave free)",
      res_mm))
    print(("%-14s %9s %10s %10s %9s %10s %10s %8s"):format("gripper", "scene ms", "gripper ms", "total ms", "p90 ms",
      "reuse ms", "cold ms", "threads"))
    local medians = {}
    for _, g in ipairs(grippers) do
      for _ = 1, 3 do predictor:predict(scenes[1], g.atlas, options) end  -- warm-up
      local scene_ms, gripper_ms, total, reuse = {}, {}, {}, {}
      for _, s in ipairs(scenes) do
        for _ = 1, opt.runs do
          local t0 = xg.time.now()
          local a = predictor:analyse(s)
          local t1 = xg.time.now()
          options.analysis = a
          predictor:predict(s, g.atlas, options)
          local t2 = xg.time.now()
          predictor:predict(s, g.atlas, options)  -- the scene pass reused: another gripper's cost
          local t3 = xg.time.now()
          options.analysis = nil
          scene_ms[#scene_ms + 1] = 1000 * (t1 - t0)
          gripper_ms[#gripper_ms + 1] = 1000 * (t2 - t1)
          total[#total + 1] = 1000 * (t2 - t0)
          reuse[#reuse + 1] = 1000 * (t3 - t2)
        end
      end
      medians[g.name] = cli.median(total)
      print(("%-14s %9.1f %10.1f %10.1f %9.1f %10.1f %10.0f %8d"):format(g.name, cli.median(scene_ms),
        cli.median(gripper_ms), cli.median(total), p90(total), cli.median(reuse), g.cold, xg.time.threads()))
    end
    return medians
  end
  local idle = measure("bench predict (idle)")
  if opt.busy_core then
    local pid = xg.time.busy_core()
    local ok, busy = pcall(measure, "bench predict (one core busy)")
    xg.time.stop_busy(pid)
    if not ok then error(busy, 0) end
    for _, g in ipairs(grippers) do
      print(("%-14s busy / idle median: %.2f x"):format(g.name, busy[g.name] / idle[g.name]))
    end
  end
end
