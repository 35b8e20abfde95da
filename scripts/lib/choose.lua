-- choose: which of several grippers should pick up this scene's object. The default predictor
-- runs its scene network once, then its rule search once per gripper; the grippers are ranked by
-- the calibrated score (the predictor's score mapped through the model's calibration.json to an
-- estimated chance that the grasp succeeds).
--
--   local choose = require("choose")
--   local fleet = choose.fleet({ "wsg50", "robotiq_3f" })          -- names, paths or Grippers
--   local c = choose.choose(scene, fleet)    -- c.ranking[k] = {gripper, grasp, confidence}, c.chosen
--
-- xg.choose(scene, grippers, opts) is the same call.
local cal = require("calibration")
local predictors = require("predictors")
local M = {}

-- The seven novel grippers of the evaluations (none is a training gripper): the default fleet.
M.novel = "wsg50,franka,robotiq_3f,barrett,kinova_kg3,delto_dg3f,dh3"

-- The fleet: {name, gripper, atlas, rule} per gripper, atlases at res_mm (default 1.5).
function M.fleet(grippers, res_mm)
  if type(grippers) ~= "table" or #grippers == 0 then error("choose.fleet: give a list of grippers", 2) end
  local out, seen = {}, {}
  for k, g in ipairs(grippers) do
    local gripper = g
    if type(g) == "string" then gripper = xg.gripper.load(g)
    elseif type(g) ~= "userdata" or g:type() ~= "Gripper" then
      error(("choose.fleet: grippers[%d] is not a gripper name or Gripper"):format(k), 2)
    end
    if seen[gripper:name()] then error(("choose.fleet: gripper '%s' is listed twice"):format(gripper:name()), 2) end
    seen[gripper:name()] = true
    local atlas = gripper:atlas({ res_mm = res_mm or 1.5 })
    out[#out + 1] = { name = gripper:name(), gripper = gripper, atlas = atlas, rule = xg.label.rule(atlas) }
  end
  return out
end

-- The predictor and its calibration for opts.model (default: the shipped scene network).
function M.predictor(opts)
  opts = opts or {}
  local dir = predictors.model_dir("search", opts.model)
  local p = opts.predictor or xg.predictor.load({ method = "search", model = dir })
  return p, cal.load(dir)
end

-- The estimated chance of success of a grasp: the calibrated score, 0 for "no feasible action".
function M.confidence(grasp, fit)
  if not grasp.feasible then return 0 end
  return fit and cal.search_confidence(fit, grasp) or grasp.score
end

-- The estimated chance that the grasp lifts the object in MuJoCo: the confidence times the
-- grasp's own lift confidence where the search reports one (its model has a hold head, `xgrasp
-- hold fit`: friction cone, closure, pads, torque), else times the gripper's lift rate measured on
-- validation scenes (calibration.json's physics; a gripper it has not measured gets the fleet's
-- rate). use_lift = false leaves the grasp's own out. nil with neither. Second: what it is, in
-- words.
function M.lift_confidence(confidence, gripper, fit, grasp, use_lift)
  local lift = use_lift ~= false and grasp and grasp.feasible and grasp.lift_confidence
  if lift then return confidence * lift, "chance of a physical lift (calibrated, times the grasp's lift confidence)" end
  if not (fit and fit.physics) then return nil end
  local g = fit.physics.grippers and fit.physics.grippers[gripper]
  return confidence * (g and g.rate or fit.physics.rate or 1),
    "chance of a physical lift (calibrated, times its measured lift rate)"
end

-- Every gripper's grasp on `scene`, ranked by the lift confidence when the model has a hold head
-- or the calibration a physics part, else by the confidence (then score, the share of candidate points with a
-- feasible action, and fleet order).
-- opts: predictor, calibration (or model), hold (false: leave the grasps' lift confidence out),
-- search = predictors option overrides, analysis.
function M.choose(scene, fleet, opts)
  opts = opts or {}
  if type(fleet) ~= "table" or #fleet == 0 then error("choose: give a list of grippers", 2) end
  if fleet[1].atlas == nil then fleet = M.fleet(fleet, scene:mm_per_px()) end
  local predictor, fit = opts.predictor, opts.calibration
  if not predictor then predictor, fit = M.predictor(opts) end
  local t0 = xg.time.now()
  local analysis = opts.analysis or predictor:analyse(scene)
  local scene_ms = 1000 * (xg.time.now() - t0)
  local ranking = {}
  for k, g in ipairs(fleet) do
    local o = predictors.options(opts.search or { method = "search" }, { top_k = 1, analysis = analysis })
    local grasp = predictor:predict(scene, g.atlas, o)
    -- Tie-break among equal scores: the share of candidate points with a feasible action (a
    -- gripper that can take the object almost anywhere forgives a misplaced mask).
    local share = (grasp.feasible and (grasp.points_checked or 0) > 0) and (grasp.feasible_points or 0) / grasp.points_checked or 0
    local confidence = M.confidence(grasp, fit)
    local lift, lift_what = M.lift_confidence(confidence, g.name, fit, grasp, opts.hold)
    ranking[#ranking + 1] = { order = k, gripper = g.name, fingers = g.gripper:fingers(), grasp = grasp,
      confidence = confidence, lift_confidence = lift, lift_what = lift_what, rank_by = lift or confidence,
      score = grasp.feasible and grasp.score or 0, feasible_share = share, entry = g }
  end
  table.sort(ranking, function(a, b)
    if a.rank_by ~= b.rank_by then return a.rank_by > b.rank_by end
    if a.score ~= b.score then return a.score > b.score end
    if a.feasible_share ~= b.feasible_share then return a.feasible_share > b.feasible_share end
    return a.order < b.order
  end)
  local best = ranking[1]
  local what = best.lift_confidence and best.lift_what
    or (fit and "chance of success (calibrated)" or "score (uncalibrated)")
  local why
  if best.confidence <= 0 then
    why = "no gripper has a feasible action on the objects found"
  elseif #ranking > 1 then
    why = ("%s has the highest estimated %s: %.2f, next %s %.2f"):format(best.gripper, what, best.rank_by,
      ranking[2].gripper, ranking[2].rank_by)
  else
    why = ("the only gripper (%.2f)"):format(best.rank_by)
  end
  return { ranking = ranking, chosen = best.confidence > 0 and best.gripper or nil, why = why,
    calibrated = fit ~= nil, scene_ms = scene_ms }
end

-- Every feasible grasp of a ranking tried in MuJoCo on `world`, in parallel:
-- {gripper name = lifted (true/false)} for the grippers with a feasible grasp.
function M.lift_trials(world, ranking, threads)
  local batch, order = {}, {}
  for _, r in ipairs(ranking) do
    if r.grasp.feasible then
      batch[#batch + 1] = { world = world, gripper = r.entry.gripper, grasp = { point_px = r.grasp.point_px,
        angle_index = r.grasp.angle_index, width_index = r.grasp.width_index } }
      order[#order + 1] = r.gripper
    end
  end
  local lifted = {}
  for i, res in ipairs(#batch > 0 and xg.sim.trials(batch, { threads = threads or 0 }) or {}) do
    lifted[order[i]] = res.success == true
  end
  return lifted
end

return M
