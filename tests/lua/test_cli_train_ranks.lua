-- xgrasp train --arch scene on 2 ranks (Gloo over 127.0.0.1): the same losses and weights as one
-- process with the same global batch, files from rank 0 only, a killed rank named by the other
-- within 60 s, and a resume that continues the same loss history (docs/cluster.md).
local H = dofile(xg.home .. "/tests/lua/helpers.lua")
local C = dofile(xg.home .. "/tests/lua/checks.lua")
local W = H.work

H.expect_run(0, "done", "dataset", "--out", W .. "/data", "--scenes", "9", "--grippers", "2f-v1", "--seed", "3")
local function train_args(out, ...)
  local a = { "train", "--arch", "scene", "--data", W .. "/data", "--out", out, "--batch", "4",
    "--micro-batch", "2", "--seed", "5", "--val-fraction", "0.2" }
  for _, x in ipairs({ ... }) do a[#a + 1] = x end
  return table.unpack(a)
end

-- losses.csv without its last column (seconds): what must match.
local function history(dir)
  local rows = {}
  for line in io.lines(dir .. "/losses.csv") do rows[#rows + 1] = line:gsub(",[^,]*$", "") end
  return rows
end
local function same_history(a, b, what)
  local ha, hb = history(a), history(b)
  C.eq(#hb, #ha, what .. ": epochs")
  for k = 2, #ha do  -- row 1 is the header
    local x, y = {}, {}
    for v in ha[k]:gmatch("[^,]+") do x[#x + 1] = tonumber(v) end
    for v in hb[k]:gmatch("[^,]+") do y[#y + 1] = tonumber(v) end
    for c = 1, #x do
      -- Two ranks add the same two micro-batch gradients in either order (exact); more ranks
      -- would reorder longer sums: 1e-9 is the tolerance docs/cluster.md states for 2.
      H.expect(math.abs(x[c] - y[c]) <= 1e-9 * math.max(1, math.abs(x[c])),
        ("%s: epoch %d column %d: %.17g vs %.17g"):format(what, k - 1, c, x[c], y[c]))
    end
  end
end

-- One process and two ranks, global batch 4 in micro-batches of 2.
H.expect_run(0, "model", train_args(W .. "/one", "--epochs", "3"))
local out = H.expect_run(0, "2 ranks on this machine", train_args(W .. "/two", "--epochs", "3", "--ranks", "2"))
C.contains(out, "all-reduce", "rank 0 reports the all-reduce cost")
same_history(W .. "/one", W .. "/two", "1 rank vs 2 ranks")
H.expect(os.execute("cmp -s " .. H.quote(W .. "/one/weights.pt") .. " " .. H.quote(W .. "/two/weights.pt")),
  "2 ranks trained other weights than 1 rank")
-- Epoch lines once (rank 0), not once per rank.
local _, epochs = out:gsub("epoch   3  loss", "")
C.eq(epochs, 1, "epoch 3 is reported once")

-- Files come from rank 0 alone: started by hand (as torchrun starts them) with rank 1 given
-- another --out, rank 1 leaves nothing there.
local function start_rank(rank, port, outdir, log, ...)
  local parts = { "RANK=" .. rank, "WORLD_SIZE=2", "MASTER_ADDR=127.0.0.1", "MASTER_PORT=" .. port, H.quote(H.xgrasp) }
  for _, a in ipairs({ train_args(outdir, ...) }) do parts[#parts + 1] = H.quote(a) end
  os.execute("(" .. table.concat(parts, " ") .. " > " .. H.quote(log) .. " 2>&1; echo $? > " .. H.quote(log .. ".rc") ..
    ") & echo $! > " .. H.quote(log .. ".pid"))
end
local function wait_rc(log, seconds)
  for _ = 1, seconds * 10 do
    local f = io.open(log .. ".rc")
    if f then
      local rc = tonumber(f:read("l"))
      f:close()
      if rc then return rc end
    end
    os.execute("sleep 0.1")
  end
end
local port = 20000 + tonumber(io.open("/proc/self/stat"):read("l"):match("^(%d+)")) % 20000
start_rank(0, port, W .. "/r0", W .. "/r0.log", "--epochs", "2")
start_rank(1, port, W .. "/r1", W .. "/r1.log", "--epochs", "2")
C.eq(wait_rc(W .. "/r0.log", 240), 0, "rank 0 of the hand-started pair")
C.eq(wait_rc(W .. "/r1.log", 60), 0, "rank 1 of the hand-started pair")
H.expect(xg.fs.exists(W .. "/r0/weights.pt") and xg.fs.exists(W .. "/r0.checkpoint/optimiser.pt"), "rank 0 wrote the model and checkpoint")
H.expect(not xg.fs.exists(W .. "/r1") and not xg.fs.exists(W .. "/r1.checkpoint"), "rank 1 wrote files")
C.lacks(io.open(W .. "/r1.log"):read("a"), "epoch   1", "rank 1 reports nothing")

-- A rank killed mid-run: the other fails within 60 s, naming it; --ranks exits non-zero.
local launcher = W .. "/killed.log"
do
  local parts = { H.quote(H.xgrasp) }
  for _, a in ipairs({ train_args(W .. "/killed", "--epochs", "200", "--ranks", "2") }) do parts[#parts + 1] = H.quote(a) end
  os.execute("(" .. table.concat(parts, " ") .. " > " .. H.quote(launcher) .. " 2>&1; echo $? > " .. H.quote(launcher .. ".rc") ..
    ") & echo $! > " .. H.quote(launcher .. ".pid"))
end
-- Rank 1 is the child whose environment says RANK=1; wait for its first epoch.
local function rank_pid(rank)
  local p = io.popen("for c in $(pgrep -f -- '--out " .. W .. "/killed '); do tr '\\0' '\\n' < /proc/$c/environ 2>/dev/null | grep -qx RANK=" ..
    rank .. " && echo $c; done")
  local pid = p:read("l")
  p:close()
  return pid
end
for _ = 1, 1200 do
  if xg.fs.exists(W .. "/killed.checkpoint/losses.csv") then break end
  os.execute("sleep 0.1")
end
local victim = rank_pid(1)
H.expect(victim, "no rank 1 process found")
local t0 = xg.time.now()
os.execute("kill -9 " .. victim)
local rc = wait_rc(launcher, 60)
H.expect(rc and rc ~= 0, "the launcher did not fail within 60 s of the kill")
local seconds = xg.time.now() - t0
H.expect(seconds < 60, ("the survivor took %.0f s"):format(seconds))
local log = io.open(launcher):read("a")
C.contains(log, "rank 0 of 2: an all-reduce failed: rank 1 is gone", "the survivor names the dead rank")
C.contains(log, "rank 1 was ended by signal 9", "the launcher names the killed rank")

-- Resume: kill a 4-epoch run (every rank) after its first checkpoint, resume, and get the same
-- history as the uninterrupted run.
H.expect_run(0, "model", train_args(W .. "/full", "--epochs", "4", "--ranks", "2"))
local resumed = W .. "/resumed.log"
do
  local parts = { H.quote(H.xgrasp) }
  for _, a in ipairs({ train_args(W .. "/resumed", "--epochs", "4", "--ranks", "2") }) do parts[#parts + 1] = H.quote(a) end
  os.execute("(" .. table.concat(parts, " ") .. " > " .. H.quote(resumed) .. " 2>&1) & echo $! > " .. H.quote(resumed .. ".pid"))
end
for _ = 1, 1200 do
  if xg.fs.exists(W .. "/resumed.checkpoint/losses.csv") then break end
  os.execute("sleep 0.1")
end
local lpid = io.open(resumed .. ".pid"):read("l")
-- The launcher's children die with it (they are started with a parent-death signal).
os.execute("pkill -9 -P " .. lpid .. "; kill -9 " .. lpid .. " 2>/dev/null; pkill -9 -f -- '--out " .. W .. "/resumed ' ; sleep 0.5")
H.expect(not xg.fs.exists(W .. "/resumed/weights.pt"), "the interrupted run finished before the kill")
out = H.expect_run(0, "model", train_args(W .. "/resumed", "--epochs", "4", "--ranks", "2", "--resume"))
same_history(W .. "/full", W .. "/resumed", "resumed vs uninterrupted")

-- Bad set-ups are clear errors.
H.expect_run(1, "2 ranks need at least as many micro-batches per step", train_args(W .. "/bad", "--epochs", "1", "--ranks", "2", "--micro-batch", "4"))
H.expect_run(2, "are for --arch scene", "train", "--data", W .. "/data", "--out", W .. "/bad", "--ranks", "2")
H.with_env({ WORLD_SIZE = 2, RANK = 0, MASTER_PORT = 1 }, function()
  H.expect_run(2, "cannot run under a launcher", train_args(W .. "/bad", "--ranks", "2"))
end)
H.with_env({ WORLD_SIZE = 2, RANK = 5 }, function()
  H.expect_run(1, "RANK=5 must be below WORLD_SIZE=2", train_args(W .. "/bad", "--epochs", "1"))
end)
print("test_cli_train_ranks: ok")
