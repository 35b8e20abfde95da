-- Every documented binding (from xg.docs()) called with hostile arguments: nil, NaN, +-inf,
-- +-2^63, -1, 0, huge strings, wrong types, huge tables, functions, userdata of other types.
-- Run by tests/hostile/run_bindings.sh inside a PID namespace with a sentinel process beside it,
-- with and without --sandbox: a call may fail (a Lua error is the expected answer), but it must
-- not crash, hang, or signal any process it did not start.
--   xgrasp [--sandbox --out WORK] run bindings.lua WORK
-- Prints one line per binding to stderr before calling it (so a crash or hang names it) and
-- "hostile bindings: N bindings, M calls, K errors" at the end.
local work = assert(arg[1], "usage: bindings.lua WORK")

-- Bindings not called, each with its reason.
local skipped = {
  ["xg.exit"] = "ends the script by design (its argument range is tested in state_exit_code)",
  ["xg.window.wait_key"] = "waits up to its argument in ms for a key, by design (2^31 - 1 ms is 25 days)",
}

local huge_string = string.rep("x", 1 << 20)
local huge_table = {}
for k = 1, 100000 do huge_table[k] = k end
local hostile = {
  { "nil", nil }, { "NaN", 0 / 0 }, { "inf", math.huge }, { "-inf", -math.huge },
  { "2^63-1", math.maxinteger }, { "-2^63", math.mininteger }, { "2^63 (float)", 2.0 ^ 63 },
  { "-1", -1 }, { "0", 0 }, { "2^31", 1 << 31 }, { "0.5", 0.5 },
  { "huge string", huge_string }, { "empty string", "" }, { "NUL string", "a\0b" },
  { "true", true }, { "empty table", {} }, { "huge table", huge_table },
  { "nested table", setmetatable({}, { __index = function() error("hostile __index") end }) },
  { "function", function() error("hostile callback") end },
  { "coroutine", coroutine.create(function() end) },
}

-- One live object of each type, made the ordinary way (nil where it cannot be made here).
local function try(f, ...)
  local ok, v = pcall(f, ...)
  return ok and v or nil
end
local objects = {}
objects.Scene = try(xg.scene.synthetic, { seed = 1 })
objects.Image = objects.Scene and try(objects.Scene.rgb, objects.Scene)
objects.Gripper = try(xg.gripper.load, "wsg50")
objects.Atlas = objects.Gripper and try(objects.Gripper.atlas, objects.Gripper)
objects.RuleAtlas = objects.Atlas and try(xg.label.rule, objects.Atlas)
local family = (xg.object.families())[1]
objects.Object = try(xg.object.procedural, type(family) == "table" and family.name or family)
objects.Model = try(xg.model.load, xg.home .. "/assets/models/default")
objects.Predictor = try(xg.predictor.load, { model = xg.home .. "/assets/models/scene" })
objects.SceneAnalysis = objects.Predictor and objects.Scene and
  try(objects.Predictor.analyse, objects.Predictor, objects.Scene)
objects.GrConvNet = try(xg.grconvnet.create, {})
objects.SimWorld = objects.Scene and try(xg.sim.world, objects.Scene)
objects.Tensor = objects.Model and objects.Scene and objects.Atlas and
  try(objects.Model.embeddings, objects.Model, objects.Scene, 100, 100, objects.Atlas)
do
  local pcd = work .. "/hostile.pcd"
  local f = io.open(pcd, "w")
  if f then
    f:write("# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n" ..
      "WIDTH 3\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 3\nDATA ascii\n0 0 0.5\n0.01 0 0.5\n0 0.01 0.5\n")
    f:close()
    objects.Cloud = try(xg.cloud.load, pcd)
  end
  objects.Dataset = try(xg.dataset.create, { out = work .. "/ds", scenes = 1, grippers = { "2f-v1" } })
end

-- A busy_core child alive the whole time (outside the sandbox): a bad pid must be refused even
-- while this process has a child that waitpid(-1, WNOHANG) would report as running.
local keeper_ok, keeper = pcall(xg.time.busy_core)

