-- t-SNE of AWP embeddings: xgrasp viz tsne --scenes DIR --gripper G --out F.png (see --help)
local cli = require("cli")
local models = require("models")
local progress = require("progress")

local COMMAND = "viz tsne"

-- Scene folders under `dir`: a dataset (dir/dataset.json, complete scenes under dir/scenes), one
-- scene folder (dir/scene.json), or a folder of scene folders.
local function scene_dirs(dir)
  if not xg.fs.exists(dir) then cli.fail(COMMAND, ("--scenes '%s' does not exist"):format(dir)) end
  if xg.fs.exists(dir .. "/scene.json") then return { dir }, false end
  local dataset = xg.fs.exists(dir .. "/dataset.json")
  local root = dataset and dir .. "/scenes" or dir
  local out = {}
  for _, name in ipairs(xg.fs.list(root)) do
    local d = root .. "/" .. name
    if xg.fs.exists(d .. "/scene.json") and (not dataset or xg.fs.exists(d .. "/manifest.json")) then
      out[#out + 1] = d
    end
  end
  if #out == 0 then cli.fail(COMMAND, ("no scene folders in '%s'"):format(dir)) end
  return out, dataset
end

-- Candidate grasp points of a scene: the labelled points of labels-NAME.xgl when the dataset has
-- them for this gripper, else every 3rd pixel on an object.
local function candidate_points(scene, dir, gripper_name)
  local labels = dir .. "/labels-" .. gripper_name .. ".xgl"
  local out = {}
  if xg.fs.exists(labels) then
    for _, p in ipairs(xg.dataset.labels(labels).points) do
      out[#out + 1] = { u = p[1], v = p[2], feasible = p[4] }
    end
    return out, true
  end
  local mask = scene:mask()
  for v = 0, mask:height() - 1, 3 do
    for u = 0, mask:width() - 1, 3 do
      if mask:get(u, v) > 0 then out[#out + 1] = { u = u, v = v } end
    end
  end
  return out, false
end

-- Fisher-Yates with Lua's seeded generator: the same order for the same seed.
local function shuffle(list, seed)
  math.randomseed(seed)
  for k = #list, 2, -1 do
    local j = math.random(k)
    list[k], list[j] = list[j], list[k]
  end
  return list
end

local function write_atomic(path, text)
  local ok, err = pcall(cli.write_text, path, text)
  if not ok then cli.fail(COMMAND, err) end
end

return function(argv)
  local opt = cli.parse({
    command = COMMAND,
    usage = "--scenes DIR --gripper G --out F.png [--model DIR] [--points N] [--dims 2|3] " ..
      "[--colour feasible|q] [--seed S]",
    summary = "Picks N grasp points from labelled scenes, takes the model's 864 AWP embeddings at each\n" ..
      "(one per action: 72 angles x 12 widths), embeds all N x 864 of them with Barnes-Hut t-SNE\n" ..
      "and draws them coloured by the decision rule's verdict for the gripper (feasible /\n" ..
      "infeasible) or by the quality q (0 when infeasible), like the paper's Fig. 6. A model whose\n" ..
      "embeddings separate the feasible actions shows them as their own clusters.\n" ..
      "--scenes takes a dataset folder (xgrasp dataset: its labelled points for the gripper are\n" ..
      "used), one scene folder or a folder of scene folders (xgrasp scene: points on the objects);\n" ..
      "the labels are computed with the rule (they equal the dataset's). Points with at least one\n" ..
      "feasible action are preferred, spread over the scenes in turn. Also writes the coordinates\n" ..
      "as CSV (--csv, default: the PNG's name with .csv).",
    options = {
      { "scenes", arg = "DIR", help = "dataset, scene folder or folder of scene folders", required = true },
      { "gripper", arg = "NAME|PATH", help = "gripper whose labels colour the points", required = true },
      { "out", arg = "FILE.png", help = "image to write", required = true },
      { "model", arg = "DIR", help = "model folder", default = models.default },
      { "points", arg = "N", help = "grasp points (each gives 864 embeddings)", default = 6, type = "integer", min = 1, max = 200 },
      { "dims", arg = "2|3", help = "t-SNE dimension (3: rendered in 3D)", default = 2, type = "integer", min = 2, max = 3 },
      { "colour", arg = "feasible|q", help = "colour by the rule's verdict or by quality q", default = "feasible" },
      { "seed", arg = "S", help = "point choice and t-SNE start", default = 1, type = "integer", min = 0 },
      { "perplexity", arg = "P", help = "t-SNE perplexity (needs more than 3P + 1 embeddings)", default = 30, type = "number", min = 1 },
      { "iterations", arg = "N", help = "t-SNE gradient steps", default = 1000, type = "integer", min = 1, max = 100000 },
      { "azimuth", arg = "DEG", help = "3D view: azimuth around the vertical axis", default = -60, type = "number" },
      { "elevation", arg = "DEG", help = "3D view: elevation", default = 30, type = "number", min = -90, max = 90 },
      { "width", arg = "PX", help = "image width", default = 800, type = "integer", min = 240, max = 8192 },
      { "height", arg = "PX", help = "image height", default = 600, type = "integer", min = 180, max = 8192 },
      { "csv", arg = "FILE", help = "coordinates as CSV (default: --out with .csv)" },
    },
  }, argv)
  if opt.colour ~= "feasible" and opt.colour ~= "q" then
    cli.fail(COMMAND, ("--colour must be feasible or q, got '%s'"):format(opt.colour))
  end
  if not opt.out:match("%.png$") then cli.fail(COMMAND, "--out must name a .png file") end
  local csv_path = opt.csv or opt.out:gsub("%.png$", ".csv")

  local model = xg.model.load(models.resolve(opt.model))
  local res_mm = model:meta().mm_per_px
  local gripper = xg.gripper.load(opt.gripper)
  local atlas = gripper:atlas({ res_mm = res_mm })
  local rule = xg.label.rule(atlas)

  -- Candidate points per scene, feasible ones first (each group in seeded order).
  local dirs = scene_dirs(opt.scenes)
  local per_scene = {}
  for k, dir in ipairs(dirs) do
    local scene = xg.scene.load(dir)
    if math.abs(scene:mm_per_px() - res_mm) > 1e-9 then
      cli.fail(COMMAND, ("scene '%s' is at %.3f mm/px, the model at %.3f mm/px"):format(dir,
        scene:mm_per_px(), res_mm))
    end
    local points, labelled = candidate_points(scene, dir, gripper:name())
    shuffle(points, opt.seed * 1000 + k)
    if labelled then  -- feasible points first, keeping the seeded order within each group
      local good, rest = {}, {}
      for _, p in ipairs(points) do
        local list = p.feasible > 0 and good or rest
        list[#list + 1] = p
      end
      points = good
      for _, p in ipairs(rest) do points[#points + 1] = p end
    end
    per_scene[k] = { dir = dir, scene = scene, points = points, next = 1 }
  end

  -- Round-robin over the scenes; without labels, a point is kept when some action is feasible
  -- (tried in order, at most 40 per scene), else the first tried is kept as a fallback.
  local chosen, embeddings = {}, {}
  local bar = progress.new(opt.points, "embeddings", "points")
  local exhausted = 0
  while #chosen < opt.points and exhausted < #per_scene do
    exhausted = 0
    for _, s in ipairs(per_scene) do
      if #chosen >= opt.points then break end
      local pick, feasible, q
      local tries = 0
      while s.next <= #s.points and tries < 40 do
        local p = s.points[s.next]
        s.next = s.next + 1
        tries = tries + 1
        local f, qq = xg.viz.action_labels(rule, s.scene, p.u, p.v)
        local count = 0
        for a = 1, 864 do if f[a] then count = count + 1 end end
        if p.feasible and p.feasible ~= count then
          cli.fail(COMMAND, ("%s: the labels give %d feasible actions at (%d, %d), the rule %d; " ..
            "was the gripper changed after labelling?"):format(s.dir, p.feasible, p.u, p.v, count))
        end
        if pick == nil or (count > 0 and not pick.ok) then
          pick, feasible, q = { u = p.u, v = p.v, ok = count > 0, count = count }, f, qq
        end
        if count > 0 or p.feasible ~= nil then break end
      end
      if pick == nil then
        exhausted = exhausted + 1
      else
        embeddings[#embeddings + 1] = model:embeddings(s.scene, pick.u, pick.v, atlas)
        chosen[#chosen + 1] = { dir = s.dir, u = pick.u, v = pick.v, count = pick.count,
          feasible = feasible, q = q }
        bar:step()
      end
    end
  end
  bar:finish()
  if #chosen < opt.points then
    print(("viz tsne: only %d grasp points in %s (asked for %d)"):format(#chosen, opt.scenes, opt.points))
  end

  local n = #chosen * 864
  local iterations = progress.new(opt.iterations, "t-SNE " .. n .. " embeddings", "steps")
  local coords, info = xg.viz.tsne(embeddings, { dims = opt.dims, perplexity = opt.perplexity,
    iterations = opt.iterations, seed = opt.seed,
    progress = function(done) iterations:set(done) end })
  iterations:finish()

  local classes, values, feasible_total = {}, {}, 0
  for _, c in ipairs(chosen) do
    for a = 1, 864 do
      classes[#classes + 1] = c.feasible[a]
      values[#values + 1] = c.q[a]
      if c.feasible[a] then feasible_total = feasible_total + 1 end
    end
  end
  local title = ("AWP embeddings, %s: %d points x 864 actions"):format(gripper:name(), #chosen)
  local style = { dims = opt.dims, title = title, width = opt.width, height = opt.height,
    azimuth = opt.azimuth, elevation = opt.elevation, point_px = 2 }
  if opt.colour == "feasible" then
    style.classes = classes
    style.class_names = { "infeasible", "feasible" }
    style.colours = { { 170, 170, 170 }, { 214, 39, 40 } }
  else
    style.values = values
    style.value_label = "q"
    style.value_min, style.value_max = 0, 1
  end
  local img = xg.viz.scatter(coords, style)
  img:save(opt.out)

  local lines = { "point,scene,u,v,action,angle_index,width_index,feasible,q," ..
    (opt.dims == 3 and "x,y,z" or "x,y") }
  local row = 0
  for k, c in ipairs(chosen) do
    for a = 0, 863 do
      local xyz = coords:row(row)
      local cells = { k - 1, c.dir:match("([^/]+)$"), c.u, c.v, a, a // 12, a % 12,
        c.feasible[a + 1] and 1 or 0, ("%.4f"):format(c.q[a + 1]) }
      for d = 1, opt.dims do cells[#cells + 1] = ("%.5f"):format(xyz[d]) end
      lines[#lines + 1] = table.concat(cells, ",")
      row = row + 1
    end
  end
  write_atomic(csv_path, table.concat(lines, "\n") .. "\n")
  print(("viz tsne: %d embeddings (%d feasible) from %d points, KL %.3f, t-SNE %.1f s"):format(n,
    feasible_total, #chosen, info.kl, info.seconds_affinities + info.seconds_optimise))
  print("image     " .. opt.out)
  print("csv       " .. csv_path)
end
