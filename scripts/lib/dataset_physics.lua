-- dataset_physics: MuJoCo outcomes for rule-feasible actions of a dataset's scenes (`xgrasp
-- dataset --physics`, docs/dataset-format.md "Physics labels"). The rule is the labeller and the
-- first filter; physics says which of the actions it accepts actually lift and hold.
--
--   local physics = require("dataset_physics")
--   local made = physics.label(dir, scenes, grippers, { points = 8, threads = 0 }, bar)
--
-- Per scene and gripper one file, DIR/physics/scene-000042-NAME.json, written atomically:
-- `points` feasible grasp points of the scene's labels (half the most feasible, half spread over
-- the rest), at each
-- two actions (the rule's best: the smallest feasible width at the middle of the longest run of
-- feasible angles there; and one feasible action drawn from a generator seeded by the scene, the
-- gripper and the point), each tried once in MuJoCo (lift, hold, shake, as `xgrasp sim`). A file
-- that exists with the same parameters is kept, so a run resumes; the choice and the trials are
-- deterministic, so a rerun writes the same bytes.
local M = {}

M.FORMAT = "xgrasp-physics-labels"
M.VERSION = 1

function M.path(dir, k, gripper)
  return ("%s/physics/scene-%06d-%s.json"):format(dir, k, (gripper:gsub("[^%w_%-]", "_")))
end

-- A small deterministic generator (an LCG on 2^31), the same on every machine.
local function lcg(seed)
  local state = seed % 2147483647
  if state <= 0 then state = state + 2147483646 end
  return function(n)
    state = (state * 48271) % 2147483647
    return state % n
  end
end

-- The rule's best action among `feasible` (check_all's booleans, index a = i * 12 + j + 1): the
-- smallest width with a feasible angle, and there the middle of the longest circular run of
-- feasible angles.
local function best_action(feasible)
  for j = 0, 11 do
    local ok = {}
    local any = false
    for i = 0, 71 do
      ok[i] = feasible[i * 12 + j + 1] == true
      any = any or ok[i]
    end
    if any then
      local best_len, best_mid = 0, 0  -- every angle feasible: no run starts, angle 0
      for start = 0, 71 do
        if ok[start] and not ok[(start + 71) % 72] then
          local len = 0
          while len < 72 and ok[(start + len) % 72] do len = len + 1 end
          if len > best_len then best_len, best_mid = len, (start + (len - 1) // 2) % 72 end
        end
      end
      return best_mid, j
    end
  end
end

-- The actions tried at one point: {angle_index, width_index, pick}.
local function actions_at(feasible, rng)
  local list = {}
  local i, j = best_action(feasible)
  if not i then return list end
  list[1] = { i, j, "best" }
  local all = {}
  for a = 1, 864 do
    if feasible[a] and a ~= i * 12 + j + 1 then all[#all + 1] = a end
  end
  if #all > 0 then
    local a = all[rng(#all) + 1] - 1
    list[2] = { a // 12, a % 12, "random" }
  end
  return list
end

-- The grasp points tried: up to `n` feasible points of the labels, half of them those with the
-- most feasible actions (where a search picks), the rest spread evenly over the others (the
-- marginal ones a wrong mask leads to).
local function chosen_points(labels, n)
  local feasible = {}
  for k, p in ipairs(labels.points) do
    if p[4] > 0 then feasible[#feasible + 1] = { p = p, k = k } end
  end
  table.sort(feasible, function(a, b)
    if a.p[4] ~= b.p[4] then return a.p[4] > b.p[4] end
    return a.k < b.k
  end)
  local out = {}
  local m = #feasible
  if m <= n then
    for _, f in ipairs(feasible) do out[#out + 1] = f.p end
    return out
  end
  local top = (n + 1) // 2
  for t = 1, top do out[#out + 1] = feasible[t].p end
  local rest, want = m - top, n - top
  for t = 1, want do out[#out + 1] = feasible[top + math.floor((t - 0.5) * rest / want) + 1].p end
  return out
end

-- Whether `path` already holds this scene's labels for the same parameters.
local function done(path, params)
  if not xg.fs.exists(path) then return false end
  local ok, doc = pcall(xg.json.read, path)
  if not ok or type(doc) ~= "table" or doc.format ~= M.FORMAT or doc.version ~= M.VERSION then return false end
  return doc.points_per_scene == params.points and doc.seed == params.seed
end

-- Labels scenes `scenes` (0-based indices) of the dataset in `dir` for each of `grippers`
-- ({name =, gripper =, rule =}); returns how many files it wrote and how many it kept. `bar` (a
-- progress bar, may be nil) steps once per scene and gripper.
function M.label(dir, scenes, grippers, params, bar)
  xg.fs.mkdir(dir .. "/physics")
  local wrote, kept = 0, 0
  for _, k in ipairs(scenes) do
    local scene_dir = ("%s/scenes/scene-%06d"):format(dir, k)
    local scene, world
    for gi, g in ipairs(grippers) do
      local path = M.path(dir, k, g.name)
      if done(path, params) then
        kept = kept + 1
      else
        scene = scene or xg.scene.load(scene_dir)
        local doc = { format = M.FORMAT, version = M.VERSION, scene = k, gripper = g.name,
          points_per_scene = params.points, seed = params.seed, trials = {} }
        local ok_world, w = true, world
        if not w then ok_world, w = pcall(xg.sim.world, scene) end
        if not ok_world then
          -- The scene cannot be rebuilt for physics (recorded, so a rerun does not retry forever).
          doc.error = tostring(w)
        else
          world = w
          local labels = xg.dataset.labels(("%s/labels-%s.xgl"):format(scene_dir, g.name))
          local rng = lcg(params.seed * 1000003 + k * 7919 + gi * 104729 + 1)
          local jobs, meta = {}, {}
          for _, p in ipairs(chosen_points(labels, params.points)) do
            local feasible = g.rule:check_all(scene, p[1], p[2])
            for _, a in ipairs(actions_at(feasible, rng)) do
              jobs[#jobs + 1] = { world = world, gripper = g.gripper,
                grasp = { point_px = { p[1], p[2] }, angle_index = a[1], width_index = a[2] } }
              meta[#meta + 1] = { u = p[1], v = p[2], target = p[3], angle_index = a[1], width_index = a[2],
                pick = a[3], feasible_actions = p[4] }
            end
          end
          local results = #jobs > 0 and xg.sim.trials(jobs, { threads = params.threads }) or {}
          local held = 0
          for t, r in ipairs(results) do
            local m = meta[t]
            m.success, m.outcome = r.success == true, r.outcome
            if r.error then m.error = r.error else
              m.lift_mm, m.others_moved_mm = r.lift_m * 1000, r.others_moved_m * 1000
              m.fingers_touching = r.fingers_touching
            end
            if m.success then held = held + 1 end
            doc.trials[t] = m
          end
          doc.held = held
        end
        xg.json.write(path, doc)
        wrote = wrote + 1
      end
      if bar then bar:step() end
    end
  end
  return wrote, kept
end

-- Totals over the files in DIR/physics: {[gripper] = {files, trials, held, errors}}.
function M.summary(dir)
  local out = {}
  if not xg.fs.exists(dir .. "/physics") then return out end
  for _, name in ipairs(xg.fs.list(dir .. "/physics")) do
    if name:match("%.json$") then
      local ok, doc = pcall(xg.json.read, dir .. "/physics/" .. name)
      if ok and type(doc) == "table" and doc.format == M.FORMAT then
        local s = out[doc.gripper] or { files = 0, trials = 0, held = 0, errors = 0 }
        out[doc.gripper] = s
        s.files = s.files + 1
        if doc.error then s.errors = s.errors + 1 end
        for _, t in ipairs(doc.trials or {}) do
          s.trials = s.trials + 1
          if t.success then s.held = s.held + 1 end
        end
      end
    end
  end
  return out
end

return M
