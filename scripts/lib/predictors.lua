-- predictors: the grasp methods of `predict`, `evaluate`, `bench predict` and the tables, with one
-- set of settings everywhere (xg.predictor underneath).
--
--   local predictors = require("predictors")
--   local opt = cli.parse({ options = predictors.with({ ... }) }, arg)   -- --method, --model, ...
--   local p = predictors.load(opt)                 -- Predictor for opt.method with opt.model
--   local grasp, heat = p:predict(scene, atlas, predictors.options(opt, { top_k = 5 }))
local M = {}

M.methods = { "search", "awp", "truth" }
M.default_method = "search"
-- The shipped models per method (relative to the xgrasp home when not found here).
M.default_model = { search = "assets/models/scene", awp = "assets/models/default" }

-- The settings of the search predictor (chosen on validation seeds 9000+, docs/search.md).
M.search_defaults = { grow_px = 1, shrink_px = 1, stride_px = 2, max_points = 48, angle_window = 2,
  width_window = 2, point_window = 1, collision_threshold = 0.1, hold_weight = 0, lift_weight = 1,
  geometry_grow_px = 3, fallback_budget_points = 480, stability_margin_mm = 0,
  grown_contact = true }
-- The settings of the paper's predictor (the shipped AWP's pick, docs/model.md).
M.awp_defaults = { width_margin = 1, pick = "window", angle_window = 1, points = 4, rank = "distance", heat_blur_px = 2 }

