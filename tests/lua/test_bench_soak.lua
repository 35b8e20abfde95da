-- xgrasp bench soak for a few seconds: a report row per interval with counts that go up, the
-- resident memory and the open files, a verdict that follows from its figures and sets the exit
-- status, usage errors. No timed assertion (the soak's figures are docs/results/robot-loop/).
local H = dofile(xg.home .. "/tests/lua/helpers.lua")
local C = dofile(xg.home .. "/tests/lua/checks.lua")
local W = H.work

-- A warm-up of several report intervals: the first prediction (cold caches, a loaded machine) can
-- take most of a second, and the first report must still fall inside it.
local code, out, err = H.run("bench", "soak", "--minutes", "0.06", "--warmup-minutes", "0.03", "--report-s", "0.5",
  "--grippers", "wsg50,robotiq_3f", "--scenes", "2", "--out", W .. "/soak.json")
H.expect(code == 0 or code == 1, ("exit %s\n%s%s"):format(tostring(code), out, err))
C.contains(out, "p99.9 ms", "the header")
C.contains(out, "after the warm-up:", "the verdict line")
local got = xg.json.read(W .. "/soak.json")
H.expect(#got.reports >= 3, "reports: " .. #got.reports)
local last = 0
for _, r in ipairs(got.reports) do
  H.expect(r.predictions > last, "predictions count on")
  last = r.predictions
  H.expect(r.rss_mb > 1 and r.open_files >= 3, ("rss %s MB, files %s"):format(r.rss_mb, r.open_files))
  H.expect(r.p50_ms > 0 and r.p50_ms <= r.p90_ms and r.p90_ms <= r.p99_ms and r.p99_ms <= r.p999_ms and
    r.p999_ms <= r.max_ms, "percentiles in order")
end
H.expect(not got.reports[1].warm and got.reports[#got.reports].warm, "the first report is in the warm-up, the last after")
local v = got.verdict
C.eq(v.memory_ok, v.rss_growth_mb_per_10k <= 2, "memory verdict")
C.eq(v.files_ok, v.open_files_end <= v.open_files_start, "files verdict")
C.eq(v.tail_ok, v.p999_ms <= 3 * v.median_ms, "tail verdict")
C.eq(code, (v.memory_ok and v.files_ok and v.tail_ok) and 0 or 1, "exit status is the verdict")
H.expect(v.predictions_after_warmup > 0 and v.predictions_after_warmup < last, "some predictions after the warm-up")

H.expect_run(2, "--minutes is required", "bench", "soak")
H.expect_run(2, "--warmup-minutes must be shorter than --minutes", "bench", "soak", "--minutes", "0.1",
  "--warmup-minutes", "0.2")
H.expect_run(1, "unknown gripper", "bench", "soak", "--minutes", "0.01", "--grippers", "no-such-gripper")
