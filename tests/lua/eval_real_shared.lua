-- `xgrasp eval --real` on the real frames beside the source tree (../shared/real, or
-- $XGRASP_REAL_DIR): fails when a method's rule passes over the seven novel grippers fall below
-- its floor. Exits 77 (ctest: skipped) when the folder is absent. Registered by hand in
-- tests/CMakeLists.txt (not a test_*.lua: it may skip).
local H = dofile(xg.home .. "/tests/lua/helpers.lua")

-- The floors, in one place: the pass rate (over every frame x the seven novel grippers) below
-- which this test fails. Measured on ../shared/real (3 frames: arc-bin-cam0, arc-bin-cam1,
-- arc-shelf; 21 trials per method) with the shipped models on 2026-12-24, when `eval --real`
-- was first built (issue 31, item 1):
--   truth (the decision rule on the frames' own masks, the reference)  76.2 % (16 of 21; unseen space
--     reaching the canvas edge is an obstacle for it too, which leaves arc-shelf few grasps)
--   search (the default predictor)                                      28.6 % (6 of 21)
--   (awp 4.8 %, analytic_pcl 14.3 %: no floor)
-- and on 2026-12-25, with the height segmentation's levels raised by the support's measured
-- unevenness (core/search/search.h, height_levels): search 33.3 % (7 of 21), the rest unchanged;
-- and later that day, with the surfaces between a camera's pixels closed
-- (SceneFromCloudOptions::fill_surfaces): search 42.9 % (9 of 21), analytic_pcl 23.8 %.
-- and later still, with the height segmentation's clearance (PredictorOptions::geometry_grow_px
-- 3): search 52.4 % (11 of 21), its ECE 0.29 through the geometry calibration;
-- and on 2026-12-25, with R3 held on each target grown as well as shrunk (SearchOptions::
-- grown_contact): search 57.1 % (12 of 21), ECE 0.26; the same with the lift ranking and the
-- fallback threshold at 0.97, and then for all three training seeds of the scene network.
-- Each floor is the measured rate less a margin of 3 trials (14 points), at least 0. Raise them
-- as the work on real frames lands (the goal: search >= 90 %, within 5 points of truth).
local FLOORS = {
  truth = 0.62,
  search = 0.42,
}
-- The search's calibration error on these frames may not rise above this (0.42 with the learned
-- map times the agreement, 0.29 with the geometry calibration, 0.26 with grown_contact).
local SEARCH_ECE_CEILING = 0.36

local dir = os.getenv("XGRASP_REAL_DIR")
if not dir or dir == "" then dir = xg.home .. "/../shared/real" end
if not xg.fs.exists(dir) then
  print(("eval_real_shared: skipped, no real frames at '%s'"):format(dir))
  xg.exit(77)
end

local floors = {}
for _, name in ipairs({ "truth", "search" }) do floors[#floors + 1] = ("%s=%.4f"):format(name, FLOORS[name]) end
local out = H.work .. "/real"
local code, text, err = H.run("eval", "--real", dir, "--out", out, "--no-overlays", "--min-passes",
  table.concat(floors, ","))
io.write(text)
H.expect(code == 0, ("eval --real %s: exit %s (a floor missed?)\n%s"):format(dir, tostring(code), err))

local r = xg.json.read(out .. "/report.json")
H.expect(#r.frames >= 1 and #r.grippers == 7, "report: frames and the seven novel grippers")
for _, fr in ipairs(r.frames) do
  H.expect(fr.objects_scene >= 1, ("frame %s: no ground-truth object in the scene"):format(fr.name))
end
for _, t in ipairs(r.trials) do
  H.expect(t.error == nil, ("%s / %s / %s raised: %s"):format(t.frame, t.gripper, t.method, tostring(t.error)))
end
for name, floor in pairs(FLOORS) do
  local got = r.results[name].overall.pass_rate
  H.expect(got >= floor, ("%s passes %.1f %%, below its floor %.1f %%"):format(name, 100 * got, 100 * floor))
end
local ece = r.results.search.overall.ece
H.expect(ece <= SEARCH_ECE_CEILING, ("search ECE %.3f above its ceiling %.2f"):format(ece, SEARCH_ECE_CEILING))
print("eval_real_shared: ok")
