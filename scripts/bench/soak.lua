-- Soak: predictions in a loop over frames and grippers for N minutes, printing resident memory,
-- open files and the latency percentiles every minute, and whether memory, files and the tail
-- stay put after the warm-up.
local cli = require("cli")
local predictors = require("predictors")

-- Latencies in log-spaced bins (1 % wide from 0.01 ms to 100 s): percentiles to 1 %, in a table
-- of fixed size, so the soak itself does not grow with the predictions it counts.
local BIN_LO, BIN_RATIO = 0.01, 1.01
local BINS = math.ceil(math.log(1e7) / math.log(BIN_RATIO)) + 1
local function histogram()
  local h = { n = 0, max = 0 }
  for k = 1, BINS do h[k] = 0 end
  return h
end
local function add(h, ms)
  local k = ms <= BIN_LO and 1 or math.min(BINS, 1 + math.floor(math.log(ms / BIN_LO) / math.log(BIN_RATIO)))
  h[k] = h[k] + 1
  h.n = h.n + 1
  if ms > h.max then h.max = ms end
end
-- The q-quantile (the bin's geometric middle), the maximum for q = 1.
local function quantile(h, q)
  if h.n == 0 then return 0 / 0 end
  local want, seen = math.max(1, math.ceil(q * h.n)), 0
  for k = 1, BINS do
    seen = seen + h[k]
    if seen >= want then return math.min(h.max, BIN_LO * BIN_RATIO ^ (k - 0.5)) end
  end
  return h.max
end

-- Resident memory (MB) and open file descriptors of this process (Linux /proc).
local function usage()
  local f = io.open("/proc/self/statm", "r")
  local pages = f and tonumber(f:read("l"):match("^%d+%s+(%d+)")) or 0
  if f then f:close() end
  return pages * 4096 / 1048576, #xg.fs.list("/proc/self/fd") - 1  -- less the listing's own
end

return function(argv)
  local opt = cli.parse({
    command = "bench soak",
    usage = "--minutes N [--grippers LIST] [--scenes N | --real DIR] [--warmup-minutes M] [--report-s S]\n" ..
      "        [--method search|awp] [--model DIR] [--out FILE.json]",
    summary = "Predicts in a loop for N minutes, frame after frame and gripper after gripper (every\n" ..
      "prediction the whole predictor: the scene pass and the gripper's search), and prints every\n" ..
      "--report-s seconds the resident memory, the open files, the Lua heap and the latency\n" ..
      "percentiles of that interval. After the warm-up it checks the targets: memory growth <= 2 MB\n" ..
      "per 10 000 predictions, no growth in open files, p99.9 <= 3 x the median. Exit 0 when they\n" ..
      "hold, 1 when one does not. The C++ API has the same loop (xgrasp::soak, api/xgrasp/soak.h),\n" ..
      "Python too (bench/soak.py, xgrasp.soak).",
    options = predictors.with({
      { "minutes", arg = "N", help = "how long to run", required = true, type = "number", min = 0.01, max = 10080 },
      { "grippers", arg = "LIST", help = "comma-separated names or paths", default = "wsg50,robotiq_3f,delto_dg4f" },
      { "scenes", arg = "N", help = "synthetic test scenes (seeds 5001...)", default = 8, type = "integer", min = 1, max = 1000 },
      { "real", arg = "DIR", help = "real frame folders instead (docs/guide-your-camera.md), as bench predict --real reads them" },
      { "warmup-minutes", arg = "M", help = "not counted in the checks (default: a tenth of --minutes, at most 1)", type = "number", min = 0 },
      { "report-s", arg = "S", help = "seconds between reports", default = 60, type = "number", min = 0.1 },
      { "out", arg = "FILE", help = "also write the reports and the verdict as JSON" },
    }),
  }, argv)
  local predictor = predictors.load(opt)
  local res_mm = predictor:mm_per_px()
  local scenes = {}
  if opt.real then
    scenes = require("real_frames").scenes(opt.real, "bench soak", { size_px = 224, res_mm = res_mm })
  else
    for k = 1, opt.scenes do scenes[k] = xg.scene.synthetic({ seed = 5000 + k, split = "test", res_mm = res_mm }) end
  end
  local atlases = {}
  for _, name in ipairs(cli.list(opt.grippers)) do
    atlases[#atlases + 1] = xg.gripper.load(name):atlas({ res_mm = res_mm })
  end
  if #atlases == 0 then cli.fail("bench soak", "--grippers names no gripper") end
  local options = predictors.options(opt, { top_k = 1 })
  local warmup_s = 60 * (opt.warmup_minutes or math.min(1, opt.minutes / 10))
  if warmup_s >= 60 * opt.minutes then cli.fail("bench soak", "--warmup-minutes must be shorter than --minutes") end
  print(("bench soak: %s, %d %s x %d grippers, %.1f min (warm-up %.1f min), a report every %g s, threads %d"):format(
    predictor:method(), #scenes, opt.real and "real frames" or "scenes", #atlases, opt.minutes, warmup_s / 60,
    opt.report_s, xg.time.threads()))
  print(("%8s %9s %9s %7s %9s %8s %8s %8s %8s %8s"):format("time", "preds", "rss MB", "files", "lua KB",
    "p50 ms", "p90 ms", "p99 ms", "p99.9 ms", "max ms"))
  local after = histogram()  -- every prediction after the warm-up
  local interval = histogram()
  local reports = {}
  local n, base = 0, nil
  local t_start = xg.time.now()
  local t_report = t_start + opt.report_s
  local t_end = t_start + 60 * opt.minutes
  local k = 0
  while true do
    k = k + 1
    local scene = scenes[(k - 1) // #atlases % #scenes + 1]
    local atlas = atlases[(k - 1) % #atlases + 1]
    local t0 = xg.time.now()
    predictor:predict(scene, atlas, options)
    local t1 = xg.time.now()
    n = n + 1
    add(interval, 1000 * (t1 - t0))
    if base then add(after, 1000 * (t1 - t0)) end  -- counted from the first prediction after the baseline
    local warm = t1 - t_start >= warmup_s
    if warm and not base then
      -- The warm-up just ended: the baseline the growth is measured from.
      collectgarbage("collect")
      local rss, files = usage()
      base = { n = n, rss_mb = rss, files = files, lua_kb = collectgarbage("count") }
    end
    if t1 >= t_report or t1 >= t_end then
      local rss, files = usage()
      local r = { elapsed_s = t1 - t_start, predictions = n, rss_mb = rss, open_files = files,
        lua_kb = collectgarbage("count"), p50_ms = quantile(interval, 0.5), p90_ms = quantile(interval, 0.9),
        p99_ms = quantile(interval, 0.99), p999_ms = quantile(interval, 0.999), max_ms = interval.max,
        warm = base ~= nil }
      reports[#reports + 1] = r
      local m = math.floor(r.elapsed_s / 60)
      print(("%5d:%02d %9d %9.1f %7d %9.0f %8.2f %8.2f %8.2f %8.2f %8.2f%s"):format(m, math.floor(r.elapsed_s - 60 * m),
        n, rss, files, r.lua_kb, r.p50_ms, r.p90_ms, r.p99_ms, r.p999_ms, r.max_ms, base and "" or "  (warm-up)"))
      io.stdout:flush()
      interval = histogram()
      t_report = t_report + opt.report_s
      if t1 >= t_end then break end
    end
  end
  collectgarbage("collect")
  local rss, files = usage()
  local counted = n - base.n
  local growth = rss - base.rss_mb
  local per_10k = counted > 0 and growth / counted * 10000 or 0 / 0
  local median, p999 = quantile(after, 0.5), quantile(after, 0.999)
  local verdict = {
    predictions_after_warmup = counted, rss_start_mb = base.rss_mb, rss_end_mb = rss, rss_growth_mb = growth,
    rss_growth_mb_per_10k = per_10k, open_files_start = base.files, open_files_end = files,
    lua_kb_start = base.lua_kb, lua_kb_end = collectgarbage("count"), median_ms = median, p99_ms = quantile(after, 0.99),
    p999_ms = p999, max_ms = after.max, p999_over_median = p999 / median,
  }
  verdict.memory_ok = per_10k <= 2
  verdict.files_ok = files <= base.files
  verdict.tail_ok = p999 <= 3 * median
  print(("after the warm-up: %d predictions; resident %.1f -> %.1f MB (%+.2f MB, %+.2f MB per 10 000 predictions: %s); " ..
    "open files %d -> %d (%s); Lua heap %.0f -> %.0f KB"):format(counted, base.rss_mb, rss, growth, per_10k,
    verdict.memory_ok and "ok, <= 2" or "over 2", base.files, files, verdict.files_ok and "ok" or "grew",
    verdict.lua_kb_start, verdict.lua_kb_end))
  print(("latency: median %.2f ms, p99 %.2f ms, p99.9 %.2f ms (%.2f x the median: %s), max %.2f ms"):format(median,
    verdict.p99_ms, p999, verdict.p999_over_median, verdict.tail_ok and "ok, <= 3" or "over 3", after.max))
  if opt.out then
    xg.json.write(opt.out, { method = predictor:method(), minutes = opt.minutes, warmup_minutes = warmup_s / 60,
      grippers = cli.list(opt.grippers), scenes = #scenes, real = opt.real, threads = xg.time.threads(),
      reports = reports, verdict = verdict })
    print("wrote     " .. opt.out)
  end
  xg.exit((verdict.memory_ok and verdict.files_ok and verdict.tail_ok) and 0 or 1)
end
