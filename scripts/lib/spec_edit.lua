-- spec_edit: a gripper spec as data, changed by named design parameters and written back as a
-- spec file (what `xgrasp sweep` varies).
--
--   local edit = require("spec_edit")
--   local t = xg.gripper.file_table("2f-v1")
--   local v = edit.apply(t, { stroke_mm = 120, pad_across_mm = 30 })   -- a changed copy
--   edit.write(v, "out/2f-v1-stroke120.lua")
local M = {}

-- The parameters and what they change.
M.params = {
  stroke_mm = "w_max - w_min; every linear finger's open contact moves out (or in) along its closing direction by half the change, so the closed pose stays",
  pad_across_mm = "every rectangle pad's width across the closing direction",
  pad_thick_mm = "every rectangle pad's depth behind its contact point",
  band_mm = "the fingertip band height (how much of the finger the top-down mask shows)",
}

local function copy(v)
  if type(v) ~= "table" then return v end
  local out = {}
  for k, x in pairs(v) do out[k] = copy(x) end
  return out
end

local function unit(x, y)
  local n = math.sqrt(x * x + y * y)
  if n < 1e-12 then return 0, 0 end
  return x / n, y / n
end

-- A copy of spec table `t` with `values` ({name = value}) applied; errors name the parameter.
function M.apply(t, values)
  if t.urdf then error("spec_edit: URDF sidecars have no design parameters to sweep; give a spec file", 2) end
  local s = copy(t)
  for name, v in pairs(values) do
    if not M.params[name] then
      local known = {}
      for k in pairs(M.params) do known[#known + 1] = k end
      table.sort(known)
      error(("spec_edit: unknown parameter '%s' (known: %s)"):format(name, table.concat(known, ", ")), 2)
    end
    if type(v) ~= "number" or v ~= v then error(("spec_edit: %s must be a number"):format(name), 2) end
    if name == "stroke_mm" then
      if v <= 0 then error(("spec_edit: stroke_mm must be > 0, got %g"):format(v), 2) end
      local old = s.w_max_mm - s.w_min_mm
      local delta = v - old
      for k, f in ipairs(s.fingers) do
        if (f.law or "linear") ~= "linear" then
          error(("spec_edit: stroke_mm needs linear fingers; fingers[%d] is %s"):format(k, f.law), 2)
        end
        local dx, dy
        if f.close_dir then dx, dy = unit(f.close_dir[1], f.close_dir[2])
        else dx, dy = unit(-f.root_mm[1], -f.root_mm[2]) end
        -- The open contact moves against the closing direction by half the change of stroke (the
        -- default travel is half the stroke); an explicit travel grows by as much.
        local share = f.travel_mm and f.travel_mm / old or 0.5
        f.root_mm = { f.root_mm[1] - dx * delta * share, f.root_mm[2] - dy * delta * share }
        if f.travel_mm then f.travel_mm = f.travel_mm + delta * share end
      end
      s.w_max_mm = s.w_min_mm + v
    elseif name == "pad_across_mm" or name == "pad_thick_mm" then
      if v <= 0 then error(("spec_edit: %s must be > 0, got %g"):format(name, v), 2) end
      for k, f in ipairs(s.fingers) do
        if not f.pad then error(("spec_edit: %s needs rectangle pads; fingers[%d] has a polygon"):format(name, k), 2) end
        f.pad[name == "pad_across_mm" and "across_mm" or "thick_mm"] = v
      end
    elseif name == "band_mm" then
      if v <= 0 then error(("spec_edit: band_mm must be > 0, got %g"):format(v), 2) end
      s.band_mm = v
    end
  end
  return s
end

-- Lua source for a value (keys sorted, numbers round-tripping).
local function source(v, indent)
  indent = indent or ""
  if type(v) == "number" then
    if math.type(v) == "integer" then return tostring(v) end
    return ("%.17g"):format(v)
  elseif type(v) == "string" then
    return ("%q"):format(v)
  elseif type(v) == "boolean" then
    return tostring(v)
  elseif type(v) ~= "table" then
    error("spec_edit: cannot write a " .. type(v), 3)
  end
  local n = #v
  local parts = {}
  for k = 1, n do parts[#parts + 1] = source(v[k], indent .. "  ") end
  local keys = {}
  for k in pairs(v) do
    if not (math.type(k) == "integer" and k >= 1 and k <= n) then keys[#keys + 1] = k end
  end
  table.sort(keys, function(a, b) return tostring(a) < tostring(b) end)
  for _, k in ipairs(keys) do
    local key = (type(k) == "string" and k:match("^[%a_][%w_]*$")) and k or ("[" .. source(k) .. "]")
    parts[#parts + 1] = key .. " = " .. source(v[k], indent .. "  ")
  end
  if #parts == 0 then return "{}" end
  return "{\n" .. indent .. "  " .. table.concat(parts, ",\n" .. indent .. "  ") .. ",\n" .. indent .. "}"
end

-- Writes spec table `t` as a spec file (atomically).
function M.write(t, path, comment)
  local text = (comment and ("-- " .. comment .. "\n") or "") .. "return " .. source(t) .. "\n"
  require("cli").write_text(path, text)
end

return M
