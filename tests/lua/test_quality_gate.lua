-- The shipped model on a small fixed held-out set: test objects, the seven novel grippers.
-- Every prediction is checked with the decision rule on the ground truth; at least 80 % must
-- pass, and the model must choose feasible grasps far more often than an action drawn at random
-- at the same points would (recorded in the test log). The full evaluation is `xgrasp evaluate`;
-- docs/model.md has the shipped model on larger held-out sets, where it does less well.
local H = dofile(xg.home .. "/tests/lua/helpers.lua")
local report_path = H.work .. "/gate.json"
local out = H.expect_run(0, "overall", "evaluate", "--scenes", "8", "--seed", "500",
  "--min-success", "0.8", "--min-over-chance", "2", "--out", report_path)
print(out)
local r = xg.json.read(report_path)
H.expect(#r.grippers == 7, "seven novel grippers evaluated")
for _, g in ipairs(r.grippers) do
  H.expect(g.grasps == 8, g.name .. ": 8 grasps")
  H.expect(g.point_ok >= 0.5, ("%s: the GPP found a graspable point in only %.0f%% of scenes"):format(
    g.name, 100 * g.point_ok))
end
print(("quality gate: success %.1f%%, chance %.1f%%"):format(100 * r.success, 100 * r.chance))
