-- Figures of an evaluation: success rate vs time (the paper's Fig. 7) and success per gripper
local cli = require("cli")
return function(argv)
  local command = "viz results"
  local opt = cli.parse({
    command = command,
    usage = "--results FILE.json --out DIR",
    summary = "Reads an evaluation's results and draws two figures into DIR:\n" ..
      "  success_vs_time.png  one marker per method at (median ms, mean success over grippers), log time axis\n" ..
      "  success_by_gripper.png  grouped bars: per gripper, one bar per method\n" ..
      "The results are either method -> gripper -> {sr, n, ms_mean, ms_median} (xgrasp eval's\n" ..
      "results.json; sr in [0, 1]) or the report of xgrasp evaluate --out (one method).",
    options = {
      { "results", arg = "FILE", help = "results JSON", required = true },
      { "out", arg = "DIR", help = "output folder (created)", required = true },
    },
  }, argv)
  local data = xg.json.read(opt.results)
  local methods = {}  -- {name, grippers = {name -> {sr, ms}}}
  if type(data.grippers) == "table" and data.grippers[1] then  -- xgrasp evaluate's report
    -- named by the method it ran (its settings; an older report without them: "evaluate")
    local m = { name = type(data.settings) == "table" and data.settings.method or "evaluate", grippers = {} }
    for _, g in ipairs(data.grippers) do m.grippers[g.name] = { sr = g.success, ms = g.median_ms } end
    methods[1] = m
  else
    local names = {}
    for name, per in pairs(data) do
      if type(per) == "table" then names[#names + 1] = name end
    end
    table.sort(names)
    for _, name in ipairs(names) do
      local m = { name = name, grippers = {} }
      for g, r in pairs(data[name]) do
        if type(r) == "table" and r.sr then m.grippers[g] = { sr = r.sr, ms = r.ms_median or r.ms_mean } end
      end
      methods[#methods + 1] = m
    end
  end
  local grippers, seen = {}, {}
  for _, m in ipairs(methods) do
    for g in pairs(m.grippers) do
      if not seen[g] then seen[g], grippers[#grippers + 1] = true, g end
    end
  end
  table.sort(grippers)
  if #methods == 0 or #grippers == 0 then
    cli.fail(command, ("'%s' holds no results (expected method -> gripper -> {sr, ...})"):format(opt.results))
  end
  xg.fs.mkdir(opt.out)
  local points, bars = {}, {}
  for _, m in ipairs(methods) do
    local sr_sum, ms, n, values = 0, {}, 0, {}
    for k, g in ipairs(grippers) do
      local r = m.grippers[g]
      values[k] = r and 100 * r.sr or 0 / 0
      if r then
        sr_sum, n = sr_sum + r.sr, n + 1
        if r.ms then ms[#ms + 1] = r.ms end
      end
    end
    bars[#bars + 1] = { name = m.name, values = values }
    if #ms > 0 then points[#points + 1] = { name = m.name, x = { cli.median(ms) }, y = { 100 * sr_sum / n } } end
  end
  xg.viz.scatter_plot({ series = points, title = "success rate vs inference time", x_label = "time per grasp (ms)",
    y_label = "success %", log_x = true }):save(opt.out .. "/success_vs_time.png")
  xg.viz.bar_chart({ groups = grippers, series = bars, title = "success by gripper", y_label = "success %",
    y_max = 100, width = math.max(720, 90 * #grippers) }):save(opt.out .. "/success_by_gripper.png")
  print(("wrote     %s/success_vs_time.png, success_by_gripper.png (%d methods, %d grippers)"):format(opt.out,
    #methods, #grippers))
end