local calls, errors = 0, 0
local function call(f, ...)
  calls = calls + 1
  local r = table.pack(pcall(f, ...))
  if not r[1] then
    errors = errors + 1
  elseif f == xg.time.busy_core and math.type(r[2]) == "integer" then
    xg.time.stop_busy(r[2]) -- the harness's own child
  end
end

-- f with each hostile value at each of the first three positions (the others nil), after the
-- fixed leading arguments `lead` (the object for a method).
local function attack(f, lead)
  local n = #lead
  local args = {}
  for k = 1, n do args[k] = lead[k] end
  call(f, table.unpack(args, 1, n))
  for pos = 1, 3 do
    for _, h in ipairs(hostile) do
      for k = n + 1, n + 3 do args[k] = nil end
      args[n + pos] = h[2]
      call(f, table.unpack(args, 1, n + 3))
    end
  end
  -- Every value at once, and a number after a real object of each type (the right type at the
  -- wrong position, or the next argument out of range).
  for _, h in ipairs(hostile) do call(f, table.unpack(lead, 1, n), h[2], h[2], h[2], h[2]) end
  for _, o in pairs(objects) do
    call(f, table.unpack(lead, 1, n), o)
    call(f, table.unpack(lead, 1, n), o, math.maxinteger, -1)
    call(f, table.unpack(lead, 1, n), o, objects.Atlas, math.mininteger, 0 / 0)
  end
end

local function resolve(qualified)
  local v = _G
  for part in qualified:gmatch("[^%.]+") do
    if type(v) ~= "table" then return nil end
    v = v[part]
  end
  return v
end

local docs = xg.docs()
local bindings, missing = 0, {}
local later = {} -- release() and __close last: they end the object's life
for _, section in ipairs(docs.sections) do
  for _, entry in ipairs(section.functions or {}) do
    local name = entry.name
    if skipped[name] then
      io.stderr:write(("skip %s: %s\n"):format(name, skipped[name]))
    elseif section.kind == "type" or section.kind == "common" then
      local type_name, method = name:match("^([%w_]+):([%w_]+)$")
      local targets = {}
      if section.kind == "common" then
        for t, o in pairs(objects) do targets[#targets + 1] = { t, o } end
        table.sort(targets, function(a, b) return a[1] < b[1] end)
      elseif objects[type_name] then
        targets[1] = { type_name, objects[type_name] }
      end
      method = method or name:match(":([%w_]+)$")
      if method == "release" then
        later[#later + 1] = { name, targets, method }
      elseif #targets == 0 then
        missing[#missing + 1] = name
      else
        for _, t in ipairs(targets) do
          local f = t[2][method]
          if type(f) == "function" then
            io.stderr:write(("call %s on %s\n"):format(name, t[1]))
            bindings = bindings + 1
            attack(f, { t[2] })
            for _, h in ipairs(hostile) do call(f, h[2]) end -- a hostile self
          end
        end
      end
    else
      local f = resolve(name)
      if type(f) == "function" then
        io.stderr:write(("call %s\n"):format(name))
        bindings = bindings + 1
        attack(f, {})
      else
        missing[#missing + 1] = name
      end
    end
  end
end
for _, l in ipairs(later) do
  for _, t in ipairs(l[2]) do
    io.stderr:write(("call %s on %s\n"):format(l[1], t[1]))
    bindings = bindings + 1
    local f = t[2][l[3]]
    for _, h in ipairs(hostile) do call(f, h[2]) end
    call(f, t[2], math.maxinteger)
    call(f, t[2])
    call(f, t[2]) -- twice
  end
end

-- After every object was released, each method on a released object is an error, not a crash.
for type_name, o in pairs(objects) do
  local mt = getmetatable(o)
  local index = type(mt) == "table" and rawget(mt, "__index")
  if type(index) == "table" then
    for _, f in pairs(index) do
      if type(f) == "function" then call(f, o, 0, 0) end
    end
  end
end

if keeper_ok then xg.time.stop_busy(keeper) end

if #missing > 0 then
  table.sort(missing)
  io.stderr:write("not called (no object of the type could be made here): " .. table.concat(missing, ", ") .. "\n")
end
print(("hostile bindings: %d bindings, %d calls, %d errors"):format(bindings, calls, errors))
