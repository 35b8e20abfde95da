-- hold_head: the lift confidence, a logistic head over the hold score's exact features
-- (core/search/hold.h), fitted on MuJoCo outcomes (`xgrasp dataset --physics`, `xgrasp hold fit`).
--
--   local head = require("hold_head")
--   local model = head.load("assets/models/scene/hold.json")       -- nil when there is none
--   local p = head.confidence(model, grasp.hold_features, fingers, grasp.width_index)
--
-- The features are what the rule does not ask but a lift needs: the worst finger's push within
-- the friction cone, planar force closure, pad length, pressed depth, the weight's torque about
-- the grasp, how many fingers reach and how many sit in a concave corner, the hand-made score,
-- the width and whether the hand has two fingers. The head is gripper-agnostic: a new gripper
-- enters only through its atlas, as in the search.
local M = {}

M.FORMAT = "xgrasp-hold-head"
M.VERSION = 1
M.FEATURES = { "bias", "cone", "force_closure", "pad", "depth", "log_torque", "offset", "reach",
  "nested", "score", "width", "two_fingers" }

-- The feature vector of one action (h: hold_features as xg.predictor.hold_features or a grasp's
-- hold_features give them; fingers: the gripper's finger count; j: the width index), computed by
-- the search's own code (core/search/lift_head.h), so the head is fitted on what it is applied to.
function M.features(h, fingers, j)
  return xg.predictor.lift_features(h, fingers, j)
end

local function sigmoid(z)
  if z >= 0 then return 1 / (1 + math.exp(-z)) end
  local e = math.exp(z)
  return e / (1 + e)
end

function M.predict(weights, x)
  local z = 0
  for k = 1, #weights do z = z + weights[k] * x[k] end
  return sigmoid(z)
end

-- Solves A x = b (n x n, Gaussian elimination with partial pivoting); A and b are overwritten.
local function solve(A, b)
  local n = #b
  for c = 1, n do
    local p = c
    for r = c + 1, n do if math.abs(A[r][c]) > math.abs(A[p][c]) then p = r end end
    A[c], A[p], b[c], b[p] = A[p], A[c], b[p], b[c]
    local d = A[c][c]
    if math.abs(d) < 1e-12 then error("hold_head: singular system (a feature that never varies?)") end
    for r = c + 1, n do
      local f = A[r][c] / d
      if f ~= 0 then
        for k = c, n do A[r][k] = A[r][k] - f * A[c][k] end
        b[r] = b[r] - f * b[c]
      end
    end
  end
  local x = {}
  for r = n, 1, -1 do
    local s = b[r]
    for k = r + 1, n do s = s - A[r][k] * x[k] end
    x[r] = s / A[r][r]
  end
  return x
end

-- Logistic regression by Newton's method (IRLS) with an L2 penalty `ridge` on every weight but
-- the bias: samples {x = {...}, y = 0|1}. Deterministic; 25 iterations at most.
function M.fit(samples, ridge)
  local d = #samples[1].x
  local w = {}
  for k = 1, d do w[k] = 0 end
  for _ = 1, 25 do
    local g, H = {}, {}
    for a = 1, d do
      g[a] = a > 1 and ridge * w[a] or 0
      H[a] = {}
      for b = 1, d do H[a][b] = (a == b and a > 1) and ridge or 0 end
    end
    for _, s in ipairs(samples) do
      local p = M.predict(w, s.x)
      local r, v = p - s.y, math.max(p * (1 - p), 1e-9)
      for a = 1, d do
        local xa = s.x[a]
        if xa ~= 0 then
          g[a] = g[a] + r * xa
          local row = H[a]
          for b = a, d do row[b] = row[b] + v * xa * s.x[b] end
        end
      end
    end
    for a = 1, d do for b = 1, a - 1 do H[a][b] = H[b][a] end end
    for a = 1, d do H[a][a] = H[a][a] + 1e-9 end
    local step = solve(H, g)
    local biggest = 0
    for a = 1, d do
      w[a] = w[a] - step[a]
      biggest = math.max(biggest, math.abs(step[a]))
    end
    if biggest < 1e-8 then break end
  end
  return w
end

-- The head in `path`, or nil when there is none; a bad file is an error naming it.
function M.load(path)
  if not xg.fs.exists(path) then return nil end
  local ok, doc = pcall(xg.json.read, path)
  if not ok then error(("hold head '%s': %s"):format(path, tostring(doc)), 0) end
  if type(doc) ~= "table" or doc.format ~= M.FORMAT or doc.version ~= M.VERSION then
    error(("hold head '%s': not an %s file of version %d"):format(path, M.FORMAT, M.VERSION), 0)
  end
  if type(doc.weights) ~= "table" or #doc.weights ~= #M.FEATURES then
    error(("hold head '%s': weights must be %d numbers"):format(path, #M.FEATURES), 0)
  end
  for k, v in ipairs(doc.weights) do
    if type(v) ~= "number" or v ~= v or math.abs(v) == math.huge then
      error(("hold head '%s': weight %d is not a finite number"):format(path, k), 0)
    end
  end
  local c = doc.calibration
  if c ~= nil then
    local ok = type(c) == "table" and type(c.x) == "table" and type(c.y) == "table" and #c.x == #c.y and #c.x > 0
    for k = 1, ok and #c.x or 0 do
      ok = ok and type(c.x[k]) == "number" and type(c.y[k]) == "number" and c.y[k] >= 0 and c.y[k] <= 1
        and (k == 1 or c.x[k] >= c.x[k - 1])
    end
    if not ok then
      error(("hold head '%s': calibration must be a monotone map {x = {...}, y = {...}} of equal lengths, y in [0, 1]"):format(path), 0)
    end
  end
  return doc
end

-- The head's probability for feature vector x, through its calibration when it has one (an
-- isotonic map fitted on the search's own grasps: `xgrasp hold fit --calibrate`).
function M.probability(model, x)
  local p = M.predict(model.weights, x)
  if model.calibration then p = require("calibration").apply(model.calibration, p) end
  return p
end

-- The lift confidence of an action in [0, 1] (nil without a head or hold features).
function M.confidence(model, h, fingers, j)
  if not model or not h then return nil end
  return M.probability(model, M.features(h, fingers, j))
end

-- The feature vector of a search grasp as Predictor:predict returns it (and its candidates, and
-- eval --table 2's records): hold_features, hold (the hold score) and width_index; nil without
-- hold features.
function M.grasp_features(grasp, fingers)
  if not grasp.hold_features then return nil end
  local h = {}
  for k, v in pairs(grasp.hold_features) do h[k] = v end
  h.score = grasp.hold
  return M.features(h, fingers, grasp.width_index)
end

-- The lift confidence of such a grasp (nil without a head or hold features).
function M.grasp_confidence(model, grasp, fingers)
  local x = model and M.grasp_features(grasp, fingers)
  return x and M.probability(model, x) or nil
end

return M
