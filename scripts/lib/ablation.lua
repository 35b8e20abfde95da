-- ablation: the training ablations of the evaluation (Tables 4, 5 and 6), one shared runner.
--
--   local ablation = require("ablation")
--   ablation.run(argv, {
--     number = 4, title = "...", what = "training-set composition",
--     rows = { { key = "all5", label = "all five", train = { grippers = {...}, labels = ... } }, ... },
--   })
--
-- Every row trains a model on the same dataset with the same scaled budget (--epochs passes,
-- --points-per-scene AWP points per scene and gripper, one torch thread by default) for each of
-- --seeds, differing only in its `train` options (xg.model.train: grippers, labels,
-- gripper_channels, awp_loss), then predicts one grasp per held-out test scene and novel
-- gripper, judged by the decision rule against the ground-truth masks, as Table 1 does for
-- XGrasp. A row's figure is the mean over its seeds, with their standard deviation.
-- --awp-fusion says which AWP: aligned (the shipped one, by default) or add (the committed
-- tables of the additive AWP, seed 1, docs/results/table<N>-additive/). A row whose `only`
-- names another fusion is left out.
--
-- Resumable: the dataset (WORK/data) is written scene by scene, each row's model
-- (WORK/models/<key>) continues from its checkpoint, and a row whose evaluation with the same
-- scenes, seed, width margin and grippers is recorded
-- (WORK/models/<key>/eval-<scenes>-<seed>-m<margin>-<grippers>.json) is not evaluated again.
-- Rows with the same `train` options (the default recipe appears in all three tables) share one model folder.
local cli = require("cli")
local progress = require("progress")

local M = {}

M.TRAINING = { "2f-v1", "3f-v1", "3f-v2", "4f-v1", "4f-v2" }
M.NOVEL = { "wsg50", "franka", "robotiq_3f", "barrett", "kinova_kg3", "delto_dg3f", "dh3" }

-- How the committed tables of the AWP on crops were judged: one GPP point, ranked by score, from
-- the heatmap itself. The aligned AWP is judged with predict's settings (predictors.awp_defaults).
M.ADDITIVE_PREDICT = { points = 1, rank = "score", heat_blur_px = 0 }

local function mean(xs)
  local s = 0
  for _, x in ipairs(xs) do s = s + x end
  return #xs > 0 and s / #xs or 0 / 0
end

-- The AWP loss a row trains with: its own, or the fusion's default.
function M.row_loss(train, fusion)
  return train.awp_loss or (fusion == "aligned" and "listwise" or "triplet")
end

-- The folder name of a training configuration: the same options give the same folder. The
-- additive AWP's seed-1 models keep the names of the committed tables' work folders.
function M.model_key(train, fusion, seed)
  fusion, seed = fusion or "add", seed or 1
  local g = train.grippers and table.concat(train.grippers, "+") or "all"
  local key = ("%s_%s_%s_%s"):format(g, train.labels or "relabelled", train.gripper_channels or "both",
    M.row_loss(train, fusion))
  if fusion == "add" and seed == 1 then return key end
  return ("%s_%s_s%d"):format(key, fusion, seed)
end

