-- reliability: the reliability diagrams of a Table 1 run, from its trials.json: per view, every
-- method's score binned against how often its grasp passed the rule, the expected calibration
-- error (ECE), and for the default method its calibrated score (the model's calibration.json).
--
--   local text = require("reliability").write(DIR)   -- reliability-<view>.png, reliability.json
local cal = require("calibration")
local M = {}

-- The (score, success) pairs of one method in one view; a "none" answer is score 0, a failure.
local function pairs_of(trials, view, method)
  local out = {}
  for _, t in ipairs(trials) do
    if t.view == view and t.method == method then
      out[#out + 1] = { score = (not t.none and type(t.score) == "number") and t.score or 0, success = t.success == true }
    end
  end
  return out
end

function M.write(dir)
  local run = xg.json.read(dir .. "/trials.json")
  if type(run) ~= "table" or type(run.trials) ~= "table" then
    error(("reliability: '%s/trials.json' holds no trials"):format(dir), 2)
  end
  local fit = cal.load(require("predictors").model_dir("search"))
  local doc, text = {}, { "", "Reliability of each method's score (10 bins; ECE = expected calibration error):", "" }
  text[#text + 1] = "| view | method | ECE | score |"
  text[#text + 1] = "|---|---|---:|---|"
  for _, view in ipairs(run.views or { "canonical" }) do
    local series = {}
    doc[view] = {}
    for _, method in ipairs(run.methods or {}) do
      local list = pairs_of(run.trials, view, method)
      if #list > 0 then
        local kind = "raw"
        if not cal.in_unit_range(list) then list, kind = cal.normalise(list), "rank" end
        local r = cal.reliability(list, 10)
        doc[view][method] = { ece = r.ece, n = r.n, bins = r.bins, score = kind }
        series[#series + 1] = { name = method .. (kind == "rank" and " (rank)" or ""), bins = r.bins }
        text[#text + 1] = ("| %s | %s | %.3f | %s |"):format(view, method, r.ece, kind == "rank" and "rank of the score (not in [0, 1])" or "as returned")
        if method == "search" and fit then
          local calibrated = {}
          for k, p in ipairs(list) do calibrated[k] = { score = cal.apply(fit, p.score), success = p.success } end
          local rc = cal.reliability(calibrated, 10)
          doc[view]["search_calibrated"] = { ece = rc.ece, n = rc.n, bins = rc.bins, score = "calibrated" }
          series[#series + 1] = { name = "search calibrated", bins = rc.bins }
          text[#text + 1] = ("| %s | search, calibrated | %.3f | calibration.json of the model |"):format(view, rc.ece)
        end
      end
    end
    cal.diagram(series, "reliability, " .. view .. " view"):save(dir .. "/reliability-" .. view .. ".png")
  end
  xg.json.write(dir .. "/reliability.json", doc)
  text[#text + 1] = ""
  text[#text + 1] = "wrote     " .. dir .. "/reliability.json, reliability-<view>.png"
  return table.concat(text, "\n") .. "\n"
end

return M
