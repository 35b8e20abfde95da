-- Design sweep: vary a spec gripper's stroke, pads or band and measure the success on the same scenes
local cli = require("cli")
local edit = require("spec_edit")
local progress = require("progress")
local predictors = require("predictors")

local param_help = {}
for name, what in pairs(edit.params) do param_help[#param_help + 1] = ("  %-14s %s"):format(name, what) end
table.sort(param_help)

local opt = cli.parse({
  command = "sweep",
  usage = "--gripper SPEC --param NAME=FROM:TO:STEP [--param ...] [--scenes 100] [--seed 40000]\n" ..
    "        [--method search|truth] [--families LIST] [--physics] --out DIR",
  summary = "Makes a spec gripper for every value (every combination, with several --param) of the design\n" ..
    "parameters, written to OUT/grippers/ as spec files, and measures each on the same single-object\n" ..
    "test scenes: --method search (default) predicts with the shipped scene network and judges by the\n" ..
    "decision rule on the true masks; truth asks whether any action of the gripper passes on the true\n" ..
    "masks (what the design allows, without perception). With --physics every predicted grasp is also\n" ..
    "tried in MuJoCo. Writes sweep.csv, sweep.json and sweep.png (success with its 95 % Wilson\n" ..
    "interval against the parameter, per object family).",
  options = {
    { "gripper", arg = "SPEC", help = "spec gripper (name or .lua path)", required = true },
    { "param", arg = "NAME=FROM:TO:STEP", help = "a parameter and its values (repeatable)", multi = true, required = true },
    { "scenes", arg = "N", help = "single-object scenes", default = 100, type = "integer", min = 1, max = 100000 },
    { "seed", arg = "S", help = "first scene seed (test objects)", default = 40000, type = "integer", min = 0 },
    { "method", arg = "NAME", help = "search or truth", default = "search", choices = { "search", "truth" } },
    { "families", arg = "LIST", help = "only scenes whose object is of these families (xg.object.families)" },
    { "physics", help = "also try every grasp in MuJoCo", flag = true },
    { "plot-families", arg = "N", help = "families drawn in sweep.png, the most frequent first (all are in the csv)", default = 6, type = "integer", min = 1, max = 100 },
    { "out", arg = "DIR", help = "output folder", required = true },
  },
  epilog = "Parameters:\n" .. table.concat(param_help, "\n"),
}, arg)

-- The parameter grid.
local params = {}
for _, text in ipairs(opt.param) do
  local name, from, to, step = text:match("^([%w_]+)=([%d.eE+-]+):([%d.eE+-]+):([%d.eE+-]+)$")
  from, to, step = tonumber(from), tonumber(to), tonumber(step)
  if not name or not from or not to or not step then
    cli.fail("sweep", ("--param expects NAME=FROM:TO:STEP, got '%s'"):format(text))
  end
  if not edit.params[name] then cli.fail("sweep", ("--param: unknown parameter '%s' (see --help)"):format(name)) end
  if step <= 0 or to < from then cli.fail("sweep", ("--param %s: need FROM <= TO and STEP > 0"):format(name)) end
  local values = {}
  for k = 0, math.floor((to - from) / step + 1e-9) do values[#values + 1] = from + k * step end
  if #values > 200 then cli.fail("sweep", ("--param %s: %d values, at most 200"):format(name, #values)) end
  params[#params + 1] = { name = name, values = values }
end
local combos = { {} }
for _, p in ipairs(params) do
  local next_combos = {}
  for _, c in ipairs(combos) do
    for _, v in ipairs(p.values) do
      local n = {}
      for k, x in pairs(c) do n[k] = x end
      n[p.name] = v
      next_combos[#next_combos + 1] = n
    end
  end
  combos = next_combos
end
if #combos > 1000 then cli.fail("sweep", ("%d gripper variants, at most 1000"):format(#combos)) end

local ok, base = pcall(xg.gripper.file_table, opt.gripper)
if not ok then
  io.stderr:write("xgrasp sweep: " .. tostring(base) .. "\n")
  xg.exit(1)
end
xg.fs.mkdir(opt.out)
xg.fs.mkdir(opt.out .. "/grippers")

-- The variants as spec files, loaded (and so checked).
local res_mm = 1.5
local variants = {}
for _, c in ipairs(combos) do
  local label = {}
  for _, p in ipairs(params) do label[#label + 1] = ("%s%g"):format(p.name:gsub("_mm$", ""), c[p.name]) end
  local name = base.name .. "-" .. table.concat(label, "-")
  local okv, spec = pcall(edit.apply, base, c)
  if not okv then cli.fail("sweep", tostring(spec)) end
  spec.name = name
  spec.source = (base.source or "") .. "; xgrasp sweep: " .. table.concat(label, ", ")
  local path = opt.out .. "/grippers/" .. name .. ".lua"
  edit.write(spec, path, "made by xgrasp sweep from " .. base.name)
  local okg, g = pcall(xg.gripper.load, path)
  if not okg then cli.fail("sweep", ("variant %s: %s"):format(name, tostring(g))) end
  local atlas = g:atlas({ res_mm = res_mm })
  variants[#variants + 1] = { name = name, values = c, gripper = g, atlas = atlas, rule = xg.label.rule(atlas) }
end

-- The scenes: single-object test scenes, filtered by family.
local wanted = opt.families and {} or nil
if wanted then for _, f in ipairs(cli.list(opt.families)) do wanted[f] = true end end
local scenes = {}
local seed = opt.seed
while #scenes < opt.scenes do
  if seed > opt.seed + 100 * opt.scenes then
    cli.fail("sweep", ("only %d scenes of families %s in %d seeds"):format(#scenes, opt.families, 100 * opt.scenes))
  end
  local scene_opts = { split = "test", seed = seed, max_objects = 1, res_mm = res_mm, camera = false }
  local world, scene
  if opt.physics then
    world = xg.sim.synthetic(scene_opts)
    scene = world:scene()
  else
    scene = xg.scene.synthetic(scene_opts)
  end
  local family = scene:objects()[1].family
  if not wanted or wanted[family] then scenes[#scenes + 1] = { seed = seed, scene = scene, world = world, family = family } end
  seed = seed + 1
end

local predictor = opt.method == "search" and predictors.load({ method = "search" })
  or xg.predictor.load({ method = "truth", res_mm = res_mm })
local search_opts = opt.method == "search" and predictors.options({ method = "search" }, { top_k = 1 })
  or { top_k = 1, grow_px = 0, shrink_px = 0, stride_px = 2, max_points = 0 }

-- Successes per variant and family ("all" too).
local bar = progress.new(#scenes * #variants, "sweep", "grasps")
local counts = {}
for _, s in ipairs(scenes) do
  s.analysis = predictor:analyse(s.scene)
  for _, v in ipairs(variants) do
    local o = {}
    for k, x in pairs(search_opts) do o[k] = x end
    o.analysis = s.analysis
    local g = predictor:predict(s.scene, v.atlas, o)
    local pass = g.feasible and v.rule:check(s.scene, g.point_px[1], g.point_px[2], g.angle_index, g.width_index).passes or false
    local lifted
    if opt.physics then
      lifted = false
      if g.feasible then lifted = xg.sim.trial(s.world, v.gripper, g).success end
    end
    for _, fam in ipairs({ s.family, "all" }) do
      counts[v.name] = counts[v.name] or {}
      local c = counts[v.name][fam] or { n = 0, ok = 0, lifted = 0 }
      c.n = c.n + 1
      if pass then c.ok = c.ok + 1 end
      if lifted then c.lifted = c.lifted + 1 end
      counts[v.name][fam] = c
    end
    bar:step()
  end
end
bar:finish()

-- Wilson 95 % interval of k successes in n.
local function wilson(k, n)
  if n == 0 then return 0 / 0, 0 / 0 end
  local z, p = 1.96, k / n
  local d = 1 + z * z / n
  local centre = (p + z * z / (2 * n)) / d
  local half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
  return math.max(0, centre - half), math.min(1, centre + half)
end

local families = { "all" }
do
  local seen = {}
  for _, s in ipairs(scenes) do
    if not seen[s.family] then
      seen[s.family] = true
      families[#families + 1] = s.family
    end
  end
  table.sort(families, function(a, b) if a == "all" or b == "all" then return a == "all" end return a < b end)
end

local header = {}
for _, p in ipairs(params) do header[#header + 1] = p.name end
for _, h in ipairs({ "family", "scenes", "success", "ci95_lo", "ci95_hi" }) do header[#header + 1] = h end
if opt.physics then for _, h in ipairs({ "lifted", "lifted_ci95_lo", "lifted_ci95_hi" }) do header[#header + 1] = h end end
local csv, rows = { table.concat(header, ",") }, {}
for _, v in ipairs(variants) do
  for _, fam in ipairs(families) do
    local c = counts[v.name][fam]
    if c then
      local lo, hi = wilson(c.ok, c.n)
      local row = { gripper = v.name, values = v.values, family = fam, scenes = c.n, success = c.ok / c.n,
        ci95 = { lo, hi } }
      local cells = {}
      for _, p in ipairs(params) do cells[#cells + 1] = ("%g"):format(v.values[p.name]) end
      for _, x in ipairs({ fam, tostring(c.n), ("%.4f"):format(c.ok / c.n), ("%.4f"):format(lo), ("%.4f"):format(hi) }) do
        cells[#cells + 1] = x
      end
      if opt.physics then
        local plo, phi = wilson(c.lifted, c.n)
        row.lifted, row.lifted_ci95 = c.lifted / c.n, { plo, phi }
        for _, x in ipairs({ ("%.4f"):format(c.lifted / c.n), ("%.4f"):format(plo), ("%.4f"):format(phi) }) do cells[#cells + 1] = x end
      end
      csv[#csv + 1] = table.concat(cells, ",")
      rows[#rows + 1] = row
    end
  end
end
cli.write_text(opt.out .. "/sweep.csv", table.concat(csv, "\n") .. "\n")
local scene_seeds = {}
for _, s in ipairs(scenes) do scene_seeds[#scene_seeds + 1] = s.seed end
xg.json.write(opt.out .. "/sweep.json", { gripper = base.name, method = opt.method, physics = opt.physics,
  params = params, scenes = scene_seeds, rows = rows })

-- The plot: success against the first parameter, one line per family (with several parameters,
-- one line per value of the others, all families together), the 95 % interval of "all" as two more lines.
local first = params[1].name
local series = {}
local function line(name, filter, fam, field)
  local x, y = {}, {}
  for _, r in ipairs(rows) do
    if r.family == fam and filter(r) then
      x[#x + 1] = r.values[first]
      local v = r.success
      if field == "lo" then v = r.ci95[1] elseif field == "hi" then v = r.ci95[2]
      elseif field == "lifted" then v = r.lifted elseif field == "lifted_lo" then v = r.lifted_ci95[1]
      elseif field == "lifted_hi" then v = r.lifted_ci95[2] end
      y[#y + 1] = 100 * v
    end
  end
  series[#series + 1] = { name = name, x = x, y = y }
end
if #params == 1 then
  local by_count = {}
  for _, fam in ipairs(families) do
    if fam ~= "all" then by_count[#by_count + 1] = fam end
  end
  local n_of = {}
  for _, s in ipairs(scenes) do n_of[s.family] = (n_of[s.family] or 0) + 1 end
  table.sort(by_count, function(a, b) if n_of[a] ~= n_of[b] then return n_of[a] > n_of[b] end return a < b end)
  line(("all (%d)"):format(#scenes), function() return true end, "all")
  line("all, 95 % low", function() return true end, "all", "lo")
  line("all, 95 % high", function() return true end, "all", "hi")
  if opt.physics then
    line("all, lifted in MuJoCo", function() return true end, "all", "lifted")
    line("lifted, 95 % low", function() return true end, "all", "lifted_lo")
    line("lifted, 95 % high", function() return true end, "all", "lifted_hi")
  end
  for k = 1, math.min(opt.plot_families, #by_count) do
    line(("%s (%d)"):format(by_count[k], n_of[by_count[k]]), function() return true end, by_count[k])
  end
else
  local seen = {}
  for _, r in ipairs(rows) do
    local key = {}
    for k = 2, #params do key[#key + 1] = ("%s=%g"):format(params[k].name, r.values[params[k].name]) end
    key = table.concat(key, " ")
    if not seen[key] then
      seen[key] = true
      local values = r.values
      line(key, function(q)
        for k = 2, #params do
          if q.values[params[k].name] ~= values[params[k].name] then return false end
        end
        return true
      end, "all")
    end
  end
end
xg.viz.plot({ series = series, title = ("%s, %d scenes: rule (%s)%s"):format(base.name, #scenes, opt.method,
  opt.physics and " and MuJoCo lift" or ""),
  x_label = first, y_label = "success %", width = 720, height = 460 }):save(opt.out .. "/sweep.png")

print(("%-32s %8s %8s %17s"):format("variant", "scenes", "success", "95 % interval"))
for _, r in ipairs(rows) do
  if r.family == "all" then
    print(("%-32s %8d %7.1f%% %7.1f-%5.1f %%%s"):format(r.gripper, r.scenes, 100 * r.success, 100 * r.ci95[1], 100 * r.ci95[2],
      opt.physics and ("   lifted %.1f %%"):format(100 * r.lifted) or ""))
  end
end
print("wrote     " .. opt.out .. "/sweep.csv, sweep.json, sweep.png, grippers/")
