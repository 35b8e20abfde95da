-- methods: the grasp methods the evaluation scripts compare, behind one interface.
--
--   local m = methods.get("centroid_awp")          -- error naming the bad name otherwise
--   local ctx = methods.context{methods = {m}, model = DIR, width_margin = 1}
--   local grasp = m.predict(ctx, scene, g)         -- g = {name =, atlas =, rule =}
--   -- grasp = {point_px = {u, v}, angle_index, width_index, ms, ...}
--
-- Inputs are what a robot has: the canonical scene's RGB and height. Only `rule` (marked
-- reference = true, oracle = true) reads the ground-truth object masks. ms is the method's wall
-- time for that grasp; work shared by every gripper of one scene (the PCL segmentation) is done
-- once per scene and its time added to each gripper's grasp, as if each ran alone.
local M = {}

-- PCL segmentation of the canonical height map (xg.scene.segment): points above 2 mm, the
-- implied walls between pixels, Euclidean clusters within 2 pixels. 2 mm keeps thin flat objects
-- (spatulas) that the 5 mm camera-cloud default drops.
M.segmentation = { min_height_mm = 2, walls = true }

local function now() return xg.time.now() end

-- The shipped GR-ConvNet baseline (trained on 2f-v1 labels only, docs/baselines.md).
M.grconvnet_default = "assets/models/grconvnet"

-- The context's GR-ConvNet, loaded on first use from ctx.grconvnet_dir (or the shipped one) when
-- methods.context did not load it.
local function grconvnet_of(ctx)
  if not ctx.grconvnet then
    ctx.grconvnet = xg.grconvnet.load(require("models").resolve(ctx.grconvnet_dir or M.grconvnet_default))
  end
  return ctx.grconvnet
end

-- GR-ConvNet never sees the gripper: its point, angle and predicted opening come from one forward
-- pass per scene (cached, weak keys, with the time it took); only the opening's nearest width
-- index W(j) depends on the gripper. Each gripper's grasp is charged the whole pass, as if it ran
-- alone.
local grconv_cache = setmetatable({}, { __mode = "k" })
local function grconvnet_grasp(ctx, scene, atlas)
  local c = grconv_cache[scene]
  if not c then
    local t0 = now()
    local p = grconvnet_of(ctx):predict(scene, atlas)
    c = { p = p, ms = 1000 * (now() - t0) }
    grconv_cache[scene] = c
  end
  local p = c.p
  local best_j, best_d = 0, math.huge
  for j = 0, 11 do
    local d = math.abs(atlas:width_mm(j) - p.predicted_width_mm)
    if d < best_d then best_j, best_d = j, d end
  end
  return { point_px = p.point_px, angle_index = p.angle_index, width_index = best_j, score = p.score,
    predicted_width_mm = p.predicted_width_mm, model_ms = p.timing_ms.total }, c.ms
end

