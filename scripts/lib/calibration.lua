-- calibration: is a method's score a probability of success? Reliability bins, the expected
-- calibration error, isotonic recalibration (pool-adjacent-violators) and the diagram.
--
--   local cal = require("calibration")
--   local pairs = { { score = 0.8, success = true }, ... }
--   local r = cal.reliability(pairs, 10)        -- r.bins, r.ece, r.n
--   local fit = cal.fit_isotonic(pairs)         -- {x = {...}, y = {...}}: a monotone step map
--   local p = cal.apply(fit, 0.8)               -- calibrated probability
--   cal.diagram({ { name = "search", bins = r.bins } }, "title"):save("reliability.png")
local M = {}

-- Scores outside [0, 1] (a distance, a logit) are squashed by rank first: M.normalise.
function M.in_unit_range(list)
  for _, p in ipairs(list) do
    if p.score < 0 or p.score > 1 then return false end
  end
  return true
end

-- Replaces each score by its rank share in (0, 1] (ties share the highest rank): a monotone map
-- that makes any score usable in a reliability diagram; returns the list.
function M.normalise(list)
  local order = {}
  for k = 1, #list do order[k] = k end
  table.sort(order, function(a, b) return list[a].score < list[b].score end)
  local ranked = {}
  local k = 1
  while k <= #order do
    local j = k
    while j < #order and list[order[j + 1]].score == list[order[k]].score do j = j + 1 end
    for t = k, j do ranked[order[t]] = j / #order end
    k = j + 1
  end
  local out = {}
  for i, p in ipairs(list) do out[i] = { score = ranked[i], success = p.success } end
  return out
end

-- Equal-width bins over [0, 1]: {lo, hi, n, mean_score, rate}; ece = sum n_b/N |rate - mean|.
function M.reliability(list, bins)
  bins = bins or 10
  local b = {}
  for k = 1, bins do b[k] = { lo = (k - 1) / bins, hi = k / bins, n = 0, sum_score = 0, ok = 0 } end
  for _, p in ipairs(list) do
    local k = math.min(bins, math.max(1, math.floor(p.score * bins) + 1))
    b[k].n = b[k].n + 1
    b[k].sum_score = b[k].sum_score + p.score
    if p.success then b[k].ok = b[k].ok + 1 end
  end
  local ece, n = 0, #list
  for _, x in ipairs(b) do
    if x.n > 0 then
      x.mean_score = x.sum_score / x.n
      x.rate = x.ok / x.n
      ece = ece + x.n / n * math.abs(x.rate - x.mean_score)
    end
    x.sum_score, x.ok = nil, nil
  end
  return { bins = b, ece = n > 0 and ece or 0 / 0, n = n }
end

