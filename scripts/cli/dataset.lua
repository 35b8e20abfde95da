-- Generate the XG-Dataset (synthetic scenes relabelled for several grippers) or inspect one
local cli = require("cli")
local progress = require("progress")

local opt = cli.parse({
  command = "dataset",
  usage = "--out DIR --scenes N --grippers LIST [--seed S] [--split train|test] [--shard K/N]\n" ..
    "       xgrasp dataset --inspect DIR [--sheet FILE.png]",
  summary = "Renders synthetic scenes (procedural objects at rest on a table, top-down and through a\n" ..
    "noisy RGB-D camera) and labels grasp points around the objects with the decision rule for\n" ..
    "each gripper. Scene k depends only on (split, seed, k): runs are byte-identical, shards merge,\n" ..
    "and an interrupted run resumes where it stopped. Format: docs/dataset-format.md.",
  options = {
    { "out", arg = "DIR", help = "dataset folder (created; reused when the parameters match)" },
    { "scenes", arg = "N", help = "scenes in the whole dataset", type = "integer", min = 1, max = 999999 },
    { "grippers", arg = "LIST", help = "comma-separated gripper names or paths",
      default = "2f-v1,3f-v1,3f-v2,4f-v1,4f-v2" },
    { "seed", arg = "S", help = "dataset seed", default = 0, type = "integer", min = 0 },
    { "split", arg = "NAME", help = "object set: train or test", default = "train" },
    { "shard", arg = "K/N", help = "generate only scenes k with k % N == K - 1 (default: the Slurm array, MPI or torchrun shard, else 1/1; docs/cluster.md)" },
    { "max-objects", arg = "N", help = "objects per scene at most", default = 3, type = "integer", min = 1, max = 20 },
    { "stride-px", arg = "PX", help = "grasp point grid spacing", default = 3, type = "integer", min = 1, max = 64 },
    { "margin-px", arg = "PX", help = "grasp points this far around objects", default = 12, type = "integer", min = 0, max = 200 },
    { "no-camera", help = "skip the perspective RGB-D view", flag = true },
    { "realism", help = "draw table, bin, object and light appearance, walls, clutter beyond the canvas, sensor models (shadows, flying pixels, holes, quantisation, misregistration), camera heights 0.4-1.2 m, tilts to 45 degrees and common intrinsics per scene (SceneRealism, core/scene/synthetic.h)", flag = true },
    { "physics", help = "also try rule-feasible actions in MuJoCo: per scene and gripper --physics-points grasp points, two actions each (the rule's best and a random feasible one), their outcomes in DIR/physics/ (resumable and sharded like the scenes; docs/dataset-format.md)", flag = true },
    { "physics-points", arg = "N", help = "with --physics: grasp points per scene and gripper", default = 8, type = "integer", min = 1, max = 1000 },
    { "threads", arg = "N", help = "with --physics: trial threads (0 = all cores)", default = 0, type = "integer", min = 0, max = 1024 },
    { "inspect", arg = "DIR", help = "print statistics of an existing dataset and verify its checksums" },
    { "sheet", arg = "FILE", help = "with --inspect: write a sample sheet PNG" },
    { "max-scenes", arg = "N", help = "with --inspect: read at most N scenes", type = "integer", min = 1 },
  },
}, arg)