local function ensure_dataset(dir, opt)
  local ds = xg.dataset.create({ out = dir, split = "train", seed = opt.data_seed,
    scenes = opt.train_scenes, grippers = M.TRAINING, camera = false })
  local todo = {}
  for s = 0, opt.train_scenes - 1 do
    if not ds:complete(s) then todo[#todo + 1] = s end
  end
  if #todo > 0 then
    print(("dataset   %s: %d of %d scenes to make"):format(dir, #todo, opt.train_scenes))
    local bar = progress.new(#todo, "dataset", "scenes")
    for _, s in ipairs(todo) do
      ds:write(s)
      bar:step()
    end
    bar:finish()
  end
end

local function train_row(dir, data, row, opt, seed)
  if xg.fs.exists(dir .. "/model.json") then return end
  local cfg = { data = data, out = dir, epochs = opt.epochs, points_per_scene = opt.points_per_scene,
    seed = seed, threads = opt.threads, resume = true, max_scenes = -1 }
  cfg.awp_overlap = opt.awp_fusion == "overlap"
  cfg.awp_aligned = opt.awp_fusion == "aligned"
  for k, v in pairs(row.train) do cfg[k] = v end
  cfg.awp_loss = M.row_loss(row.train, opt.awp_fusion)
  cfg.progress, cfg.epoch = progress.training(
    function(p) return ("gpp %.4f awp %.4f"):format(p.gpp_loss, p.awp_loss) end,
    function(e)
      return ("%-12s seed %d epoch %d  gpp %.4f / %.4f  awp %.4f / %.4f  %.0f s"):format(row.key,
        seed, e.epoch, e.gpp_train, e.gpp_val, e.awp_train, e.awp_val, e.seconds)
    end, row.key .. " ")
  xg.model.train(cfg)
end

-- Success of one model on the held-out scenes: gripper -> {sr, n, ms_mean, ms_median, point_ok}.
local function evaluate_row(dir, row, grippers, opt)
  -- Cached per evaluation setting: scenes, first seed, width margin, pick and the grippers (the
  -- committed tables' `nearest` pick has no suffix).
  local names = {}
  for _, g in ipairs(grippers) do names[#names + 1] = g.name end
  local pick = opt.pick == "nearest" and "" or ("-" .. opt.pick .. opt.angle_window)
  -- Points, their ranking and the heat blur joined the key with the aligned AWP's defaults; the
  -- committed tables' settings (M.ADDITIVE_PREDICT) keep the key they had.
  local committed = M.ADDITIVE_PREDICT
  if not (opt.points == committed.points and opt.rank == committed.rank and opt.heat_blur_px == committed.heat_blur_px) then
    pick = pick .. ("-p%d-%s-b%d"):format(opt.points, opt.rank, opt.heat_blur_px)
  end
  local cache = ("%s/eval-%d-%d-m%d%s-%s.json"):format(dir, opt.scenes, opt.eval_seed, opt.width_margin,
    pick, (table.concat(names, "+"):gsub("[^%w_%+%-]", "_")))
  if xg.fs.exists(cache) then return xg.json.read(cache) end
  local model = xg.model.load(dir)
  local acc = {}
  for _, g in ipairs(grippers) do acc[g.name] = { ok = 0, n = 0, point_ok = 0, ms = {} } end
  local bar = progress.new(opt.scenes * #grippers, "eval " .. row.key, "grasps")
  for k = 0, opt.scenes - 1 do
    local scene = xg.scene.synthetic({ split = "test", seed = opt.eval_seed + k, max_objects = 3,
      multi_fraction = 0.4, camera = false })
    for _, g in ipairs(grippers) do
      local grasp = model:predict(scene, g.atlas, { top_k = 1, width_margin = opt.width_margin, pick = opt.pick,
        angle_window = opt.angle_window, points = opt.points, rank = opt.rank, heat_blur_px = opt.heat_blur_px })
      local check = g.rule:check(scene, grasp.point_px[1], grasp.point_px[2], grasp.angle_index,
        grasp.width_index)
      local a = acc[g.name]
      a.n = a.n + 1
      if check.passes then a.ok = a.ok + 1 end
      if check.feasible_actions > 0 then a.point_ok = a.point_ok + 1 end
      a.ms[#a.ms + 1] = grasp.timing_ms.total
      bar:step()
    end
  end
  bar:finish()
  local out = {}
  for _, g in ipairs(grippers) do
    local a = acc[g.name]
    out[g.name] = { sr = a.ok / a.n, n = a.n, point_ok = a.point_ok / a.n, ms_mean = mean(a.ms),
      ms_median = cli.median(a.ms), errors = 0 }
  end
  xg.json.write(cache, out)
  return out
end

function M.run(argv, spec)
  local command = "eval --table " .. spec.number
  local keys = {}
  for _, r in ipairs(spec.rows) do keys[#keys + 1] = r.key end
  local opt = cli.parse({
    command = command,
    usage = "--out DIR [--work DIR] [--rows LIST] [--awp-fusion aligned] [--seeds 1,2,3] [--train-scenes 600] [--epochs 4] [--scenes 100]",
    summary = spec.summary .. "\n" ..
      "Every row trains its own model on the same dataset (--train-scenes synthetic training scenes\n" ..
      "labelled for the five training grippers, written to WORK/data once) with the same scaled\n" ..
      "budget (--epochs, --points-per-scene, --threads) for each of --seeds; its figures are the\n" ..
      "mean over the seeds (the average also with their standard deviation). Each model predicts one grasp per held-out\n" ..
      "test scene (seeds --eval-seed.., as Table 1) and novel gripper; the decision rule against the\n" ..
      "ground-truth masks decides success. Rows: " .. table.concat(keys, ", ") .. ".\n" ..
      "Resumes after an interruption: the dataset, each model (checkpoint per epoch) and each row's\n" ..
      "evaluation are kept under --work. Writes DIR/results.json (row -> gripper -> {sr, n, ms_mean,\n" ..
      "ms_median, point_ok}), DIR/table" .. spec.number .. ".md and DIR/success_by_gripper.png.",
    options = {
      { "out", arg = "DIR", help = "output folder", required = true },
      { "work", arg = "DIR", help = "dataset and models (default: OUT/work)" },
      { "rows", arg = "LIST", help = "rows to run", default = table.concat(keys, ",") },
      { "train-scenes", arg = "N", help = "training scenes in the dataset", default = 600, type = "integer", min = 2, max = 100000 },
      { "data-seed", arg = "S", help = "seed of the training dataset", default = 1, type = "integer", min = 0 },
      { "epochs", arg = "N", help = "training passes per row", default = 4, type = "integer", min = 1, max = 1000 },
      { "awp-fusion", arg = "KIND", help = "which AWP the rows train: aligned (the shipped AWP) or add (the committed tables of the additive AWP: --awp-fusion add --seeds 1 --points-per-scene 16)", default = "aligned", choices = { "aligned", "add", "overlap" } },
      { "points-per-scene", arg = "N", help = "AWP points per scene and gripper (one triplet each for the AWP on crops; default 8 aligned, 16 add)", type = "integer", min = 1, max = 1000 },
      { "seeds", arg = "LIST", help = "training seeds (weights, split, sampling), one model per row and seed", default = "1,2,3" },
      { "threads", arg = "N", help = "torch threads for training (0 = all cores)", default = 1, type = "integer", min = 0, max = 256 },
      { "scenes", arg = "N", help = "held-out test scenes per gripper", default = 100, type = "integer", min = 1, max = 100000 },
      { "eval-seed", arg = "S", help = "first test scene seed", default = 0, type = "integer", min = 0 },
      { "grippers", arg = "LIST", help = "grippers evaluated", default = table.concat(M.NOVEL, ",") },
      { "width-margin", arg = "STEPS", help = "width steps added to the AWP's action (default: predict's for aligned, 1 for the AWP on crops)", type = "integer", min = 0, max = 11 },
      { "pick", arg = "RULE", help = "window or nearest (default: predict's for aligned, nearest for the AWP on crops)", choices = { "window", "nearest" } },
    },
  }, argv)
  -- The committed tables of the AWP on crops used margin 1 and the nearest pick; the aligned AWP
  -- is judged as predict picks.
  local defaults = require("predictors").awp_defaults
  local aligned = opt.awp_fusion == "aligned"
  opt.points_per_scene = opt.points_per_scene or (aligned and 8 or 16)
  opt.width_margin = opt.width_margin or (aligned and defaults.width_margin or 1)
  opt.pick = opt.pick or (aligned and defaults.pick or "nearest")
  opt.angle_window = defaults.angle_window
  -- How many GPP peaks, ranked how, from the heatmap blurred how.
  local judged = aligned and defaults or M.ADDITIVE_PREDICT
  opt.points, opt.rank, opt.heat_blur_px = judged.points, judged.rank, judged.heat_blur_px
  local seeds = {}
  for _, v in ipairs(cli.list(opt.seeds)) do
    local n = math.tointeger(tonumber(v))
    if not n or n < 0 then cli.fail(command, ("--seeds: '%s' is not a seed (an integer >= 0)"):format(v)) end
    seeds[#seeds + 1] = n
  end
  if #seeds == 0 then cli.fail(command, "--seeds: no seed given") end
  local t_start = xg.time.now()
  local by_key = {}
  for _, r in ipairs(spec.rows) do by_key[r.key] = r end
  local rows = {}
  for _, k in ipairs(cli.list(opt.rows)) do
    if not by_key[k] then
      cli.fail(command, ("--rows: unknown row '%s' (available: %s)"):format(k, table.concat(keys, ", ")))
    end
    local only = by_key[k].only
    if not only or (only == "aligned") == aligned then rows[#rows + 1] = by_key[k] end
  end
  if #rows == 0 then cli.fail(command, "--rows: no row given") end
  local work = opt.work or (opt.out .. "/work")
  xg.fs.mkdir(work)
  xg.fs.mkdir(work .. "/models")
  xg.fs.mkdir(opt.out)
  local grippers = {}
  for _, name in ipairs(cli.list(opt.grippers)) do
    local g = xg.gripper.load(name)
    local atlas = g:atlas({ res_mm = 1.5 })
    grippers[#grippers + 1] = { name = g:name(), atlas = atlas, rule = xg.label.rule(atlas) }
  end

  local data = work .. "/data"
  ensure_dataset(data, opt)
  local results, models = {}, {}
  local function sd(xs)
    if #xs < 2 then return 0 end
    local m, ss = mean(xs), 0
    for _, x in ipairs(xs) do ss = ss + (x - m) ^ 2 end
    return math.sqrt(ss / (#xs - 1))
  end
  for _, row in ipairs(rows) do
    local per_seed, runs = {}, {}
    for _, seed in ipairs(seeds) do
      local rel = "models/" .. M.model_key(row.train, opt.awp_fusion, seed)
      local dir = work .. "/" .. rel
      local t0 = xg.time.now()
      train_row(dir, data, row, opt, seed)
      per_seed[#per_seed + 1] = evaluate_row(dir, row, grippers, opt)
      local meta = xg.model.load(dir):meta()
      local run = { seed = seed, model = rel, notes = meta.notes, training_grippers = meta.training_grippers,
        seconds = xg.time.now() - t0, train_seconds = 0 }
      local f = io.open(dir .. "/losses.csv")
      if f then
        for line in f:lines() do
          local s = tonumber(line:match(",([^,]+),[^,]*$"))  -- the seconds column; nil for the header
          if s then run.train_seconds = run.train_seconds + s end
        end
        f:close()
      end
      runs[#runs + 1] = run
    end
    -- Per gripper: the mean over seeds (sr, point_ok, times), sd and each seed's sr; the row's
    -- average over the grippers per seed gives avg and avg_sd.
    local out, averages = {}, {}
    for k, r in ipairs(per_seed) do
      local sum = 0
      for _, g in ipairs(grippers) do sum = sum + r[g.name].sr end
      averages[k] = sum / #grippers
    end
    for _, g in ipairs(grippers) do
      local srs, pok, ms_mean, ms_median, n = {}, {}, {}, {}, 0
      for k, r in ipairs(per_seed) do
        srs[k], pok[k] = r[g.name].sr, r[g.name].point_ok
        ms_mean[k], ms_median[k] = r[g.name].ms_mean, r[g.name].ms_median
        n = n + r[g.name].n
      end
      out[g.name] = { sr = mean(srs), sd = sd(srs), per_seed = srs, n = n, point_ok = mean(pok),
        ms_mean = mean(ms_mean), ms_median = mean(ms_median), errors = 0 }
    end
    results[row.key] = out
    local train_s = {}
    for k, run in ipairs(runs) do train_s[k] = run.train_seconds end
    models[row.key] = { runs = runs, avg = mean(averages), avg_sd = sd(averages), avg_per_seed = averages,
      train_seconds = mean(train_s) }
  end
  local wall = xg.time.now() - t_start
  xg.json.write(opt.out .. "/results.json", results)
  -- runs.json: each row's model folder relative to --work, its notes, training time (from its
  -- losses.csv) and this run's time for it (0 when it was reused).
  xg.json.write(opt.out .. "/runs.json", { format = "xgrasp-eval-table" .. spec.number, rows = models,
    train_scenes = opt.train_scenes, data_seed = opt.data_seed, epochs = opt.epochs,
    points_per_scene = opt.points_per_scene, seeds = seeds, awp_fusion = opt.awp_fusion,
    threads = opt.threads, scenes = opt.scenes, eval_seed = opt.eval_seed,
    width_margin = opt.width_margin, pick = opt.pick, points = opt.points, rank = opt.rank,
    heat_blur_px = opt.heat_blur_px, wall_s = wall })

  local lines = { "# Table " .. spec.number .. ": " .. spec.title, "",
    ("%s. The %s AWP. Every row: %d training scenes (seed %d), %d epoch(s), %d AWP points per scene and gripper, "
      .. "training seeds %s (one model each; figures are their mean, the average ± the sd over seeds); evaluated on %d held-out test scenes (seeds %d..%d) x %d grippers, one grasp each, "
      .. "success = R1-R3 against the ground-truth masks (%d GPP point(s) ranked by %s, heat blur %d px, pick %s, width margin %d)."):format(spec.what,
      opt.awp_fusion, opt.train_scenes, opt.data_seed, opt.epochs, opt.points_per_scene,
      table.concat(seeds, ", "), opt.scenes, opt.eval_seed, opt.eval_seed + opt.scenes - 1, #grippers,
      opt.points, opt.rank, opt.heat_blur_px, opt.pick, opt.width_margin), "" }
  local head, sep = "| " .. spec.column .. " |", "|---|"
  for _, g in ipairs(grippers) do head, sep = head .. " " .. g.name .. " |", sep .. "---:|" end
  lines[#lines + 1] = head .. " avg | point ok | train s |"
  lines[#lines + 1] = sep .. "---:|---:|---:|"
  for _, row in ipairs(rows) do
    local line, pok = "| " .. row.label .. " |", 0
    for _, g in ipairs(grippers) do
      local r = results[row.key][g.name]
      line = line .. (" %.1f |"):format(100 * r.sr)
      pok = pok + r.point_ok
    end
    local m = models[row.key]
    local avg = #seeds > 1 and ("%.1f ± %.1f"):format(100 * m.avg, 100 * m.avg_sd) or ("%.1f"):format(100 * m.avg)
    lines[#lines + 1] = line .. (" %s | %.1f | %.0f |"):format(avg, 100 * pok / #grippers, m.train_seconds)
  end
  lines[#lines + 1] = ""
  for _, row in ipairs(rows) do lines[#lines + 1] = ("- %s: %s"):format(row.label, row.note) end
  lines[#lines + 1] = "- point ok: the share of chosen points where some action passes (the GPP's part)."
  lines[#lines + 1] = ("- Wall time %.0f s (training and evaluation; rows already done are reused)."):format(wall)
  local md = table.concat(lines, "\n") .. "\n"
  cli.write_text(opt.out .. "/table" .. spec.number .. ".md", md)
  dofile(xg.home .. "/scripts/viz/results.lua")({ "--results", opt.out .. "/results.json", "--out", opt.out })
  os.remove(opt.out .. "/success_vs_time.png")  -- the rows differ in training, not in time
  io.write(md)
  print("wrote     " .. opt.out .. "/results.json, runs.json, table" .. spec.number .. ".md")
end

return M
