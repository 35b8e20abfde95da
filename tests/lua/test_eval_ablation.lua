-- `xgrasp eval --table 4|5|6` (the training ablations) on a tiny budget: every row trains its own
-- model with its options for each seed, is evaluated with the rule, rows with the same options
-- share a model, a rerun reuses what is done, the AWP on crops still runs, and bad options fail
-- clearly.
local H = dofile(xg.home .. "/tests/lua/helpers.lua")

for _, t in ipairs({ "4", "5", "6" }) do H.expect_run(0, "--train-scenes", "eval", "--table", t, "--help") end
H.expect_run(2, "--rows: unknown row 'all5' (available: 2f_base, 2f, 2f_3f, all)", "eval", "--table", "4",
  "--rows", "all5", "--out", H.work .. "/x")

local work = H.work .. "/ablation"
local common = { "--work", work, "--train-scenes", "4", "--epochs", "1", "--points-per-scene", "2",
  "--scenes", "2", "--seeds", "1", "--grippers", "wsg50,dh3" }
H.expect_run(2, "--seeds: 'x' is not a seed", "eval", "--table", "4", "--seeds", "1,x", "--out", H.work .. "/x")
local function run(t, rows, out)
  local args = { "eval", "--table", t, "--rows", rows, "--out", out }
  for _, a in ipairs(common) do args[#args + 1] = a end
  return H.expect_run(0, "| wsg50 | dh3 |", table.unpack(args))
end

local out4 = H.work .. "/t4"
local md = run("4", "2f_base,all", out4)
H.expect(md:find("2f, base grasps only", 1, true) and md:find("all five", 1, true), md)
local r = xg.json.read(out4 .. "/results.json")
for _, row in ipairs({ "2f_base", "all" }) do
  for _, g in ipairs({ "wsg50", "dh3" }) do
    local e = r[row] and r[row][g]
    H.expect(type(e) == "table" and e.n == 2 and e.sr >= 0 and e.sr <= 1 and e.point_ok >= 0,
      ("results.json %s/%s"):format(row, g))
  end
end
local runs = xg.json.read(out4 .. "/runs.json")
H.expect(runs.awp_fusion == "aligned" and runs.pick == "window", "the aligned AWP, judged as predict picks")
local defaults = require("predictors").awp_defaults
H.expect(runs.points == defaults.points and runs.rank == defaults.rank and runs.heat_blur_px == defaults.heat_blur_px,
  "the aligned AWP, with predict's points, rank and heat blur")
local function model_of(rs, row) return work .. "/" .. rs.rows[row].runs[1].model end
local base = xg.model.load(model_of(runs, "2f_base")):meta()
H.expect(#base.training_grippers == 1 and base.training_grippers[1] == "2f-v1", "2f_base trains on 2f-v1 only")
H.expect(base.notes:find("labels base", 1, true) and base.awp_fusion == "aligned", base.notes)
H.expect(#xg.model.load(model_of(runs, "all")):meta().training_grippers == 5, "all trains on five grippers")
H.expect(xg.fs.exists(out4 .. "/table4.md") and xg.fs.exists(out4 .. "/success_by_gripper.png"), "outputs")

-- Table 5's "both" and Table 6's "listwise" are the same recipe as Table 4's "all": one model,
-- evaluated once; the rerun gives the same numbers.
local out6 = H.work .. "/t6"
run("6", "listwise,regression", out6)
local r6 = xg.json.read(out6 .. "/results.json")
local runs6 = xg.json.read(out6 .. "/runs.json")
H.expect(model_of(runs6, "listwise") == model_of(runs, "all"), "listwise and all share a model folder")
for _, g in ipairs({ "wsg50", "dh3" }) do
  H.expect(r6.listwise[g].sr == r.all[g].sr, "shared model, same result")
end
H.expect(xg.model.load(model_of(runs6, "regression")):meta().notes:find("AWP loss regression", 1, true), "regression")
local again = H.expect_run(0, "wrote", "eval", "--table", "6", "--rows", "listwise,regression", "--out", out6,
  table.unpack(common))
local r6b = xg.json.read(out6 .. "/results.json")
for _, row in ipairs({ "listwise", "regression" }) do
  for _, g in ipairs({ "wsg50", "dh3" }) do H.expect(r6b[row][g].sr == r6[row][g].sr, "rerun reuses") end
end
H.expect(not again:find("epoch 1", 1, true), "a rerun trains nothing")

-- Two seeds: a model each, the row's figure their mean, the average with its sd over seeds.
local out2 = H.work .. "/t4seeds"
local args2 = { "eval", "--table", "4", "--rows", "2f", "--out", out2 }
for _, a in ipairs(common) do args2[#args2 + 1] = a end
for k, a in ipairs(args2) do if a == "--seeds" then args2[k + 1] = "1,2" end end
local md2 = H.expect_run(0, "±", table.unpack(args2))
local runs2 = xg.json.read(out2 .. "/runs.json")
H.expect(#runs2.rows["2f"].runs == 2 and runs2.rows["2f"].runs[1].model ~= runs2.rows["2f"].runs[2].model, "a model per seed")
local r2 = xg.json.read(out2 .. "/results.json")["2f"].wsg50
H.expect(#r2.per_seed == 2 and math.abs(r2.sr - (r2.per_seed[1] + r2.per_seed[2]) / 2) < 1e-9 and r2.n == 4, "mean over seeds")
H.expect(md2:find("training seeds 1, 2", 1, true), md2)

-- The AWP on crops (the committed tables' --awp-fusion add) still trains and is judged with its
-- own settings; Table 6's listwise row is the aligned AWP's alone.
local outa = H.work .. "/t6add"
local argsa = { "eval", "--table", "6", "--rows", "triplet,listwise", "--awp-fusion", "add", "--out", outa }
for _, a in ipairs(common) do argsa[#argsa + 1] = a end
local mda = H.expect_run(0, "triplet, quality-aware anchor", table.unpack(argsa))
H.expect(not mda:find("listwise softmax", 1, true), "no listwise row for the AWP on crops")
local runsa = xg.json.read(outa .. "/runs.json")
H.expect(runsa.pick == "nearest" and runsa.width_margin == 1, "the committed tables' pick")
H.expect(runsa.points == 1 and runsa.rank == "score" and runsa.heat_blur_px == 0, "the committed tables' one point")
H.expect(xg.model.load(model_of(runsa, "triplet")):meta().awp_fusion == "add", "additive AWP")

-- Another gripper list is another evaluation, not the cached one.
local other = H.work .. "/t6b"
local args = { "eval", "--table", "6", "--rows", "triplet", "--out", other }
for _, a in ipairs(common) do args[#args + 1] = a end
args[#args] = "wsg50"  -- --grippers wsg50 (the last of `common`)
H.expect_run(0, "| wsg50 |", table.unpack(args))
local r6c = xg.json.read(other .. "/results.json")
H.expect(r6c.triplet.wsg50 and r6c.triplet.dh3 == nil, "evaluated on the grippers asked for")

local out5 = H.work .. "/t5"
run("5", "mask", out5)
H.expect(xg.model.load(model_of(xg.json.read(out5 .. "/runs.json"), "mask")):meta().gripper_channels == "mask", "mask")
print("ok")