-- The segmentation of a scene, cached per scene (weak keys) with the time it took.
local seg_cache = setmetatable({}, { __mode = "k" })
local function segmented(scene)
  local s = seg_cache[scene]
  if not s then
    local t0 = now()
    local seg_scene, labels, segments = xg.scene.segment(scene, M.segmentation)
    local kept = {}
    for _, g in ipairs(segments) do
      if g.pixels > 0 then kept[#kept + 1] = g end
    end
    s = { scene = seg_scene, labels = labels, segments = kept, ms = 1000 * (now() - t0) }
    seg_cache[scene] = s
  end
  return s
end

-- The grid points (every stride px) on the segments, computed once per scene.
local function segment_points(s, stride)
  if s.points then return s.points, s.points_ms end
  local t0 = now()
  local pts = {}
  local w, h = s.labels:width(), s.labels:height()
  for v = 0, h - 1, stride do
    for u = 0, w - 1, stride do
      if s.labels:get(u, v) > 0 then pts[#pts + 1] = { u, v } end
    end
  end
  s.points, s.points_ms = pts, 1000 * (now() - t0)
  return s.points, s.points_ms
end

-- Middle of the longest circular run of true entries in feasible[0..71]; nil when none.
local function middle_of_longest_run(feasible)
  local all = true
  for i = 0, 71 do all = all and feasible[i] end
  if all then return 0 end
  local best_len, best_mid = 0, nil
  for start = 0, 71 do
    if feasible[start] and not feasible[(start + 71) % 72] then
      local len = 0
      while len < 72 and feasible[(start + len) % 72] do len = len + 1 end
      if len > best_len then best_len, best_mid = len, (start + (len - 1) // 2) % 72 end
    end
  end
  return best_mid
end

local registry = {
  xgrasp = {
    label = "XGrasp",
    note = "the model (GPP + AWP) on the scene, top-1 action, width margin as --width-margin",
    needs_model = true,
    predict = function(ctx, scene, g)
      local t0 = now()
      local p = ctx.model:predict(scene, g.atlas, { top_k = 1, width_margin = ctx.width_margin, pick = "nearest" })
      return { point_px = p.point_px, angle_index = p.angle_index, width_index = p.width_index,
        ms = 1000 * (now() - t0), model_ms = p.timing_ms.total }
    end,
  },
  centroid_awp = {
    label = "Centroid + AWP",
    note = "the centroid of each PCL segment of the height map (xg.scene.segment) as candidate point, "
      .. "the AWP at each; the point whose first-ranked action is nearest the prototype wins, width "
      .. "margin as XGrasp's",
    needs_model = true,
    predict = function(ctx, scene, g)
      local s = segmented(scene)
      local t0 = now()
      local best
      for _, seg in ipairs(s.segments) do
        local u = math.floor(seg.centroid_px[1] + 0.5)
        local v = math.floor(seg.centroid_px[2] + 0.5)
        local _, ranking, distances = ctx.model:embeddings(scene, u, v, g.atlas)
        if not ranking then error("methods centroid_awp: the model is untrained (no prototype)") end
        local a = ranking[1]
        local d = distances:get(a, 0)
        if not best or d < best.distance then
          best = { point_px = { u, v }, angle_index = a // 12, width_index = math.min(11, a % 12 + ctx.width_margin),
            awp_width_index = a % 12, distance = d }
        end
      end
      if not best then  -- nothing above the table: the scene centre, as a method without objects would
        best = { point_px = { scene:width() // 2, scene:height() // 2 }, angle_index = 0, width_index = 11,
          no_segment = true }
      end
      -- The segmentation ran once for all grippers; count it in full for each.
      best.ms = 1000 * (now() - t0) + s.ms
      best.segments = #s.segments
      return best
    end,
  },
  grconvnet = {
    label = "GR-ConvNet",
    note = "the GR-ConvNet baseline trained on 2f-v1 labels only (xg.grconvnet): the argmax of its smoothed "
      .. "quality map, its angle (atan2(sin 2θ, cos 2θ) / 2, nearest 5° index) and its width in mm mapped to the "
      .. "gripper's nearest width index; it never sees the gripper",
    needs_grconvnet = true,
    predict = function(ctx, scene, g)
      local t0 = now()
      local grasp, net_ms = grconvnet_grasp(ctx, scene, g.atlas)
      grasp.ms = net_ms + 1000 * (now() - t0)
      return grasp
    end,
  },
  grconvnet_awp = {
    label = "GR-ConvNet + AWP",
    note = "GR-ConvNet's grasp point, then the XGrasp AWP there (model:embeddings): the action nearest the "
      .. "prototype, width margin as XGrasp's",
    needs_model = true,
    needs_grconvnet = true,
    predict = function(ctx, scene, g)
      local t0 = now()
      local p, net_ms = grconvnet_grasp(ctx, scene, g.atlas)
      local _, ranking, distances = ctx.model:embeddings(scene, p.point_px, g.atlas)
      if #ranking == 0 then error("methods grconvnet_awp: the model is untrained (no prototype)") end
      local a = ranking[1]
      return { point_px = p.point_px, angle_index = a // 12, width_index = math.min(11, a % 12 + ctx.width_margin),
        awp_width_index = a % 12, distance = distances:get(a, 0), score = p.score,
        ms = net_ms + 1000 * (now() - t0) }
    end,
  },
  analytic_pcl = {
    label = "Analytic (PCL masks)",
    note = "exhaustive decision-rule search on the PCL segments: R1-R3 for all 864 actions at every "
      .. "3rd pixel of every segment, the point with most feasible actions, its smallest feasible "
      .. "width, the middle of the longest run of feasible angles",
    predict = function(ctx, scene, g)
      local s = segmented(scene)
      local pts, pts_ms = segment_points(s, ctx.analytic_stride_px or 3)
      local t0 = now()
      local best
      if #pts > 0 then
        local r = g.rule:label(s.scene, { points = pts, threads = ctx.threads or 0 })
        local n_best, k_best = 0, nil
        for k, n in ipairs(r.feasible) do
          if n > n_best then n_best, k_best = n, k end
        end
        if k_best then
          local u, v = pts[k_best][1], pts[k_best][2]
          for j = 0, 11 do
            local feasible, any = {}, false
            for i = 0, 71 do
              feasible[i] = g.rule:check(s.scene, u, v, i, j)
              any = any or feasible[i]
            end
            if any then
              best = { point_px = { u, v }, angle_index = middle_of_longest_run(feasible), width_index = j,
                feasible_actions = n_best, points = #pts }
              break
            end
          end
        end
      end
      if not best then  -- nothing feasible anywhere: the largest segment's centroid (or the centre)
        local c = s.segments[1] and s.segments[1].centroid_px or { scene:width() / 2, scene:height() / 2 }
        best = { point_px = { math.floor(c[1] + 0.5), math.floor(c[2] + 0.5) }, angle_index = 0, width_index = 11,
          feasible_actions = 0, points = #pts }
      end
      -- The segmentation and the point grid ran once for all grippers; count them in full for each.
      best.ms = 1000 * (now() - t0) + s.ms + pts_ms
      return best
    end,
  },
  rule = {
    label = "Rule (GT masks)",
    note = "reference, not a method: the decision rule searched near the first object's centroid on the "
      .. "ground-truth masks (xg.sim.rule_grasp), an oracle",
    reference = true,
    oracle = true,
    predict = function(ctx, scene, g)
      local t0 = now()
      local r = xg.sim.rule_grasp(g.rule, ctx.world or scene)
      return { point_px = r.point_px, angle_index = r.angle_index, width_index = r.width_index,
        ms = 1000 * (now() - t0), feasible_actions = r.feasible_actions }
    end,
  },
}

-- The names, in the order tables list them.
M.names = { "xgrasp", "centroid_awp", "grconvnet", "grconvnet_awp", "analytic_pcl", "rule" }

-- methods.get(name) -> method {name, label, note, needs_model, reference, oracle, predict}
function M.get(name)
  local m = registry[name]
  if not m then
    error(("methods.get: unknown method '%s' (available: %s)"):format(tostring(name), table.concat(M.names, ", ")), 2)
  end
  m.name = name
  return m
end

-- methods.parse("a,b", "eval --table 1") -> {method, ...}; fails (cli.fail) naming a bad name.
function M.parse(list, command)
  local cli = require("cli")
  local out = {}
  for _, name in ipairs(cli.list(list)) do
    if not registry[name] then
      cli.fail(command, ("--methods: unknown method '%s' (available: %s)"):format(name, table.concat(M.names, ", ")))
    end
    out[#out + 1] = M.get(name)
  end
  if #out == 0 then cli.fail(command, "--methods: no method given") end
  return out
end

-- Whether any of the methods needs the model.
function M.need_model(list)
  for _, m in ipairs(list) do
    if m.needs_model then return true end
  end
  return false
end

-- Whether any of the methods needs the GR-ConvNet.
function M.need_grconvnet(list)
  for _, m in ipairs(list) do
    if m.needs_grconvnet then return true end
  end
  return false
end

-- methods.context{methods = {method, ...}, model = DIR | Model, grconvnet = DIR | GrConvNet,
--   width_margin = 1, threads = 0} -> ctx
-- What the methods' predict functions share: the XGrasp model when a method needs it (a folder
-- resolved like --model, default models.default), the GR-ConvNet when one needs it (default
-- methods.grconvnet_default, assets/models/grconvnet), the width margin and the rule threads.
-- ctx.model_dir, ctx.grconvnet_dir say where they came from; ctx.mm_per_px is the resolution the
-- scenes must have (1.5 when no network is loaded). Two networks of different resolutions are an
-- error naming both.
function M.context(o)
  o = o or {}
  local models = require("models")
  local list = o.methods or {}
  local ctx = { width_margin = o.width_margin or 1, threads = o.threads or 0, mm_per_px = 1.5 }
  local res
  if type(o.model) == "userdata" then
    ctx.model = o.model
  elseif M.need_model(list) then
    ctx.model_dir = models.resolve(o.model or models.default)
    ctx.model = xg.model.load(ctx.model_dir)
  end
  if ctx.model then res = ctx.model:meta().mm_per_px end
  if type(o.grconvnet) == "userdata" then
    ctx.grconvnet = o.grconvnet
  else
    ctx.grconvnet_dir = models.resolve(o.grconvnet or M.grconvnet_default)
    if M.need_grconvnet(list) then ctx.grconvnet = xg.grconvnet.load(ctx.grconvnet_dir) end
  end
  if ctx.grconvnet then
    local g = ctx.grconvnet:meta().mm_per_px
    if res and math.abs(res - g) > 1e-9 then
      error(("methods.context: the model is at %g mm/px, the GR-ConvNet at %g mm/px"):format(res, g), 2)
    end
    res = res or g
  end
  ctx.mm_per_px = res or ctx.mm_per_px
  return ctx
end

return M
