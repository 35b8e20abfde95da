-- Table 1 (the paper's main comparison): held-out synthetic test scenes x novel grippers; every
-- method predicts one grasp per scene and gripper from what a robot has (the canonical scene's RGB
-- and height), and the decision rule (R1-R3, RuleAtlas:check) against the ground-truth masks at
-- the predicted point decides success.
local cli = require("cli")
local models = require("models")
local progress = require("progress")
local methods = require("methods")

local GRIPPERS = "wsg50,franka,robotiq_3f,barrett,kinova_kg3,delto_dg3f,dh3,delto_dg4f"
local NOVEL = { wsg50 = true, franka = true, robotiq_3f = true, barrett = true, kinova_kg3 = true,
  delto_dg3f = true, dh3 = true }

local function mean(xs)
  local s = 0
  for _, x in ipairs(xs) do s = s + x end
  return #xs > 0 and s / #xs or 0 / 0
end

return function(argv)
  local command = "eval --table 1"
  local opt = cli.parse({
    command = command,
    usage = "--out DIR [--scenes 300] [--methods LIST] [--grippers LIST] [--model DIR] [--grconvnet DIR]\n" ..
      "        [--seed 0] [--max-objects 3] [--multi-fraction 0.4] [--width-margin 1] [--threads 0] [--views LIST]",
    summary = "The paper's Table 1 on synthetic scenes: --scenes held-out test scenes (test objects, seeds\n" ..
      "--seed.., 1..--max-objects objects) x the grippers; each method predicts one grasp per scene\n" ..
      "and gripper from the scene's RGB and height (never the ground-truth masks, except the truth\n" ..
      "reference), and the decision rule R1-R3 against the ground-truth masks at the predicted point\n" ..
      "decides success. Methods: " .. table.concat(methods.names, ", ") .. "\n" ..
      "(grconvnet: the GR-ConvNet baseline trained on 2f-v1 labels, from --grconvnet; grconvnet_awp:\n" ..
      "its point, the AWP's action there; truth: the decision rule on the ground-truth masks, an\n" ..
      "oracle reference; the previous release's names xgrasp and rule still work, with a warning).\n" ..
      "Writes DIR/results.json (method -> gripper ->\n" ..
      "{sr, n, ms_mean, ms_median}), DIR/trials.json (every trial), DIR/table1.md and\n" ..
      "DIR/success_vs_time.png, DIR/success_by_gripper.png. The camera view (--views): the same scene\n" ..
      "through its noisy perspective RGB-D frame and the cloud pipeline (as from a real camera),\n" ..
      "judged against the same ground truth; its results go to DIR/results-camera.json.",
    options = {
      { "out", arg = "DIR", help = "output folder", required = true },
      { "scenes", arg = "N", help = "test scenes", default = 300, type = "integer", min = 1, max = 1000000 },
      { "methods", arg = "LIST", help = table.concat(methods.names, ", "), default = table.concat(methods.names, ",") },
      { "grippers", arg = "LIST", help = "comma-separated gripper names or paths", default = GRIPPERS },
      { "model", arg = "DIR", help = "model folder", default = models.default },
      { "grconvnet", arg = "DIR", help = "GR-ConvNet folder (grconvnet, grconvnet_awp)", default = methods.grconvnet_default },
      { "search-model", arg = "DIR", help = "the search's scene network folder (search and the methods built on it; its hold.json, when it has one, ranks by the lift confidence) (default: " .. require("predictors").default_model.search .. ")" },
      { "seed", arg = "S", help = "first scene seed", default = 0, type = "integer", min = 0 },
      { "max-objects", arg = "N", help = "objects per scene at most", default = 3, type = "integer", min = 1, max = 10 },
      { "multi-fraction", arg = "P", help = "share of scenes with more than one object", default = 0.4, type = "number", min = 0, max = 1 },
      { "width-margin", arg = "STEPS", help = "awp, centroid_awp, grconvnet_awp: width steps added to the AWP's action (the `predict --method awp` default)", default = require("predictors").awp_defaults.width_margin, type = "integer", min = 0, max = 11 },
      { "threads", arg = "N", help = "decision-rule threads of the analytic search (0 = all cores)", default = 0, type = "integer", min = 0, max = 1024 },
      { "views", arg = "LIST", help = "canonical (the rendered top-down scene) and/or camera (the noisy perspective view through PCL)", default = "canonical,camera" },
      { "keep-others", help = "rerun only --methods: the other methods' trials are taken from DIR/trials.json of an earlier run with the same scenes, seed, views and grippers, and the table holds them all", flag = true },
    },
  }, argv)
  local t_start = xg.time.now()
  local list = methods.parse(opt.methods, command)
  local asked = {}
  for k, m in ipairs(list) do asked[k] = m.name end
  local views, want = {}, {}
  for _, v in ipairs(cli.list(opt.views)) do
    if v ~= "canonical" and v ~= "camera" then
      cli.fail(command, ("--views: unknown view '%s' (available: canonical, camera)"):format(v))
    end
    if not want[v] then views[#views + 1], want[v] = v, true end
  end
  if #views == 0 then cli.fail(command, "--views: no view given") end

  local ctx = methods.context({ methods = list, model = opt.model, grconvnet = opt.grconvnet,
    search = opt.search_model, width_margin = opt.width_margin, threads = opt.threads })
  local model_dir, res_mm = ctx.model_dir, ctx.mm_per_px

  local grippers = {}
  for _, name in ipairs(cli.list(opt.grippers)) do
    local g = xg.gripper.load(name)
    local atlas = g:atlas({ res_mm = res_mm })
    grippers[#grippers + 1] = { name = g:name(), fingers = g:fingers(), atlas = atlas, rule = xg.label.rule(atlas) }
  end
  if #grippers == 0 then cli.fail(command, "--grippers: no gripper given") end

  -- Warm-up (LibTorch's first calls allocate and pick kernels): one untimed grasp per method.
  if #list > 0 then
    local warm = xg.scene.synthetic({ split = "test", seed = opt.seed, max_objects = opt.max_objects,
      multi_fraction = opt.multi_fraction, res_mm = res_mm, camera = false })
    for _, m in ipairs(list) do pcall(m.predict, ctx, warm, grippers[1]) end
  end

  -- Per view, method and gripper: successes and times. Scenes one at a time (each is made, used by
  -- every view, gripper and method, and dropped).
  local acc, trials = {}, {}
  for _, view in ipairs(views) do
    acc[view] = {}
    for _, m in ipairs(list) do
      acc[view][m.name] = {}
      for _, g in ipairs(grippers) do acc[view][m.name][g.name] = { ok = 0, n = 0, ms = {}, errors = 0 } end
    end
  end
  -- --keep-others: the earlier run's trials of every other method, checked to be of the same run.
  local kept, kept_methods = {}, {}
  if opt.keep_others then
    local path = opt.out .. "/trials.json"
    if not xg.fs.exists(path) then cli.fail(command, "--keep-others: no earlier run in '" .. path .. "'") end
    local old = xg.json.read(path)
    local names = {}
    for _, g in ipairs(grippers) do names[#names + 1] = g.name end
    local function same(a, b) return table.concat(a or {}, ",") == table.concat(b or {}, ",") end
    if old.scenes ~= opt.scenes or old.seed ~= opt.seed or not same(old.views, views)
        or old.max_objects ~= opt.max_objects or old.multi_fraction ~= opt.multi_fraction then
      cli.fail(command, ("--keep-others: '%s' has %s scenes from seed %s, views %s; this run asks for %d from %d, %s")
        :format(path, tostring(old.scenes), tostring(old.seed), table.concat(old.views or {}, ","), opt.scenes, opt.seed,
          table.concat(views, ",")))
    end
    local running, known = {}, {}
    for _, m in ipairs(list) do running[m.name] = true end
    for _, name in ipairs(names) do known[name] = true end
    for _, t in ipairs(old.trials or {}) do
      t.method = methods.canonical(t.method) -- an earlier release's run: its method names renamed
      if not running[t.method] then
        if not known[t.gripper] then
          cli.fail(command, ("--keep-others: '%s' has trials of gripper '%s', not among --grippers"):format(path, t.gripper))
        end
        kept[#kept + 1] = t
        kept_methods[t.method] = true
      end
    end
  end
  local bar = progress.new(opt.scenes * #grippers * #list * #views, "table 1", "grasps")
  local n_multi, n_complex_scenes = 0, 0
  for k = 0, opt.scenes - 1 do
    local seed = opt.seed + k
    local scene_opts = { split = "test", seed = seed, max_objects = opt.max_objects,
      multi_fraction = opt.multi_fraction, res_mm = res_mm, camera = want.camera == true,
      reprojected = want.camera == true }
    local ok_scene, canonical, camera = pcall(xg.scene.synthetic, scene_opts)
    if not ok_scene then cli.fail(command, ("scene seed %d: %s"):format(seed, tostring(canonical))) end
    local by_view = { canonical = canonical, camera = camera }
    local objs = canonical:objects()
    local complex = false
    for _, o in ipairs(objs) do complex = complex or o.complex end
    if #objs > 1 then n_multi = n_multi + 1 end
    if complex then n_complex_scenes = n_complex_scenes + 1 end
    for _, view in ipairs(views) do
      local scene = by_view[view]
      for _, g in ipairs(grippers) do
        for _, m in ipairs(list) do
          local a = acc[view][m.name][g.name]
          local rec = { scene_seed = seed, objects = #objs, gripper = g.name, method = m.name, view = view }
          local ok, grasp = pcall(m.predict, ctx, scene, g)
          if ok then
            local u, v = grasp.point_px[1], grasp.point_px[2]
            -- A method that finds no feasible grasp fails the trial.
            local passes = (not grasp.none) and g.rule:check(scene, u, v, grasp.angle_index, grasp.width_index).passes
            rec.none = grasp.none
            rec.point_px, rec.angle_index, rec.width_index = { u, v }, grasp.angle_index, grasp.width_index
            rec.ms, rec.success = grasp.ms, passes
            -- The method's own confidence, for the reliability diagrams (none: no confidence).
            rec.score = (not grasp.none) and grasp.score or nil
            a.ms[#a.ms + 1] = grasp.ms
            if passes then a.ok = a.ok + 1 end
          else
            rec.error, rec.success = tostring(grasp), false
            a.errors = a.errors + 1
          end
          a.n = a.n + 1
          trials[#trials + 1] = rec
          bar:step()
        end
      end
    end
  end
  bar:finish()
  local wall = xg.time.now() - t_start
  if opt.keep_others then
    -- Every method of the table, in its usual order, the kept ones counted from their trials.
    local all = {}
    for _, name in ipairs(methods.names) do
      if kept_methods[name] then
        local m = methods.parse(name, command)[1]
        all[#all + 1] = m
        for _, view in ipairs(views) do
          acc[view][m.name] = {}
          for _, g in ipairs(grippers) do acc[view][m.name][g.name] = { ok = 0, n = 0, ms = {}, errors = 0 } end
        end
      else
        for _, m in ipairs(list) do if m.name == name then all[#all + 1] = m end end
      end
    end
    for _, t in ipairs(kept) do
      local a = acc[t.view][t.method][t.gripper]
      a.n = a.n + 1
      if t.error then a.errors = a.errors + 1 else a.ms[#a.ms + 1] = t.ms end
      if t.success then a.ok = a.ok + 1 end
      trials[#trials + 1] = t
    end
    list = all
  end

  -- results.json (the first view; results-<view>.json for the others): method -> gripper ->
  -- {sr, n, ms_mean, ms_median} (what xgrasp viz results reads).
  local results, files = {}, {}
  xg.fs.mkdir(opt.out)
  for vi, view in ipairs(views) do
    results[view] = {}
    for _, m in ipairs(list) do
      results[view][m.name] = {}
      for _, g in ipairs(grippers) do
        local a = acc[view][m.name][g.name]
        results[view][m.name][g.name] = { sr = a.ok / math.max(1, a.n), n = a.n, ms_mean = mean(a.ms),
          ms_median = #a.ms > 0 and cli.median(a.ms) or 0 / 0, errors = a.errors }
      end
    end
    files[view] = vi == 1 and "results.json" or ("results-" .. view .. ".json")
    xg.json.write(opt.out .. "/" .. files[view], results[view])
  end
  local method_names = {}
  for _, m in ipairs(list) do method_names[#method_names + 1] = m.name end
  xg.json.write(opt.out .. "/trials.json", {
    format = "xgrasp-eval-table1", model = model_dir, grconvnet = ctx.grconvnet and ctx.grconvnet_dir,
    methods = method_names,
    rerun = opt.keep_others and asked or nil, scenes = opt.scenes,
    seed = opt.seed, max_objects = opt.max_objects, multi_fraction = opt.multi_fraction, views = views,
    width_margin = opt.width_margin, multi_object_scenes = n_multi, scenes_with_complex = n_complex_scenes,
    wall_s = wall, threads = xg.time.threads(), trials = trials,
  })

  -- table1.md: per view, rows methods, columns grippers + the novel average, like the paper's
  -- Table 1; the first view's table also gets the other views' averages as columns.
  local VIEW_TITLE = {
    canonical = "Canonical scene (the rendered top-down RGB + height)",
    camera = "Camera view (the noisy perspective RGB-D frame reprojected through the PCL cloud pipeline)",
  }
  local function novel_avg(view, m)
    local sum, cnt = 0, 0
    for _, g in ipairs(grippers) do
      if NOVEL[g.name] then sum, cnt = sum + results[view][m.name][g.name].sr, cnt + 1 end
    end
    return cnt > 0 and (" %.1f |"):format(100 * sum / cnt) or " - |"
  end
  local lines = {
    "# Table 1 (synthetic, decision rule): grasp success rate %, and time per grasp",
    "",
    ("%d held-out test scenes (test objects, seeds %d..%d; %d with several objects, %d with a complex object) "
      .. "x %d grippers, one grasp per method, scene and gripper from what a robot has (RGB + height, never the "
      .. "masks); success = the predicted action passes R1-R3 against the ground-truth masks at the predicted point.")
      :format(opt.scenes, opt.seed, opt.seed + opt.scenes - 1, n_multi, n_complex_scenes, #grippers),
  }
  local errors = 0
  for vi, view in ipairs(views) do
    lines[#lines + 1] = ""
    lines[#lines + 1] = "## " .. VIEW_TITLE[view] .. " (`" .. files[view] .. "`)"
    lines[#lines + 1] = ""
    local head, sep = "| Method |", "|---|"
    for _, g in ipairs(grippers) do
      head, sep = head .. " " .. g.name .. " |", sep .. "---:|"
    end
    head, sep = head .. " avg (novel) |", sep .. "---:|"
    if vi == 1 then
      for k = 2, #views do head, sep = head .. " avg (novel), " .. views[k] .. " view |", sep .. "---:|" end
    end
    head, sep = head .. " ms median | ms mean |", sep .. "---:|---:|"
    lines[#lines + 1] = head
    lines[#lines + 1] = sep
    for _, m in ipairs(list) do
      local row = "| " .. m.label .. (m.reference and " *(reference)*" or "") .. " |"
      local all_ms = {}
      for _, g in ipairs(grippers) do
        local r, a = results[view][m.name][g.name], acc[view][m.name][g.name]
        row = row .. (" %.1f |"):format(100 * r.sr)
        for _, x in ipairs(a.ms) do all_ms[#all_ms + 1] = x end
        errors = errors + a.errors
      end
      row = row .. novel_avg(view, m)
      if vi == 1 then
        for k = 2, #views do row = row .. novel_avg(views[k], m) end
      end
      row = row .. (" %.1f | %.1f |"):format(#all_ms > 0 and cli.median(all_ms) or 0 / 0, mean(all_ms))
      lines[#lines + 1] = row
    end
  end
  lines[#lines + 1] = ""
  for _, m in ipairs(list) do lines[#lines + 1] = ("- %s: %s."):format(m.label, m.note) end
  lines[#lines + 1] = "- avg (novel): the mean over the seven novel grippers present (delto_dg4f has its own column only)."
  if want.camera then
    lines[#lines + 1] = "- Camera view: the scene's perspective RGB-D frame (depth noise, edge dropouts) reprojected to the "
      .. "canonical grid (`xg.scene.synthetic{reprojected = true}`); the ground-truth masks stay those of the rendered scene."
  end
  lines[#lines + 1] = ("- %d of %d trials raised an error and count as failures (trials.json)."):format(errors, #trials)
  if opt.keep_others then
    lines[#lines + 1] = ("- Wall time %.0f s on %d thread(s) for %s, rerun with --keep-others; the other rows are "
      .. "the earlier run's trials."):format(wall, xg.time.threads(), table.concat(asked, ","))
  else
    lines[#lines + 1] = ("- Wall time %.0f s on %d thread(s)."):format(wall, xg.time.threads())
  end
  local md = table.concat(lines, "\n") .. "\n"
  cli.write_text(opt.out .. "/table1.md", md)

  -- The figures, from results.json, as xgrasp viz results draws them.
  dofile(xg.home .. "/scripts/viz/results.lua")({ "--results", opt.out .. "/results.json", "--out", opt.out })
  io.write(md)
  -- Reliability diagrams of every method's score, from the trials (a failure here must not lose
  -- the table: xgrasp eval --reliability DIR redraws them).
  local ok_rel, rel = pcall(require("reliability").write, opt.out, model_dir)
  if ok_rel then io.write(rel) else io.stderr:write("xgrasp eval: reliability diagrams: " .. tostring(rel) .. "\n") end
  local written = {}
  for _, view in ipairs(views) do written[#written + 1] = files[view] end
  print("wrote     " .. opt.out .. "/" .. table.concat(written, ", ") .. ", trials.json, table1.md")
end