local function inspect(dir)
  local r = xg.dataset.inspect(dir, opt.max_scenes)
  print(("dataset   %s: %s split, %d scenes (%d complete, %d missing)"):format(dir, r.split, r.scenes, r.complete, r.missing))
  print(("objects   %d simple, %d complex"):format(r.simple_objects, r.complex_objects))
  local fams = {}
  for f, n in pairs(r.families) do fams[#fams + 1] = ("%s %d"):format(f, n) end
  table.sort(fams)
  print("families  " .. table.concat(fams, ", "))
  local names = {}
  for name in pairs(r.grippers) do names[#names + 1] = name end
  table.sort(names)
  print(("%-16s %9s %9s %9s %10s  q histogram (0.0-0.1 ... 0.9-1.0)"):format("gripper", "points", "positive", "pos rate", "act rate"))
  for _, name in ipairs(names) do
    local g = r.grippers[name]
    local pos = g.points > 0 and g.points_feasible / g.points or 0
    local act = g.actions > 0 and g.actions_feasible / g.actions or 0
    print(("%-16s %9d %9d %8.1f%% %9.2f%%  %s"):format(name, g.points, g.points_feasible, 100 * pos, 100 * act,
      table.concat(g.q_histogram, " ")))
  end
  local phys = require("dataset_physics").summary(dir)
  local phys_names = {}
  for name in pairs(phys) do phys_names[#phys_names + 1] = name end
  table.sort(phys_names)
  for _, name in ipairs(phys_names) do
    local p = phys[name]
    print(("physics   %-12s %d scene files, %d trials, %d held (%.1f%%)%s"):format(name, p.files, p.trials, p.held,
      p.trials > 0 and 100 * p.held / p.trials or 0, p.errors > 0 and (", %d scenes could not be rebuilt"):format(p.errors) or ""))
  end
  if opt.sheet then
    xg.viz.dataset_sheet(dir, { scenes = 4 }):save(opt.sheet)
    print("sheet     " .. opt.sheet)
  end
  local whole = true
  if r.shard_runs > 0 then
    local bad = 0
    for _, s in ipairs(r.shards) do
      print(("shards    %-10s %s"):format(s.kind, s.detail))
      if s.kind ~= "duplicate" then bad = bad + 1 end
    end
    if #r.shards == 0 then print(("shards    %d launch records, every shard ran once and is complete"):format(r.shard_runs)) end
    whole = bad == 0
  end
  if #r.problems > 0 then
    for _, p in ipairs(r.problems) do io.stderr:write("corrupt   " .. p .. "\n") end
    xg.exit(1)
  end
  if not whole then
    io.stderr:write("dataset: " .. dir .. ": some shards are missing or incomplete (see 'shards' above)\n")
    xg.exit(1)
  end
end

if opt.inspect then
  inspect(opt.inspect)
  xg.exit(0)
end
if not opt.out then cli.fail("dataset", "--out is required (or --inspect DIR)") end
if not opt.scenes then cli.fail("dataset", "--scenes is required") end
if opt.split ~= "train" and opt.split ~= "test" then cli.fail("dataset", ("--split must be train or test, got '%s'"):format(opt.split)) end
-- The shard: --shard, else the launching engine's (Slurm array, MPI, torchrun), else all scenes.
local k, n, launch
if opt.shard then
  local ok
  ok, k, n = pcall(xg.dataset.shard, opt.shard)
  if not ok then cli.fail("dataset", tostring(k)) end
  launch = { engine = "--shard", source = "--shard " .. opt.shard }
else
  local ok, env = pcall(xg.dataset.shard_from_env)
  if not ok then cli.fail("dataset", tostring(env)) end
  if env then
    k, n, launch = env.shard, env.count, env
    print(("shard     %d/%d from the %s environment (%s)"):format(k, n, env.engine, env.source))
  else
    k, n = 1, 1
  end
end

local ds = xg.dataset.create({ out = opt.out, split = opt.split, seed = opt.seed, scenes = opt.scenes,
  grippers = cli.list(opt.grippers), max_objects = opt.max_objects, stride_px = opt.stride_px,
  margin_px = opt.margin_px, camera = not opt.no_camera, realism = opt.realism or false })

local mine, todo = 0, {}
for s = 0, opt.scenes - 1 do
  if s % n == k - 1 then
    mine = mine + 1
    if not ds:complete(s) then todo[#todo + 1] = s end
  end
end
print(("dataset   %s: shard %d/%d owns %d of %d scenes, %d already done, %d to make"):format(
  opt.out, k, n, mine, opt.scenes, mine - #todo, #todo))
-- A sharded launch keeps a record in DIR/shards/ (what --inspect needs to name missing and
-- duplicate shards); an unsharded run has nothing to tell apart.
local recorded = n > 1 or (launch and launch.engine ~= "--shard")
if recorded then
  ds:begin_shard({ shard = k, count = n, engine = launch.engine, source = launch.source,
    launch = launch.launch, owned = mine })
end
local bar = progress.new(#todo, "scenes", "scenes")
for made, s in ipairs(todo) do
  ds:write(s)
  if recorded then ds:shard_progress(made) end
  bar:step()
end
local seconds = bar:finish()
print(("done      %d scenes in %.1f s; inspect with: xgrasp dataset --inspect %s"):format(#todo, seconds, opt.out))
-- Physics: this shard's scenes (all complete now), each gripper's file unless already there.
if opt.physics then
  local physics = require("dataset_physics")
  local mine_list = {}
  for s = 0, opt.scenes - 1 do
    if s % n == k - 1 then mine_list[#mine_list + 1] = s end
  end
  local gl = {}
  for _, name in ipairs(cli.list(opt.grippers)) do
    local g = xg.gripper.load(name)
    gl[#gl + 1] = { name = g:name(), gripper = g, rule = xg.label.rule(g:atlas({ res_mm = 1.5 })) }
  end
  local pbar = progress.new(#mine_list * #gl, "physics", "scene files")
  local wrote, kept = physics.label(opt.out, mine_list, gl, { points = opt.physics_points, seed = opt.seed,
    threads = opt.threads }, pbar)
  local pseconds = pbar:finish()
  print(("physics   %d scene files written, %d kept from an earlier run, in %.1f s (%s/physics/)"):format(wrote, kept,
    pseconds, opt.out))
end
if recorded then ds:shard_progress(#todo, true) end
