-- Table 2 (the paper's simulation experiment), with MuJoCo physics instead of Isaac Sim:
-- test objects (simple and complex) in random resting poses, one grasp per attempt and gripper
-- from each method, tried in physics; success rate Simple / Complex / Total per gripper.
local cli = require("cli")
local inputs = require("inputs")
local models = require("models")
local progress = require("progress")

local registry = require("methods")

local NOVEL = "wsg50,franka,robotiq_3f,barrett,kinova_kg3,delto_dg3f,dh3"
-- The methods come from scripts/lib/methods.lua: awp (the model), centroid_awp and analytic_pcl
-- (training-free baselines on the PCL segmentation of the height map), grconvnet and grconvnet_awp
-- (the GR-ConvNet baseline trained on 2-finger labels, alone and with the AWP at its point) and
-- truth (the decision rule searched on the ground-truth masks: an oracle reference, marked as such:
-- it sees what no model sees).
local METHODS = {}
for _, name in ipairs(registry.names) do METHODS[name] = registry.get(name) end

local function pct(ok, n)
  if n == 0 then return "-" end
  return ("%.1f"):format(100 * ok / n)
end

return function(argv)
  local opt = cli.parse({
    command = "eval --table 2",
    usage = "--out DIR [--objects 30] [--simple 18] [--attempts 5] [--grippers LIST] [--methods LIST]\n" ..
      "        [--meshes DIR --units mm|cm|m] [--clutter 10] [--model DIR] [--grconvnet DIR] [--seed 0] [--threads 0] [--force-n 40] [--density 500]",
    summary = "The paper's Table 2 with MuJoCo physics: --objects test objects (--simple of them simple,\n" ..
      "the rest complex; drawn from the test split in seed order), each in --attempts random resting\n" ..
      "poses alone on the table. Per attempt and gripper every method picks one grasp, and a\n" ..
      "physics trial decides (lifted >= 5 cm and still held after the hold and the shake). A trial\n" ..
      "that cannot run counts as a failure and is listed. Methods: awp (the model), centroid_awp\n" ..
      "(PCL segment centroids + the AWP), grconvnet (the GR-ConvNet baseline trained on 2f-v1\n" ..
      "labels, from --grconvnet), grconvnet_awp (its point, the AWP's action there), analytic_pcl\n" ..
      "(decision-rule search on the PCL segments), truth (the decision rule searched on the\n" ..
      "ground-truth masks: an oracle reference, not a method of the paper). --meshes adds your\n" ..
      "own objects: every mesh file in the folder (OBJ, STL, PLY, OFF, glTF/GLB, DAE, 3DS), in\n" ..
      "--units, tried in --attempts poses like the rest and reported in a Meshes column. --clutter\n" ..
      "adds scenes of 2-5 test objects, a column of their own (not in Total): a grasp there\n" ..
      "succeeds when it lifts its target and leaves every other object within 2 cm of where it\n" ..
      "lay (--disturb-mm). Writes\n" ..
      "DIR/results.json (every trial) and DIR/table2.md; each finished (gripper, method) part is\n" ..
      "kept in DIR/parts/, so a rerun with the same options resumes.",
    options = {
      { "out", arg = "DIR", help = "output folder", required = true },
      { "objects", arg = "N", help = "test objects (0: only the --meshes)", default = 30, type = "integer", min = 0, max = 10000 },
      { "simple", arg = "N", help = "how many of them simple (default: 60 %, 18 of 30)", type = "integer", min = 0, max = 10000 },
      { "attempts", arg = "N", help = "random poses per object", default = 5, type = "integer", min = 1, max = 1000 },
      { "grippers", arg = "LIST", help = "comma-separated gripper names or paths", default = NOVEL },
      { "methods", arg = "LIST", help = table.concat(registry.names, ", ") .. "; also " .. table.concat(registry.extra, ", ")
        .. " (the search's 5 best grasps re-ranked by confidence x lift confidence)", default = table.concat(registry.names, ",") },
      { "model", arg = "DIR", help = "model folder", default = models.default },
      { "grconvnet", arg = "DIR", help = "GR-ConvNet folder (grconvnet, grconvnet_awp)", default = registry.grconvnet_default },
      { "search-model", arg = "DIR", help = "the search's scene network folder (search and the methods built on it; its hold.json, when it has one, ranks by the lift confidence) (default: " .. require("predictors").default_model.search .. ")" },
      { "seed", arg = "S", help = "first object seed; poses use seed * 100000 + k", default = 0, type = "integer", min = 0 },
      { "threads", arg = "N", help = "trial threads and the analytic search's rule threads (0 = all cores)", default = 0, type = "integer", min = 0, max = 1024 },
      { "width-margin", arg = "STEPS", help = "awp, centroid_awp, grconvnet_awp: width steps added to the nearest-prototype action (the `predict --method awp` default)", default = require("predictors").awp_defaults.width_margin, type = "integer", min = 0, max = 11 },
      { "force-n", arg = "N", help = "closing force of each finger", default = 40, type = "number", min = 0.1, max = 10000 },
      { "density", arg = "KG_M3", help = "object density", default = 500, type = "number", min = 1, max = 100000 },
      { "meshes", arg = "DIR", help = "also every mesh file in DIR (not its sub-folders), as objects of their own kind" },
      { "units", arg = "mm|cm|m", help = "--meshes: the files' length unit (required unless the format says it: glTF/GLB and DAE)", choices = { "mm", "cm", "m" } },
      { "force", help = "--meshes: accept a mesh smaller than 5 mm or larger than 0.5 m across", flag = true },
      { "clutter", arg = "N", help = "clutter scenes (2-5 test objects each; one grasp per scene, method and gripper)", default = 10, type = "integer", min = 0, max = 10000 },
      { "disturb-mm", arg = "MM", help = "clutter: the farthest another object may move (its centre of mass, from rest to the end of the trial)", default = 20, type = "number", min = 0, max = 1000 },
    },
  }, argv)
  local t_start = xg.time.now()
  local n_simple = opt.simple or math.floor(opt.objects * 0.6 + 0.5)
  if n_simple > opt.objects then cli.fail("eval", "--simple exceeds --objects") end
  local n_complex = opt.objects - n_simple
  local chosen = registry.parse(opt.methods, "eval --table 2")
  local methods = {}
  for k, m in ipairs(chosen) do
    methods[k] = m.name
    METHODS[m.name] = m  -- methods beyond the listed ones (search_score) too
  end

  local ctx = registry.context({ methods = chosen, model = opt.model, grconvnet = opt.grconvnet,
    search = opt.search_model, width_margin = opt.width_margin, threads = opt.threads })
  local model_dir, res_mm = ctx.model_dir, ctx.mm_per_px

  -- Objects: the test split in seed order until the quotas are met.
  local objects, have_s, have_c = {}, 0, 0
  local s = opt.seed
  while have_s < n_simple or have_c < n_complex do
    if s - opt.seed > 100000 then cli.fail("eval", "could not draw enough test objects") end
    local o = xg.object.sample("test", s)
    if o:complex() and have_c < n_complex then
      have_c = have_c + 1
      objects[#objects + 1] = { object = o, seed = s, complex = true }
    elseif not o:complex() and have_s < n_simple then
      have_s = have_s + 1
      objects[#objects + 1] = { object = o, seed = s, complex = false }
    end
    s = s + 1
  end

  -- The user's meshes (--meshes DIR): every mesh file there, in name order, each checked (unit,
  -- size, a parse that cannot take this process down) before any work.
  local mesh_exts = { obj = true, stl = true, ply = true, off = true, gltf = true, glb = true, dae = true, ["3ds"] = true }
  local meshes = {}
  if opt.meshes then
    local ok, names = pcall(xg.fs.list, opt.meshes)
    if not ok then cli.fail("eval --table 2", ("--meshes: '%s' is not a folder"):format(opt.meshes)) end
    table.sort(names)
    for _, name in ipairs(names) do
      local ext = (name:match("%.([%w]+)$") or ""):lower()
      if mesh_exts[ext] then
        local file = opt.meshes .. "/" .. name
        local ok_load, objs = pcall(inputs.mesh_objects, { mesh = { file }, units = opt.units, mesh_scale = 1,
          force = opt.force }, "eval --table 2")
        if not ok_load then cli.fail("eval --table 2", ("--meshes: %s"):format((tostring(objs):gsub("^[^:]*%.lua:%d+: ", "")))) end
        meshes[#meshes + 1] = name
        objects[#objects + 1] = { object = objs[1], seed = -1, complex = false, kind = "mesh", mesh = name }
      end
    end
    if #meshes == 0 then
      cli.fail("eval --table 2", ("--meshes: no mesh file (.obj, .stl, .ply, .off, .gltf, .glb, .dae, .3ds) in '%s'"):format(opt.meshes))
    end
  elseif opt.units then
    cli.fail("eval --table 2", "--units belongs to --meshes")
  end
  if #objects == 0 then cli.fail("eval --table 2", "no objects: --objects 0 needs --meshes") end

  -- Scenes: each object alone in each attempt's random resting pose; then the clutter scenes,
  -- 2-5 test objects each (seeds from seed * 100000 + 90000, apart from the poses' while
  -- objects x attempts < 90000).
  local worlds = {}
  for k, o in ipairs(objects) do
    for a = 1, opt.attempts do
      local pose_seed = opt.seed * 100000 + (k - 1) * opt.attempts + (a - 1)
      local ok, world = pcall(xg.sim.synthetic, { split = "test", seed = pose_seed, max_objects = 1,
        objects = { o.object }, res_mm = res_mm })
      worlds[#worlds + 1] = { obj = o, attempt = a, pose_seed = pose_seed, world = ok and world or nil,
        error = (not ok) and tostring(world) or nil }
    end
  end
  if #objects * opt.attempts > 90000 and opt.clutter > 0 then
    cli.fail("eval --table 2", "--clutter: objects x attempts must stay below 90000 (their pose seeds)")
  end
  for c = 0, opt.clutter - 1 do
    local seed = opt.seed * 100000 + 90000 + c
    local ok, world = pcall(xg.sim.synthetic, { split = "test", seed = seed, max_objects = 5, multi_fraction = 1,
      res_mm = res_mm })
    worlds[#worlds + 1] = { obj = { kind = "clutter", complex = false, seed = seed, name = ("clutter-%d"):format(seed) },
      attempt = 1, pose_seed = seed, world = ok and world or nil, error = (not ok) and tostring(world) or nil }
  end

  local grippers = {}
  for _, name in ipairs(cli.list(opt.grippers)) do
    local g = xg.gripper.load(name)
    local atlas = g:atlas({ res_mm = res_mm })
    grippers[#grippers + 1] = { name = g:name(), gripper = g, atlas = atlas,
      rule = xg.label.rule(atlas), fingers = g:fingers() }
  end

  -- Warm-up (LibTorch's first calls allocate and pick kernels): one untimed grasp per method.
  for _, w in ipairs(worlds) do
    if w.world then
      ctx.world = w.world
      for _, m in ipairs(methods) do pcall(METHODS[m].predict, ctx, w.world:scene(), grippers[1]) end
      break
    end
  end

  -- Per gripper and method: a grasp for every attempt (timed), then the physics trials (in
  -- parallel, in chunks). Each finished (gripper, method) part is written to DIR/parts/ at once;
  -- a rerun with the same parameters reads it back instead of redoing it, so an interrupted run
  -- resumes where it stopped.
  local sim_opts = { threads = opt.threads, finger_force_n = opt.force_n, density_kg_m3 = opt.density }
  local params = { objects = #objects, simple = n_simple, attempts = opt.attempts, seed = opt.seed,
    force_n = opt.force_n, density_kg_m3 = opt.density, width_margin = opt.width_margin,
    model = model_dir or "", grconvnet = ctx.grconvnet and ctx.grconvnet_dir or "",
    search_model = ctx.search_dir or "", meshes = table.concat(meshes, ","), units = opt.units or "", clutter = opt.clutter, disturb_mm = opt.disturb_mm }
  local function same_params(p)
    if type(p) ~= "table" then return false end
    for k, v in pairs(params) do
      if p[k] ~= v then return false end
    end
    return true
  end
  local parts_dir = opt.out .. "/parts"
  xg.fs.mkdir(opt.out)
  xg.fs.mkdir(parts_dir)
  local records, resumed, part_seconds, untimed = {}, 0, 0, 0
  local bar = progress.new(2 * #worlds * #grippers * #methods, "table 2", "steps")
  for _, g in ipairs(grippers) do
    for _, m in ipairs(methods) do
      local path = ("%s/%s__%s.json"):format(parts_dir, g.name:gsub("[^%w_%-]", "_"), m)
      local part = xg.fs.exists(path) and xg.json.read(path) or nil
      if part and same_params(part.params) and #part.records == #worlds then
        for _, rec in ipairs(part.records) do records[#records + 1] = rec end
        resumed = resumed + 1
        part_seconds = part_seconds + (part.seconds or 0)
        if not part.seconds then untimed = untimed + 1 end
        bar:step(2 * #worlds)
      else
        local recs, jobs, part_start = {}, {}, xg.time.now()
        for _, w in ipairs(worlds) do
          local rec = { gripper = g.name, method = m, object = w.obj.name or w.obj.object:name(),
            family = w.obj.object and w.obj.object:family() or "clutter",
            complex = w.obj.complex, kind = w.obj.kind or (w.obj.complex and "complex" or "simple"),
            mesh = w.obj.mesh, object_seed = w.obj.seed, attempt = w.attempt, pose_seed = w.pose_seed }
          local grasp, err = nil, w.error
          if not err then
            ctx.world = w.world
            local ok, res = pcall(METHODS[m].predict, ctx, w.world:scene(), g)
            if ok then grasp = res else err = tostring(res) end
          end
          if grasp and grasp.none then  -- the method found no feasible grasp: a failure, no trial to run
            rec.grasp = { point_px = grasp.point_px, angle_index = grasp.angle_index, width_index = grasp.width_index }
            rec.ms, rec.success, rec.outcome, rec.none = grasp.ms, false, "no feasible grasp", true
          elseif grasp then
            rec.grasp = { point_px = grasp.point_px, angle_index = grasp.angle_index, width_index = grasp.width_index }
            rec.grasp.feasible_actions = grasp.feasible_actions
            rec.grasp.hold, rec.grasp.hold_features = grasp.hold, grasp.hold_features
            rec.ms = grasp.ms
            jobs[#jobs + 1] = { world = w.world, gripper = g.gripper, grasp = rec.grasp, rec = rec }
          else
            rec.error = err
          end
          recs[#recs + 1] = rec
          bar:step()
        end
        bar:step(#worlds - #jobs)
        local chunk = math.max(8, 4 * xg.time.threads())
        for first = 1, #jobs, chunk do
          local batch = {}
          local batch_recs = {}
          for k = first, math.min(#jobs, first + chunk - 1) do
            batch[#batch + 1] = { world = jobs[k].world, gripper = jobs[k].gripper, grasp = jobs[k].grasp }
            batch_recs[#batch_recs + 1] = jobs[k].rec
          end
          local rs = xg.sim.trials(batch, sim_opts)
          for k, r in ipairs(rs) do
            local rec = batch_recs[k]
            rec.success, rec.outcome = r.success, r.outcome
            if rec.kind == "clutter" and not r.error then
              rec.others, rec.others_moved_mm = r.others, r.others_moved_m * 1000
              if r.success and rec.others_moved_mm > opt.disturb_mm then
                rec.success, rec.outcome = false, "held, but disturbed another object"
              end
            end
            if r.error then
              rec.error = r.error
            else
              rec.lift_mm = r.lift_m * 1000
              rec.contacts = r.contacts
              rec.fingers_touching = r.fingers_touching
            end
          end
          bar:step(#batch)
        end
        for _, rec in ipairs(recs) do
          if rec.success == nil then rec.success, rec.outcome = false, "error" end
          records[#records + 1] = rec
        end
        local seconds = xg.time.now() - part_start
        part_seconds = part_seconds + seconds
        xg.json.write(path, { params = params, records = recs, seconds = seconds })
      end
    end
  end
  bar:finish()
  if resumed > 0 then print(("resumed   %d of %d (gripper, method) parts from %s"):format(resumed,
    #grippers * #methods, parts_dir)) end

  -- Tally: per gripper and method, simple / complex / total.
  local tally = {}
  local errors = 0
  for _, rec in ipairs(records) do
    if rec.error then errors = errors + 1 end
    local key = rec.gripper .. "/" .. rec.method
    local t = tally[key] or { simple_ok = 0, simple_n = 0, complex_ok = 0, complex_n = 0, mesh_ok = 0, mesh_n = 0,
      clutter_ok = 0, clutter_n = 0, errors = 0 }
    tally[key] = t
    local kind = rec.kind or (rec.complex and "complex" or "simple")
    t[kind .. "_n"] = t[kind .. "_n"] + 1
    if rec.success then t[kind .. "_ok"] = t[kind .. "_ok"] + 1 end
    if rec.error then t.errors = t.errors + 1 end
  end

  local wall = xg.time.now() - t_start
  local summary = {}
  local lines = {
    "# Table 2 (MuJoCo): grasp success in physics simulation, %",
    "",
    ("%d test objects (%d simple, %d complex%s) x %d random resting poses, one grasp per method, pose and gripper; "
      .. "success = lifted >= 5 cm and still held after a 1 s hold and a shake.%s"):format(#objects, n_simple,
      n_complex, #meshes > 0 and (", %d of your meshes from `%s`"):format(#meshes, opt.meshes) or "", opt.attempts,
      opt.clutter > 0 and (" Clutter (not in Total): %d scenes of 2-5 test objects, one grasp per scene, method and "
        .. "gripper; success = the target held as above and every other object within %g mm of where it lay."):format(
        opt.clutter, opt.disturb_mm) or ""),
    "",
  }
  local head, rule = "| Gripper |", "|---|"
  for _, m in ipairs(methods) do
    local l = METHODS[m].label
    head = head .. (" %s Simple | %s Complex |%s %s Total |%s"):format(l, l, #meshes > 0 and (" %s Meshes |"):format(l) or "",
      l, opt.clutter > 0 and (" %s Clutter |"):format(l) or "")
    rule = rule .. "---:|---:|" .. (#meshes > 0 and "---:|" or "") .. "---:|" .. (opt.clutter > 0 and "---:|" or "")
  end
  lines[#lines + 1] = head
  lines[#lines + 1] = rule
  local all = {}
  for _, g in ipairs(grippers) do
    local row = "| " .. g.name .. " |"
    summary[g.name] = {}
    for _, m in ipairs(methods) do
      local t = tally[g.name .. "/" .. m]
      local ok, n = t.simple_ok + t.complex_ok + t.mesh_ok, t.simple_n + t.complex_n + t.mesh_n
      summary[g.name][m] = { simple = t.simple_ok / math.max(1, t.simple_n), complex = t.complex_ok / math.max(1, t.complex_n),
        mesh = #meshes > 0 and t.mesh_ok / math.max(1, t.mesh_n) or nil, mesh_n = #meshes > 0 and t.mesh_n or nil,
        clutter = opt.clutter > 0 and t.clutter_ok / math.max(1, t.clutter_n) or nil,
        clutter_n = opt.clutter > 0 and t.clutter_n or nil,
        total = ok / math.max(1, n), simple_n = t.simple_n, complex_n = t.complex_n, errors = t.errors }
      row = row .. (" %s | %s |%s %s |%s"):format(pct(t.simple_ok, t.simple_n), pct(t.complex_ok, t.complex_n),
        #meshes > 0 and (" %s |"):format(pct(t.mesh_ok, t.mesh_n)) or "", pct(ok, n),
        opt.clutter > 0 and (" %s |"):format(pct(t.clutter_ok, t.clutter_n)) or "")
      local a = all[m] or { so = 0, sn = 0, co = 0, cn = 0, mo = 0, mn = 0, lo = 0, ln = 0 }
      all[m] = a
      a.so, a.sn, a.co, a.cn = a.so + t.simple_ok, a.sn + t.simple_n, a.co + t.complex_ok, a.cn + t.complex_n
      a.mo, a.mn = a.mo + t.mesh_ok, a.mn + t.mesh_n
      a.lo, a.ln = a.lo + t.clutter_ok, a.ln + t.clutter_n
    end
    lines[#lines + 1] = row
  end
  local row = "| **all** |"
  for _, m in ipairs(methods) do
    local a = all[m]
    row = row .. (" %s | %s |%s %s |%s"):format(pct(a.so, a.sn), pct(a.co, a.cn),
      #meshes > 0 and (" %s |"):format(pct(a.mo, a.mn)) or "", pct(a.so + a.co + a.mo, a.sn + a.cn + a.mn),
      opt.clutter > 0 and (" %s |"):format(pct(a.lo, a.ln)) or "")
  end
  lines[#lines + 1] = row
  lines[#lines + 1] = ""
  for _, m in ipairs(methods) do
    local ms = {}
    for _, rec in ipairs(records) do
      if rec.method == m and rec.ms then ms[#ms + 1] = rec.ms end
    end
    local t = #ms > 0 and (" Median %.1f ms per grasp."):format(cli.median(ms)) or ""
    lines[#lines + 1] = ("- %s: %s.%s"):format(METHODS[m].label, METHODS[m].note, t)
  end
  lines[#lines + 1] = ("- %d of %d trials could not run and count as failures (listed in results.json)."):format(errors, #records)
  lines[#lines + 1] = ("- Wall time %.0f s on %d thread(s)%s%s."):format(wall, xg.time.threads(),
    resumed > 0 and (", %d of %d (gripper, method) parts resumed from an earlier run"):format(resumed,
      #grippers * #methods) or "",
    (resumed > 0 and untimed == 0) and ("; all parts together took %.0f s"):format(part_seconds) or "")
  local md = table.concat(lines, "\n") .. "\n"

  xg.json.write(opt.out .. "/results.json", {
    format = "xgrasp-eval-table2", model = model_dir, search_model = ctx.search_dir, grconvnet = ctx.grconvnet and ctx.grconvnet_dir, methods = methods, objects = #objects, simple = n_simple,
    complex = n_complex, meshes = meshes, meshes_dir = opt.meshes, units = opt.units, clutter = opt.clutter,
    disturb_mm = opt.disturb_mm, attempts = opt.attempts, seed = opt.seed, force_n = opt.force_n, density_kg_m3 = opt.density,
    width_margin = opt.width_margin, wall_s = wall, threads = xg.time.threads(), errors = errors,
    summary = summary, trials = records,
  })
  cli.write_text(opt.out .. "/table2.md", md)
  io.write(md)
  print("wrote     " .. opt.out .. "/results.json, " .. opt.out .. "/table2.md")
end
