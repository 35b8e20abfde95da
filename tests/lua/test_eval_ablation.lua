-- `xgrasp eval --table 4|5|6` (the training ablations) on a tiny budget: every row trains its own
-- model with its options, is evaluated with the rule, rows with the same options share a model,
-- a rerun reuses what is done, and bad options fail clearly.
local H = dofile(xg.home .. "/tests/lua/helpers.lua")

for _, t in ipairs({ "4", "5", "6" }) do H.expect_run(0, "--train-scenes", "eval", "--table", t, "--help") end
H.expect_run(2, "--rows: unknown row 'all5' (available: 2f_base, 2f, 2f_3f, all)", "eval", "--table", "4",
  "--rows", "all5", "--out", H.work .. "/x")

local work = H.work .. "/ablation"
local common = { "--work", work, "--train-scenes", "4", "--epochs", "1", "--points-per-scene", "2",
  "--scenes", "2", "--grippers", "wsg50,dh3" }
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
local base = xg.model.load(work .. "/" .. runs.rows["2f_base"].model):meta()
H.expect(#base.training_grippers == 1 and base.training_grippers[1] == "2f-v1", "2f_base trains on 2f-v1 only")
H.expect(base.notes:find("labels base", 1, true), base.notes)
H.expect(#xg.model.load(work .. "/" .. runs.rows.all.model):meta().training_grippers == 5, "all trains on five grippers")
H.expect(xg.fs.exists(out4 .. "/table4.md") and xg.fs.exists(out4 .. "/success_by_gripper.png"), "outputs")

-- Table 5's "both" and Table 6's "triplet" are the same recipe as Table 4's "all": one model,
-- evaluated once; the rerun gives the same numbers.
local out6 = H.work .. "/t6"
run("6", "triplet,regression", out6)
local r6 = xg.json.read(out6 .. "/results.json")
local runs6 = xg.json.read(out6 .. "/runs.json")
H.expect(runs6.rows.triplet.model == runs.rows.all.model, "triplet and all share a model folder")
for _, g in ipairs({ "wsg50", "dh3" }) do
  H.expect(r6.triplet[g].sr == r.all[g].sr, "shared model, same result")
end
H.expect(xg.model.load(work .. "/" .. runs6.rows.regression.model):meta().notes:find("AWP loss regression", 1, true), "regression")
local again = H.expect_run(0, "wrote", "eval", "--table", "6", "--rows", "triplet,regression", "--out", out6,
  table.unpack(common))
local r6b = xg.json.read(out6 .. "/results.json")
for _, row in ipairs({ "triplet", "regression" }) do
  for _, g in ipairs({ "wsg50", "dh3" }) do H.expect(r6b[row][g].sr == r6[row][g].sr, "rerun reuses") end
end
H.expect(not again:find("epoch 1", 1, true), "a rerun trains nothing")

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
H.expect(xg.model.load(work .. "/" .. xg.json.read(out5 .. "/runs.json").rows.mask.model):meta().gripper_channels == "mask", "mask")
print("ok")
