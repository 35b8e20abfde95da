-- The default predictor (search, the shipped scene network) on a small fixed held-out set: test
-- objects, the seven novel grippers. Every prediction is checked with the decision rule on the
-- ground truth. On the canonical view at least 90 % must pass and at least 3 times what an
-- action drawn at random at the same points would; on the camera view (noisy perspective RGB-D
-- through the cloud pipeline) at least 75 % (it measures lower: docs/results/search/). The full
-- evaluation is `xgrasp evaluate --views canonical,camera --scenes 300 --seed 20000`.
local H = dofile(xg.home .. "/tests/lua/helpers.lua")
local gates = { { view = "canonical", min = "0.9", over_chance = "3" }, { view = "camera", min = "0.75", over_chance = "2" } }
for _, gate in ipairs(gates) do
  local report_path = H.work .. "/gate-" .. gate.view .. ".json"
  local out = H.expect_run(0, "overall", "evaluate", "--views", gate.view, "--scenes", "20", "--seed", "500",
    "--no-bound", "--min-success", gate.min, "--min-over-chance", gate.over_chance, "--out", report_path)
  print(out)
  local r = xg.json.read(report_path)
  local n = 0
  for name, g in pairs(r.views[gate.view].grippers) do
    n = n + 1
    H.expect(g.n == 20, name .. ": 20 grasps")
  end
  H.expect(n == 7, "seven novel grippers evaluated")
  print(("quality gate %s: success %.1f%%, chance %.1f%%"):format(gate.view, 100 * r.views[gate.view].overall,
    100 * r.views[gate.view].chance))
end