-- Isotonic regression of success on score (pool adjacent violators): the monotone
-- non-decreasing step function closest in squared error. {x = block upper scores, y = rates}.
function M.fit_isotonic(list)
  if #list == 0 then error("calibration.fit_isotonic: no (score, success) pairs", 2) end
  local sorted = {}
  for k, p in ipairs(list) do sorted[k] = p end
  table.sort(sorted, function(a, b) return a.score < b.score end)
  local blocks = {}
  for _, p in ipairs(sorted) do
    local last = blocks[#blocks]
    if last and last.hi == p.score then
      -- Equal scores form one block before any pooling: a step function cannot split a tie.
      last.sum, last.n = last.sum + (p.success and 1 or 0), last.n + 1
    else
      blocks[#blocks + 1] = { sum = p.success and 1 or 0, n = 1, hi = p.score }
    end
    while #blocks > 1 and blocks[#blocks - 1].sum / blocks[#blocks - 1].n >= blocks[#blocks].sum / blocks[#blocks].n do
      local top = table.remove(blocks)
      local b = blocks[#blocks]
      b.sum, b.n, b.hi = b.sum + top.sum, b.n + top.n, top.hi
    end
  end
  local fit = { x = {}, y = {}, n = {}, method = "isotonic" }
  for k, b in ipairs(blocks) do
    fit.x[k], fit.y[k], fit.n[k] = b.hi, b.sum / b.n, b.n
  end
  return fit
end

-- The calibrated probability of `score`: the rate of the first block whose upper score is at or
-- above it (the last block's beyond).
function M.apply(fit, score)
  for k, x in ipairs(fit.x) do
    if score <= x then return fit.y[k] end
  end
  return fit.y[#fit.y]
end

-- The search's confidence in one grasp ({score, agreement, geometry_fallback}) through its
-- model's calibration `fit`. On a geometry fallback the search's own score (before the agreement
-- multiplied it) goes through the fit's geometry entry, fitted on the height segmentation's
-- grasps on realism camera views (eval --calibrate --geometry); without that entry, the learned
-- path's map times the agreement (the learned path's map was fitted where the learned objects
-- are right, and is above 0.8 from a score of 0.01).
function M.search_confidence(fit, grasp)
  if not grasp.geometry_fallback then return M.apply(fit, grasp.score) end
  local agreement = grasp.agreement or 0
  if agreement <= 0 then return 0 end
  local own = grasp.score / agreement
  if fit.geometry then return M.apply(fit.geometry, own) end
  return M.apply(fit, own) * agreement
end

-- Where a method's calibration lives: with its model (the search predictor's
-- MODEL/calibration.json; MODEL/calibration-<method>.json for the GPP + AWP and GR-ConvNet
-- methods), or assets/calibration/<method>.json for the methods without a learnt model. A name
-- of the previous release (methods.renamed) is read as its new one.
function M.path_for(method, ctx)
  method = require("methods").canonical(method)
  if method == "search" then return require("predictors").model_dir("search", ctx and ctx.search_dir) .. "/calibration.json" end
  local models = require("models")
  if method == "awp" or method == "centroid_awp" then
    return models.resolve((ctx and ctx.model_dir) or models.default) .. "/calibration-" .. method .. ".json"
  elseif method == "grconvnet" or method == "grconvnet_awp" then
    return models.resolve((ctx and ctx.grconvnet_dir) or require("methods").grconvnet_default) .. "/calibration-" .. method .. ".json"
  end
  return xg.home .. "/assets/calibration/" .. method .. ".json"
end

-- A method's stored calibration, or nil.
function M.load_method(method, ctx)
  local path = M.path_for(method, ctx)
  if not xg.fs.exists(path) then return nil end
  return M.load_file(path)
end

-- The calibration stored with a model (MODEL/calibration.json), or nil.
function M.load(model_dir)
  if not model_dir then return nil end
  local path = model_dir .. "/calibration.json"
  if not xg.fs.exists(path) then return nil end
  return M.load_file(path)
end

-- A calibration file, checked: x and y lists of one length, y a monotone map into [0, 1]; the
-- same for its geometry entry where it has one.
function M.load_file(path)
  local ok, fit = pcall(xg.json.read, path)
  local function check(map, what)
    if type(map) ~= "table" or type(map.x) ~= "table" or type(map.y) ~= "table" or #map.x ~= #map.y or #map.x == 0 then
      error(("calibration: '%s'%s is not a calibration (need x and y lists of the same length)"):format(path, what), 3)
    end
    for k = 1, #map.x do
      if type(map.x[k]) ~= "number" or type(map.y[k]) ~= "number" or map.y[k] < 0 or map.y[k] > 1 or
          (k > 1 and (map.x[k] < map.x[k - 1] or map.y[k] < map.y[k - 1])) then
        error(("calibration: '%s'%s entry %d is not a monotone map into [0, 1]"):format(path, what, k), 3)
      end
    end
  end
  if not ok then check(nil, "") end
  check(fit, "")
  if fit.geometry ~= nil then check(fit.geometry, " (its geometry entry)") end
  return fit
end

-- Reliability diagram: observed success against the mean score per bin, one line per series
-- ({name, bins}), with the diagonal of a perfectly calibrated score.
function M.diagram(series, title)
  local lines = { { name = "calibrated (diagonal)", x = { 0, 1 }, y = { 0, 1 } } }
  for _, s in ipairs(series) do
    local x, y = {}, {}
    for _, b in ipairs(s.bins) do
      if b.n > 0 then x[#x + 1], y[#y + 1] = b.mean_score, b.rate end
    end
    lines[#lines + 1] = { name = s.name, x = x, y = y }
  end
  return xg.viz.plot({ series = lines, title = title, x_label = "predicted score (bin mean)",
    y_label = "observed success rate", width = 560, height = 460 })
end

return M
