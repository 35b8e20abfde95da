-- Gripper spec files (Lua tables evaluated in an empty state) for `xgrasp gripper check` and
-- `xgrasp atlas --gripper`: syntax errors, CPU and memory burners, wrong types, degenerate
-- fingers, I/O attempts.
return function(L, root)
  local function pick(v, default) if v == nil then return default end return v end
  local c = L.category(root, "specs", "gripper spec files through xgrasp gripper check")
  local finger = function(x, y) return ("{ root_mm = { %s, %s }, pad = { across_mm = 20, thick_mm = 8 } }"):format(x, y) end
  local function spec(o)
    o = o or {}
    local fields = {
      { "name", pick(o.name, '"corpus"') }, { "source", pick(o.source, '"hostile-input corpus"') },
      { "w_min_mm", pick(o.w_min, "0") }, { "w_max_mm", pick(o.w_max, "70") }, { "band_mm", pick(o.band, "10") },
      { "fingers", pick(o.fingers, "{ " .. finger(35, 0) .. ", " .. finger(-35, 0) .. " }") },
    }
    local t = { (o.pre or "") .. "return {" }
    for _, f in ipairs(fields) do
      if f[2] ~= false then t[#t + 1] = "  " .. f[1] .. " = " .. f[2] .. "," end
    end
    t[#t + 1] = (o.extra or "") .. "}"
    return table.concat(t, "\n") .. "\n"
  end
  local function case(id, expect, needle, text, cmd)
    local file = id .. ".lua"
    c:file(file, text)
    c:case(id, expect, expect == "refused" and (needle or file) or "-",
      (cmd or "{x} gripper check {d}/FILE"):gsub("FILE", file, 1))
  end
  local function body(id, needle, code) case(id, "refused", needle, code) end

  -- Valid specs (accepted).
  case("valid-2f", "accepted", nil, spec())
  case("valid-3f", "accepted", nil, spec({ fingers = "{ " .. finger(30, 0) .. ", " .. finger(-15, 25.98) .. ", " .. finger(-15, -25.98) .. " }" }))
  case("valid-computed", "accepted", nil, "local w = 35\n" .. spec({ fingers = "{ " .. finger("w", 0) .. ", " .. finger("-w", 0) .. " }" }))
  case("atlas-valid", "accepted", nil, spec(), "{x} atlas --gripper {d}/FILE --out {o} --angle-stride 12")

  -- Not a table.
  body("syntax-error", nil, "return { name = \n")
  body("returns-nothing", nil, "local x = 1\n")
  body("returns-number", nil, "return 42\n")
  body("returns-string", nil, 'return "2f-v1"\n')
  body("error-string", nil, 'error("boom")\n')
  body("error-table", nil, "error({ code = 1 })\n")
  body("error-tostring-loop", nil, "error(setmetatable({}, { __tostring = function() while true do end end }))\n")
  body("binary-chunk", nil, "\27Lua\84\0\25\147\r\n\26\n" .. L.random(2).bytes(200))
  body("empty-file", nil, "")

  -- CPU, memory and stack burners.
  body("infinite-loop", nil, "while true do end\n")
  body("string-rep-huge", nil, "local s = string.rep('x', 2^40)\nreturn {}\n")
  body("string-rep-empty-sep", nil, "local s = string.rep('', 2^50, '')\nreturn {}\n")
  body("pattern-backtracking", nil, "local s = ('a'):rep(20000)\nlocal r = s:find('.-.-.-.-.-b')\nreturn {}\n")
  body("table-growth", nil, "local t = {}\nfor i = 1, 1e10 do t[i] = i end\nreturn {}\n")
  body("deep-recursion", nil, "local function f(n) return 1 + f(n + 1) end\nreturn f(1)\n")
  body("deep-table-recursion", nil, "local function f(n) return { f(n + 1) } end\nreturn f(1)\n")
  body("coroutine-churn", nil, "local n = 0\nwhile true do\n  local co = coroutine.wrap(function() coroutine.yield(1) end)\n  co() n = n + 1\nend\n")
  body("string-format-width", nil, "local s = string.format('%99999999999d', 1)\nreturn {}\n")

  -- I/O and escapes.
  body("io-open", nil, "local f = io.open('/etc/passwd')\nreturn { name = f:read('a') }\n")
  body("os-execute", nil, "os.execute('touch escaped-spec')\nreturn {}\n")
  body("require", nil, "local os = require('os')\nreturn {}\n")
  body("dofile", nil, "return dofile('/etc/passwd')\n")
  body("debug-library", nil, "debug.sethook(function() end, '', 1)\nreturn {}\n")
  body("os-exit-zero", nil, "os.exit(0)\n")
  body("xg-access", nil, "return xg.gripper.load('2f-v1')\n")

  -- Wrong types and values.
  body("w-min-string", "w_min_mm", spec({ w_min = '"0"' }))
  body("w-max-table", "w_max_mm", spec({ w_max = "{}" }))
  body("w-max-nan", "w_max_mm", spec({ w_max = "0/0" }))
  body("w-max-huge", "w_max_mm", spec({ w_max = "1e9" }))
  body("w-min-above-max", "w_min", spec({ w_min = "80" }))
  body("w-min-negative", "w_min", spec({ w_min = "-10" }))
  body("band-zero", "band_mm", spec({ band = "0" }))
  body("name-missing", "name", spec({ name = false }))
  body("name-number", "name", spec({ name = "42" }))
  body("name-path", "name", spec({ name = '"../../etc/passwd"' }))
  body("name-huge", "name", spec({ name = "string.rep('n', 100000)" }))
  body("source-missing", "source", spec({ source = false }))
  body("fingers-string", "fingers", spec({ fingers = '"two"' }))
  body("fingers-empty", "fingers", spec({ fingers = "{}" }))
  body("fingers-too-many", "fingers", spec({ fingers = "(function() local t = {} for i = 1, 1000 do t[i] = { root_mm = { i, 0 }, pad = { across_mm = 1, thick_mm = 1 } } end return t end)()" }))
  body("finger-root-short", "root_mm", spec({ fingers = "{ { root_mm = { 35 }, pad = { across_mm = 20, thick_mm = 8 } }, " .. finger(-35, 0) .. " }" }))
  body("finger-root-nan", "root_mm", spec({ fingers = "{ " .. finger("0/0", 0) .. ", " .. finger(-35, 0) .. " }" }))
  body("finger-pad-zero", "pad", spec({ fingers = "{ { root_mm = { 35, 0 }, pad = { across_mm = 0, thick_mm = 0 } }, " .. finger(-35, 0) .. " }" }))
  body("finger-pad-negative", "pad", spec({ fingers = "{ { root_mm = { 35, 0 }, pad = { across_mm = 20, thick_mm = -8 } }, " .. finger(-35, 0) .. " }" }))
  body("finger-no-pad", "pad", spec({ fingers = "{ { root_mm = { 35, 0 } }, " .. finger(-35, 0) .. " }" }))
  body("fingers-same-place", nil, spec({ fingers = "{ " .. finger(35, 0) .. ", " .. finger(35, 0) .. " }" }))
  body("finger-law-unknown", "law", spec({ fingers = "{ { root_mm = { 35, 0 }, law = 'teleport', pad = { across_mm = 20, thick_mm = 8 } }, " .. finger(-35, 0) .. " }" }))
  body("finger-rotary-no-pivot", "pivot_mm", spec({ fingers = "{ { root_mm = { 35, 0 }, law = 'rotary', sweep_deg = 30, pad = { across_mm = 20, thick_mm = 8 } }, " .. finger(-35, 0) .. " }" }))
  body("polygon-two-points", "pad_polygon_mm", spec({ fingers = "{ { root_mm = { 35, 0 }, pad_polygon_mm = { { 0, 0 }, { 1, 1 } } }, " .. finger(-35, 0) .. " }" }))
  body("polygon-self-crossing", "pad_polygon_mm", spec({ fingers = "{ { root_mm = { 35, 0 }, pad_polygon_mm = { { 0, 0 }, { 10, 10 }, { 10, 0 }, { 0, 10 } } }, " .. finger(-35, 0) .. " }" }))
  body("self-containing-table", nil, "local t = { name = 'x', source = 'y', w_min_mm = 0, w_max_mm = 70, band_mm = 10 }\nt.fingers = { t, t }\nreturn t\n")
  body("metatable-index", nil, "return setmetatable({}, { __index = function(t, k) while true do end end })\n")
  c:case("atlas-nan-width", "refused", "w_max_mm", "{x} atlas --gripper {d}/w-max-nan.lua --out {o}")
  c:case("missing-spec", "refused", "gone.lua", "{x} gripper check {d}/gone.lua")
  return c
end
