-- xgrasp dataset: determinism, shards, resume after kill -9, corruption, bad input.
local H = dofile(xg.home .. "/tests/lua/helpers.lua")
local W = H.work
local common = { "--scenes", "12", "--grippers", "2f-v1,3f-v2", "--seed", "4" }

local function args(out, ...)
  local a = { "dataset", "--out", out }
  for _, x in ipairs(common) do a[#a + 1] = x end
  for _, x in ipairs({ ... }) do a[#a + 1] = x end
  return table.unpack(a)
end

-- A sharded tree also holds its launch records (DIR/shards/: hosts, pids, times), which no two
-- runs share; everything else must be byte for byte the same.
local function same_tree(a, b)
  return os.execute("diff -r -q -x shards " .. H.quote(a) .. " " .. H.quote(b) .. " > /dev/null")
end

-- Two full runs are byte-identical.
H.expect_run(0, "12 to make", args(W .. "/a"))
H.expect_run(0, "12 to make", args(W .. "/b"))
H.expect(same_tree(W .. "/a", W .. "/b"), "two runs with the same seed differ")
-- A rerun has nothing left to do.
H.expect_run(0, "12 already done, 0 to make", args(W .. "/a"))

-- Three shards into one folder equal the single run.
for k = 1, 3 do H.expect_run(0, "owns 4 of 12", args(W .. "/sharded", "--shard", k .. "/3")) end
H.expect(same_tree(W .. "/a", W .. "/sharded"), "merged shards differ from one run")
H.expect_run(0, "every shard ran once and is complete", "dataset", "--inspect", W .. "/sharded")

-- The shard from the launching engine: a Slurm array job's two tasks, then Open MPI's two ranks.
for task = 0, 1 do
  H.with_env({ SLURM_ARRAY_TASK_ID = task, SLURM_ARRAY_TASK_COUNT = 2, SLURM_ARRAY_JOB_ID = 77 }, function()
    H.expect_run(0, ("shard     %d/2 from the Slurm array environment (SLURM_ARRAY_TASK_ID=%d, SLURM_ARRAY_TASK_COUNT=2)"):format(task + 1, task),
      args(W .. "/slurm"))
  end)
end
H.expect(same_tree(W .. "/a", W .. "/slurm"), "Slurm array shards differ from one run")
H.expect(os.execute("test $(ls " .. H.quote(W .. "/slurm/shards") .. " | wc -l) -eq 2"), "expected two launch records")
for rank = 0, 1 do
  H.with_env({ OMPI_COMM_WORLD_RANK = rank, OMPI_COMM_WORLD_SIZE = 2 }, function()
    H.expect_run(0, "from the Open MPI environment", args(W .. "/mpi"))
  end)
end
H.expect(same_tree(W .. "/a", W .. "/mpi"), "MPI shards differ from one run")
-- Slurm arrays numbered from 1 (--array=1-3) map to shards 1..3.
H.with_env({ SLURM_ARRAY_TASK_ID = 3, SLURM_ARRAY_TASK_COUNT = 3, SLURM_ARRAY_TASK_MIN = 1 }, function()
  H.expect_run(0, "shard     3/3 from the Slurm array", args(W .. "/partial"))
end)
-- --inspect names the shards that never ran, with their scene ranges, and fails.
local _, err = H.expect_run(1, "shard 1/3 never ran: 4 scenes 0, 3, ..., 9", "dataset", "--inspect", W .. "/partial")
H.expect(err:find("some shards are missing", 1, true), err)
local out = H.expect_run(1, "shard 2/3 never ran: 4 scenes 1, 4, ..., 10", "dataset", "--inspect", W .. "/partial")
H.expect(not out:find("shard 3/3 never ran", 1, true), out)
-- Duplicates: the same folder filled with 3 and with 2 shards claims scenes twice (a warning:
-- the scenes are the same, so once every shard has run the dataset is whole).
H.expect_run(0, "shard 1/2 owns 6 of 12", args(W .. "/sharded", "--shard", "1/2"))
out = H.expect_run(0, "shard 1/3 claims scenes that shard 1/2 also claims", "dataset", "--inspect", W .. "/sharded")
H.expect(out:find("duplicate", 1, true), out)
-- Two processes given the same shard at the same time.
local quoted = {}
for _, a in ipairs({ args(W .. "/twice", "--shard", "1/2") }) do quoted[#quoted + 1] = H.quote(a) end
local line = H.quote(H.xgrasp) .. " " .. table.concat(quoted, " ") .. " > /dev/null 2>&1"
H.expect(os.execute("(" .. line .. " & " .. line .. " & wait)"), "two concurrent runs of one shard failed")
H.expect_run(0, "owns 6 of 12", args(W .. "/twice", "--shard", "2/2"))
H.expect_run(0, "shard 1/2 ran twice at the same time", "dataset", "--inspect", W .. "/twice")
H.expect(same_tree(W .. "/a", W .. "/twice"), "concurrent runs of one shard gave another tree")
-- Engine variables that are set but wrong are errors naming them, never another shard.
H.with_env({ SLURM_ARRAY_TASK_ID = 2, SLURM_ARRAY_TASK_COUNT = 2 }, function()
  H.expect_run(2, "SLURM_ARRAY_TASK_ID=2 is not one of the 2 tasks", args(W .. "/c"))
end)
H.with_env({ OMPI_COMM_WORLD_RANK = "x", OMPI_COMM_WORLD_SIZE = 2 }, function()
  H.expect_run(2, "OMPI_COMM_WORLD_RANK='x' is not a whole number", args(W .. "/c"))
end)
H.with_env({ WORLD_SIZE = 2 }, function()
  H.expect_run(2, "WORLD_SIZE is set but RANK is not", args(W .. "/c"))
end)

-- kill -9 in the middle, then resume: the same files as the uninterrupted run.
local parts = { H.quote(H.xgrasp) }
for _, a in ipairs({ args(W .. "/killed") }) do parts[#parts + 1] = H.quote(a) end
os.execute("(" .. table.concat(parts, " ") .. " > /dev/null 2>&1 & echo $! > " .. H.quote(W .. "/pid") .. ")")
local pid = io.open(W .. "/pid"):read("l")
local done = 0
for _ = 1, 400 do  -- wait until a few scenes exist (at most ~20 s)
  os.execute("sleep 0.05")
  local p = io.popen("ls " .. H.quote(W .. "/killed/scenes") .. " 2>/dev/null | grep -v tmp | wc -l")
  done = tonumber(p:read("a")) or 0
  p:close()
  if done >= 3 then break end
end
os.execute("kill -9 " .. pid .. " 2>/dev/null; sleep 0.2")
local out = H.expect_run(0, "to make", args(W .. "/killed"))
local already = tonumber(out:match("(%d+) already done"))
H.expect(already and already >= 1 and already < 12, "the kill did not land mid-run: " .. out)
H.expect(same_tree(W .. "/a", W .. "/killed"), "resumed dataset differs from the uninterrupted one")

-- Inspect: counts, positive rates and a sample sheet.
local report = H.expect_run(0, "12 complete, 0 missing", "dataset", "--inspect", W .. "/a", "--sheet", W .. "/sheet.png")
H.expect(report:find("2f%-v1%s+%d+%s+%d+") and report:find("3f%-v2"), report)
local sheet = xg.image.load(W .. "/sheet.png")
H.expect(sheet:width() > 200 and sheet:height() > 200)

-- A corrupt file is detected and named (exit 1).
local victim = W .. "/b/scenes/scene-000005/labels-2f-v1.xgl"
local f = io.open(victim, "r+b")
f:seek("set", 40)
f:write("\255\255\255\255")
f:close()
H.expect_run(1, "scene-000005/labels-2f-v1.xgl: checksum mismatch", "dataset", "--inspect", W .. "/b")

-- Bad input: clear errors, non-zero exit, nothing half-written.
H.expect_run(2, "shard '5/3' must be K/N", args(W .. "/c", "--shard", "5/3"))
H.expect_run(2, "shard '0/2' must be K/N", args(W .. "/c", "--shard", "0/2"))
H.expect_run(1, "unknown gripper 'nope'", "dataset", "--out", W .. "/c", "--scenes", "2", "--grippers", "nope")
H.expect_run(2, "--split must be train or test", args(W .. "/c", "--split", "val"))
H.expect_run(1, "seed = 4, not 5", "dataset", "--out", W .. "/a", "--scenes", "12", "--grippers", "2f-v1,3f-v2", "--seed", "5")
H.expect_run(2, "--scenes is required", "dataset", "--out", W .. "/c")
H.expect(not xg.fs.exists(W .. "/c/scenes/scene-000000"), "a failed run left a scene behind")
-- --physics: MuJoCo outcomes of rule-feasible actions, one file per scene and gripper; resumable,
-- sharded like the scenes, and the same bytes on a rerun (any thread count).
local P = W .. "/phys"
local function phys(...)
  return "dataset", "--out", P, "--scenes", "3", "--grippers", "2f-v1,3f-v2", "--seed", "4", "--no-camera",
    "--physics", "--physics-points", "3", "--threads", "1", ...
end
H.expect_run(0, "physics   4 scene files written, 0 kept", phys("--shard", "1/2"))
H.expect(xg.fs.exists(P .. "/physics/scene-000000-2f-v1.json") and not xg.fs.exists(P .. "/physics/scene-000001-2f-v1.json"),
  "shard 1/2 labels scene 0 only (of 0, 1, 2: scenes 0 and 2)")
H.expect_run(0, "physics   2 scene files written, 4 kept", phys())
local doc = xg.json.read(P .. "/physics/scene-000000-3f-v2.json")
H.expect(doc.format == "xgrasp-physics-labels" and doc.scene == 0 and doc.gripper == "3f-v2" and doc.points_per_scene == 3,
  "physics file header")
H.expect(#doc.trials >= 1 and #doc.trials <= 6, "at most 3 points x 2 actions: " .. #doc.trials)
local rule = xg.label.rule(xg.gripper.load("3f-v2"):atlas({ res_mm = 1.5 }))
local scene0 = xg.scene.load(P .. "/scenes/scene-000000")
local held = 0
for _, t in ipairs(doc.trials) do
  H.expect(t.pick == "best" or t.pick == "random", "pick")
  H.expect(type(t.success) == "boolean" and type(t.outcome) == "string" and t.error == nil, "trial outcome")
  -- Every action tried is one the rule accepts at its point.
  H.expect(rule:check(scene0, t.u, t.v, t.angle_index, t.width_index).passes, "a rule-feasible action")
  if t.success then held = held + 1 end
end
H.expect(doc.held == held, "held count")
local first = assert(io.open(P .. "/physics/scene-000000-3f-v2.json", "rb")):read("a")
os.remove(P .. "/physics/scene-000000-3f-v2.json")
H.expect_run(0, "physics   1 scene files written, 5 kept", phys("--threads", "2"))
H.expect(assert(io.open(P .. "/physics/scene-000000-3f-v2.json", "rb")):read("a") == first, "the same bytes on a rerun")
local ins = H.expect_run(0, "physics   3f-v2", "dataset", "--inspect", P)
H.expect(ins:find("physics   2f%-v1 +3 scene files, %d+ trials, %d+ held"), ins)
print("test_cli_dataset: ok")