-- The CLI flags every predicting command shares, appended to `options`.
function M.with(options)
  local out = {}
  for _, o in ipairs(options or {}) do out[#out + 1] = o end
  local s, a = M.search_defaults, M.awp_defaults
  local more = {
    { "method", arg = "NAME", help = "search (scene network + exact rule search), awp (the paper's GPP + AWP) or truth (the search on the true masks: a reference)", default = M.default_method, choices = M.methods },
    { "model", arg = "DIR", help = "model folder (default: the shipped one of the method: " .. M.default_model.search .. " for search, " .. M.default_model.awp .. " for awp)" },
    { "runtime", arg = "NAME", help = "search: what runs the scene network: torch (LibTorch, the fastest per scene), opencv (OpenCV's DNN module from the model's inference.bin, without loading LibTorch: a one-frame process starts in 0.1 s instead of 0.7 s) or auto (opencv where the model has those weights) (default: auto for predict, torch for the commands that run long)", choices = { "torch", "opencv", "auto" } },
    { "grow-px", arg = "PX", help = "search: R1 clearance, objects grown by this", default = s.grow_px, type = "integer", min = 0, max = 10 },
    { "shrink-px", arg = "PX", help = "search: R2/R3 on objects shrunk by this", default = s.shrink_px, type = "integer", min = 0, max = 10 },
    { "stride-px", arg = "PX", help = "search: candidate points every PX pixels of every object", default = s.stride_px, type = "integer", min = 1, max = 64 },
    { "max-points", arg = "N", help = "search: candidates checked, highest prior first (0: all)", default = s.max_points, type = "integer", min = 0, max = 100000 },
    { "point-window", arg = "STEPS", help = "search: score averaged over the candidate grid points this many steps around (0: the point alone)", default = s.point_window, type = "integer", min = 0, max = 4 },
    { "collision-threshold", arg = "P", help = "search: R1 also against pixels whose predicted occupancy exceeds P (1: off; the instances are occupancy > 0.5)", default = s.collision_threshold, type = "number", min = 0, max = 1 },
    { "hold-weight", arg = "W", help = "search: rank each point's best actions by score x hold^W, the hold score from the friction cone, force closure, pad contact and the weight's torque (0: the score alone; docs/results/table2/hold.md)", default = s.hold_weight, type = "number", min = 0, max = 4 },
    { "lift-weight", arg = "W", help = "search: re-order the 5 best distinct grasps by score x lift^W, the lift confidence of the model's hold.json (a head over the hold score's features fitted on MuJoCo outcomes; 0: the score alone; docs/results/table2/hold.md)", default = s.lift_weight, type = "number", min = 0, max = 4 },
    { "holes-are-unseen", help = "search: every pixel without a height measurement is unseen space (an obstacle in every pass, never a target); by default only unmeasured regions that reach the canvas edge are, and smaller holes are kept clear of but may be crossed in the no-clearance fallback", flag = true },
    { "min-agreement", arg = "A", help = "search: below this agreement (IoU) of the scene network's objects with the measured heights, search the height segmentation instead (1: always; 0: never)", type = "number", min = 0, max = 1 },
    { "geometry-grow-px", arg = "PX", help = "search, height segmentation: R1 clearance, its objects grown by this (a real camera's object reaches beyond what it measured above the segmentation height)", default = s.geometry_grow_px, type = "integer", min = 0, max = 10 },
    { "stability-margin-mm", arg = "MM", help = "search: R3 with a margin, the contact centre within 6 mm minus MM of the grasp point (part of the clearance)", default = s.stability_margin_mm, type = "number", min = 0, max = 4 },
    { "geometry-stability-margin-mm", arg = "MM", help = "search, height segmentation: R3's margin there (a segmentation's outline is not the object's, and R3 moves with it) (default: --stability-margin-mm)", type = "number", min = 0, max = 4 },
    { "no-grown-contact", help = "search: R2/R3 against each target shrunk by --shrink-px only (by default also against it grown by --grow-px, or --geometry-grow-px on the height segmentation: both must hold, so the contact holds whether the object ends inside or beyond the outline)", flag = true },
    { "support-quantile", arg = "Q", help = "search, height segmentation: the segmentation height rises to this quantile of the support's measured heights + 2 mm (0: fixed heights)", type = "number", min = 0, max = 1 },
    { "no-fallback", help = "search: when none of the --max-points has a feasible action with the clearance, say so (by default every other candidate is checked, then the instances without clearance)", flag = true },
    { "fallback-budget", arg = "N", help = "search: the batched fallback with the clearance stops after N candidates; the same are then tried without the clearance, and only then the rest (0: no limit)", default = s.fallback_budget_points, type = "integer", min = 0, max = 1000000 },
    { "fallback-at-once", help = "search: when none of the first --max-points has a feasible action, check every other candidate at once and take the most robust of all (by default they are checked in batches of --max-points, highest prior first, up to the first batch with a feasible point)", flag = true },
    { "width-window", arg = "STEPS", help = "search: robustness window, width steps either side", default = s.width_window, type = "integer", min = 0, max = 11 },
    { "angle-window", arg = "STEPS", help = "angle steps (5°) either side: search robustness window (default " .. s.angle_window .. "), awp pick window (default " .. a.angle_window .. ")", type = "integer", min = 0, max = 35 },
    { "width-margin", arg = "STEPS", help = "awp: width steps added to the action nearest the prototype", default = a.width_margin, type = "integer", min = 0, max = 11 },
    { "pick", arg = "RULE", help = "awp: window (the angle whose neighbourhood is nearest the prototype) or nearest (the paper's rule)", default = a.pick, choices = { "window", "nearest" } },
    { "points", arg = "N", help = "awp: GPP peaks the AWP looks at", default = a.points, type = "integer", min = 1, max = 64 },
    { "heat-blur-px", arg = "PX", help = "awp: peaks of the heatmap averaged over a (2 PX + 1)^2 box (0: the heatmap itself)", default = a.heat_blur_px, type = "integer", min = 0, max = 32 },
    { "rank", arg = "RULE", help = "awp: distance (the point and action nearest the prototype win) or score (heat x (1 - distance / 4))", default = a.rank, choices = { "distance", "score" } },
  }
  for _, o in ipairs(more) do out[#out + 1] = o end
  return out
end

-- The model folder of a method (nil for truth).
function M.model_dir(method, dir)
  if method == "truth" then return nil end
  return require("models").resolve(dir or M.default_model[method])
end

-- predictors.load(opt) -> Predictor for opt.method (default search) and opt.model.
-- The predictor of parsed flags `opt`; the scene network's runtime is --runtime, else
-- `runtime` (the command's default), else torch (xg.predictor.load).
function M.load(opt, runtime)
  local method = opt.method or M.default_method
  if method == "truth" then return xg.predictor.load({ method = "truth", res_mm = opt.res_mm }) end
  runtime = opt.runtime or runtime or "torch"
  if method == "awp" and runtime == "auto" then runtime = "torch" end
  return xg.predictor.load({ method = method, model = M.model_dir(method, opt.model), runtime = runtime })
end

-- The predict options for parsed flags `opt` (missing ones take the defaults), plus `extra`.
function M.options(opt, extra)
  local o = {}
  local method = opt.method or M.default_method
  if method == "awp" then
    for k, v in pairs(M.awp_defaults) do o[k] = v end
    o.width_margin = opt.width_margin or o.width_margin
    o.pick = opt.pick or o.pick
    o.points = opt.points or o.points
    o.heat_blur_px = opt.heat_blur_px or o.heat_blur_px
    o.rank = opt.rank or o.rank
  else
    for k, v in pairs(M.search_defaults) do o[k] = v end
    o.grow_px = opt.grow_px or o.grow_px
    o.shrink_px = opt.shrink_px or o.shrink_px
    o.stride_px = opt.stride_px or o.stride_px
    o.max_points = opt.max_points or o.max_points
    o.width_window = opt.width_window or o.width_window
    o.collision_threshold = opt.collision_threshold or o.collision_threshold
    o.point_window = opt.point_window or o.point_window
    o.hold_weight = opt.hold_weight or o.hold_weight
    o.lift_weight = opt.lift_weight or o.lift_weight
    o.fallback_all_points = not opt.no_fallback
    o.fallback_no_clearance = not opt.no_fallback
    o.fallback_in_batches = not opt.fallback_at_once
    o.fallback_budget_points = opt.fallback_budget
    o.holes_are_unseen = opt.holes_are_unseen or nil
    o.min_agreement = opt.min_agreement or o.min_agreement
    o.geometry_grow_px = opt.geometry_grow_px
    o.stability_margin_mm = opt.stability_margin_mm or o.stability_margin_mm
    if opt.no_grown_contact then o.grown_contact = false end
    o.geometry_stability_margin_mm = opt.geometry_stability_margin_mm or o.geometry_stability_margin_mm
    o.support_quantile = opt.support_quantile
  end
  o.angle_window = opt.angle_window or o.angle_window
  for k, v in pairs(extra or {}) do o[k] = v end
  return o
end

-- What a report records of the settings.
function M.settings(opt)
  local o = M.options(opt)
  o.method = opt.method or M.default_method
  o.model = M.model_dir(o.method, opt.model)
  return o
end

return M
