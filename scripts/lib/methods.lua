-- methods: the grasp methods the evaluation scripts compare, behind one interface.
--
--   local m = methods.get("centroid_awp")          -- error naming the bad name otherwise
--   local ctx = methods.context{methods = {m}, model = DIR, width_margin = 1}
--   local grasp = m.predict(ctx, scene, g)         -- g = {name =, atlas =, rule =}
--   -- grasp = {point_px = {u, v}, angle_index, width_index, ms, ...}
--
-- The names are those of `xgrasp predict --method` where a method is one of its predictors
-- (search, awp, truth); the names of the previous release (methods.renamed: xgrasp, rule, pcl)
-- are still accepted, with a warning on stderr naming the new one.
--
-- Inputs are what a robot has: the canonical scene's RGB and height. Only `truth` (marked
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
  return { point_px = p.point_px, angle_index = p.angle_index,
    width_index = atlas:nearest_width_index(p.predicted_width_mm), score = p.score,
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

-- The per-scene analysis of a predictor, cached per scene (weak keys) with the time it took.
local analysis_cache = setmetatable({}, { __mode = "k" })
local function analysis_of(predictor, scene)
  local per = analysis_cache[scene]
  if not per then
    per = {}
    analysis_cache[scene] = per
  end
  local key = predictor:method()
  if not per[key] then per[key] = { analysis = predictor:analyse(scene) } end
  return per[key]
end

-- The truth predictor (the search on a scene's masks), made on first use.
local function truth_of(ctx)
  if not ctx.truth then ctx.truth = xg.predictor.load({ method = "truth", res_mm = ctx.mm_per_px }) end
  return ctx.truth
end

-- A predictor's answer as a method's grasp; "no feasible action" becomes none = true (a failure in
-- every table), at the scene centre.
local function grasp_or_none(scene, p)
  if p.feasible then
    -- agreement: search's learned objects against the measured heights (the score is scaled by it)
    -- hold, hold_features: the search's hold score of the grasp (core/search/hold.h)
    return { point_px = p.point_px, angle_index = p.angle_index, width_index = p.width_index, score = p.score,
      agreement = p.agreement, geometry_fallback = p.geometry_fallback, hold = p.hold, hold_features = p.hold_features, ms = p.timing_ms.total }
  end
  return { point_px = { scene:width() // 2, scene:height() // 2 }, angle_index = 0, width_index = 11, none = true,
    ms = p.timing_ms.total }
end

-- The search's answer on `scene` for gripper entry g, its top_k distinct grasps as candidates.
local function search_answer(ctx, scene, g, top_k)
  local a = analysis_of(ctx.search, scene)
  return ctx.search:predict(scene, g.atlas, require("predictors").options({ method = "search" },
    { top_k = top_k, analysis = a.analysis }))
end

local registry = {
  search = {
    label = "search (scene network + rule)",
    note = "the default predictor: the scene network (objects, instances, prior) once per scene, then the exact "
      .. "decision rule with the gripper's atlas at points on the predicted objects, with clearance, the most "
      .. "robust feasible action (xg.predictor, settings as predictors.search_defaults)",
    needs_search = true,
    predict = function(ctx, scene, g) return grasp_or_none(scene, search_answer(ctx, scene, g, 1)) end,
  },
  search_score = {
    label = "search_score (search ranked by its score alone)",
    note = "the search without the lift ranking (lift_weight 0): its most robust grasp by the rule, as it ranked "
      .. "before the lift confidence re-ordered its best five",
    needs_search = true,
    predict = function(ctx, scene, g)
      local a = analysis_of(ctx.search, scene)
      return grasp_or_none(scene, ctx.search:predict(scene, g.atlas, require("predictors").options({ method = "search" },
        { top_k = 1, analysis = a.analysis, lift_weight = 0 })))
    end,
  },
  awp = {
    label = "awp (GPP + AWP)",
    note = "the paper's predictor: the model (GPP + AWP) on the scene, top-1 action, pick and width margin as "
      .. "`xgrasp predict --method awp` (predictors.awp_defaults; --width-margin overrides the margin)",
    needs_model = true,
    predict = function(ctx, scene, g)
      local t0 = now()
      local o = require("predictors").options({ method = "awp", width_margin = ctx.width_margin }, { top_k = 1 })
      local p = ctx.model:predict(scene, g.atlas, o)
      return { point_px = p.point_px, angle_index = p.angle_index, width_index = p.width_index,
        score = p.score, ms = 1000 * (now() - t0), model_ms = p.timing_ms.total }
    end,
  },
  centroid_awp = {
    label = "centroid_awp (Centroid + AWP)",
    note = "the centroid of each PCL segment of the height map (xg.scene.segment) as candidate point, "
      .. "the AWP at each; the point whose first-ranked action is nearest the prototype wins, width "
      .. "margin as awp's",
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
          -- Its confidence: the nearer the prototype, the better (a negative distance).
          best = { point_px = { u, v }, angle_index = a // 12, width_index = math.min(11, a % 12 + ctx.width_margin),
            awp_width_index = a % 12, distance = d, score = -d }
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
    label = "grconvnet (GR-ConvNet)",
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
    label = "grconvnet_awp (GR-ConvNet + AWP)",
    note = "GR-ConvNet's grasp point, then the AWP of awp's model there (model:embeddings): the action nearest "
      .. "the prototype, width margin as awp's",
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
    label = "analytic_pcl (PCL masks)",
    note = "the exact decision-rule search (xg.predictor truth) on the PCL segments instead of learnt masks: "
      .. "R1-R3 for all 864 actions at every 3rd pixel of every segment, no clearance, the most robust feasible "
      .. "action",
    predict = function(ctx, scene, g)
      local s = segmented(scene)
      local a = analysis_of(truth_of(ctx), s.scene)
      local p = truth_of(ctx):predict(s.scene, g.atlas, { top_k = 1, analysis = a.analysis, grow_px = 0,
        shrink_px = 0, stride_px = ctx.analytic_stride_px or 3, max_points = 0 })
      local grasp = grasp_or_none(scene, p)
      -- The segmentation ran once for all grippers; count it in full for each.
      grasp.ms = grasp.ms + s.ms
      return grasp
    end,
  },
  truth = {
    label = "truth (GT masks)",
    note = "reference, not a method: the truth predictor (`xgrasp predict --method truth`) as an exhaustive "
      .. "decision-rule search on the ground-truth masks (every pixel of every object, no clearance, the most "
      .. "robust feasible action), an oracle and an upper bound",
    reference = true,
    oracle = true,
    predict = function(ctx, scene, g)
      local a = analysis_of(truth_of(ctx), scene)
      local p = truth_of(ctx):predict(scene, g.atlas, { top_k = 1, analysis = a.analysis, grow_px = 0,
        shrink_px = 0, stride_px = 1, max_points = 0 })
      local grasp = grasp_or_none(scene, p)
      grasp.feasible_actions = p.point_feasible
      return grasp
    end,
  },
}

-- The names, in the order tables list them.
M.names = { "search", "awp", "centroid_awp", "grconvnet", "grconvnet_awp", "analytic_pcl", "truth" }

-- Methods run only when asked for by name (not in the tables' default lists).
M.extra = { "search_score" }

-- The previous release's names -> this one's (accepted with a warning for one release).
M.renamed = { xgrasp = "awp", rule = "truth", pcl = "analytic_pcl" }

-- methods.canonical(name) -> the current name of `name` (itself unless renamed), silently: for
-- reading the files of earlier runs.
function M.canonical(name) return M.renamed[name] or name end

-- methods.current(name [, command]) -> the current name; a renamed one writes
-- "COMMAND: method 'xgrasp' is now 'awp'" to stderr.
function M.current(name, command)
  local new = M.renamed[name]
  if not new then return name end
  io.stderr:write(("%smethod '%s' is now '%s'\n"):format(command and ("xgrasp " .. command .. ": ") or "", name, new))
  return new
end

-- methods.get(name) -> method {name, label, note, needs_model, reference, oracle, predict}
function M.get(name)
  name = M.current(name)
  local m = registry[name]
  if not m then
    error(("methods.get: unknown method '%s' (available: %s)"):format(tostring(name), table.concat(M.names, ", ")), 2)
  end
  m.name = name
  return m
end

-- methods.parse("a,b", "eval --table 1") -> {method, ...}; fails (cli.fail) naming a bad name;
-- a renamed one is taken with a warning naming its new name.
function M.parse(list, command)
  local cli = require("cli")
  local out, seen = {}, {}
  for _, given in ipairs(cli.list(list)) do
    local name = M.current(given, command)
    if not registry[name] then
      cli.fail(command, ("--methods: unknown method '%s' (available: %s; also %s)"):format(given,
        table.concat(M.names, ", "), table.concat(M.extra, ", ")))
    end
    if not seen[name] then
      seen[name] = true
      out[#out + 1] = M.get(name)
    end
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
-- What the methods' predict functions share: the GPP + AWP model when a method needs it (a folder
-- resolved like --model, default models.default), the GR-ConvNet when one needs it (default
-- methods.grconvnet_default, assets/models/grconvnet), the width margin and the rule threads.
-- ctx.model_dir, ctx.grconvnet_dir say where they came from; ctx.mm_per_px is the resolution the
-- scenes must have (1.5 when no network is loaded). Two networks of different resolutions are an
-- error naming both.
function M.context(o)
  o = o or {}
  local models = require("models")
  local list = o.methods or {}
  local predictors = require("predictors")
  local ctx = { width_margin = o.width_margin or predictors.awp_defaults.width_margin, threads = o.threads or 0,
    mm_per_px = 1.5 }
  local res
  if type(o.search) == "userdata" then
    ctx.search = o.search
  else
    ctx.search_dir = predictors.model_dir("search", o.search)
    for _, m in ipairs(list) do
      if m.needs_search and not ctx.search then ctx.search = xg.predictor.load({ method = "search", model = ctx.search_dir }) end
    end
  end
  if ctx.search then res = ctx.search:mm_per_px() end
  if type(o.model) == "userdata" then
    ctx.model = o.model
  elseif M.need_model(list) then
    ctx.model_dir = models.resolve(o.model or models.default)
    ctx.model = xg.model.load(ctx.model_dir)
  end
  if ctx.model then
    local m = ctx.model:meta().mm_per_px
    if res and math.abs(res - m) > 1e-9 then
      error(("methods.context: the scene network is at %g mm/px, the model at %g mm/px"):format(res, m), 2)
    end
    res = m
  end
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
