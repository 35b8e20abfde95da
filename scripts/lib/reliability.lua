-- reliability: the reliability diagrams of a Table 1 run, from its trials.json: per view, every
-- method's score binned against how often its grasp passed the rule, the expected calibration
-- error (ECE), and each method's calibrated score where it has a calibration (calibration.lua's
-- path_for: beside its model, or assets/calibration/).
--
--   local text = require("reliability").write(DIR)   -- reliability-<view>.png, reliability.json
local cal = require("calibration")
local M = {}

-- The (score, success, none) triples of one method in one view. A "none" answer (no feasible
-- grasp, a failure) has no score: it is the lowest score, and its calibrated confidence is 0.
local function pairs_of(trials, view, method)
  local out = {}
  for _, t in ipairs(trials) do
    if t.view == view and t.method == method then
      local none = t.none == true or type(t.score) ~= "number"
      out[#out + 1] = { score = none and 0 or t.score, none = none, success = t.success == true }
    end
  end
  return out
end

function M.write(dir)
  local run = xg.json.read(dir .. "/trials.json")
  if type(run) ~= "table" or type(run.trials) ~= "table" then
    error(("reliability: '%s/trials.json' holds no trials"):format(dir), 2)
  end
  -- A run of the previous release names its methods by their old names: read them as the new ones.
  local canonical = require("methods").canonical
  for _, t in ipairs(run.trials) do t.method = canonical(t.method) end
  for k, name in ipairs(run.methods or {}) do run.methods[k] = canonical(name) end
  local doc, text = {}, { "", "Reliability of each method's score (10 bins; ECE = expected calibration error):", "" }
  text[#text + 1] = "| view | method | ECE, score as returned | ECE, calibrated | calibration |"
  text[#text + 1] = "|---|---|---:|---:|---|"
  for _, view in ipairs(run.views or { "canonical" }) do
    local series = {}
    doc[view] = {}
    for _, method in ipairs(run.methods or {}) do
      local list = pairs_of(run.trials, view, method)
      if #list > 0 then
        local scored = {}
        local unit = true
        for _, p in ipairs(list) do
          if not p.none then
            scored[#scored + 1] = p
            unit = unit and p.score >= 0 and p.score <= 1
          end
        end
        local successes = 0
        for _, p in ipairs(list) do successes = successes + (p.success and 1 or 0) end
        if #scored == 0 and successes > 0 then
          -- Grasps that succeed without a score: this run did not record the method's scores.
          text[#text + 1] = ("| %s | %s | - | - | no scores recorded in this run |"):format(view, method)
          goto continue
        end
        -- Scores outside [0, 1] (a distance, a quality) are drawn by rank; "none" ranks lowest.
        local raw = list
        if not unit then
          local ranked = {}
          for k, p in ipairs(list) do ranked[k] = { score = p.none and -math.huge or p.score, success = p.success } end
          raw = cal.normalise(ranked)
        end
        local r = cal.reliability(raw, 10)
        local entry = { ece = r.ece, n = r.n, bins = r.bins, score = unit and "raw" or "rank" }
        series[#series + 1] = { name = method .. (unit and "" or " (rank)"), bins = r.bins }
        local fit = cal.load_method(method)
        local calibrated_ece = "-"
        if fit then
          local calibrated = {}
          for k, p in ipairs(list) do
            calibrated[k] = { score = p.none and 0 or cal.apply(fit, p.score), success = p.success }
          end
          local rc = cal.reliability(calibrated, 10)
          entry.calibrated = { ece = rc.ece, bins = rc.bins, file = cal.path_for(method):gsub("^" .. xg.home:gsub("%p", "%%%0") .. "/", "") }
          series[#series + 1] = { name = method .. " calibrated", bins = rc.bins }
          calibrated_ece = ("%.3f"):format(rc.ece)
        end
        doc[view][method] = entry
        text[#text + 1] = ("| %s | %s | %.3f%s | %s | %s |"):format(view, method, r.ece, unit and "" or " (rank)",
          calibrated_ece, entry.calibrated and entry.calibrated.file or "none")
      end
      ::continue::
    end
    cal.diagram(series, "reliability, " .. view .. " view"):save(dir .. "/reliability-" .. view .. ".png")
  end
  xg.json.write(dir .. "/reliability.json", doc)
  text[#text + 1] = ""
  text[#text + 1] = "wrote     " .. dir .. "/reliability.json, reliability-<view>.png"
  return table.concat(text, "\n") .. "\n"
end

return M
