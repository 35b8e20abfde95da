-- docs/lua-api.md is exactly what `xgrasp api-docs` writes from the bindings, and every function
-- reachable from `xg` and every xg type's methods has documentation.
local H = dofile(xg.home .. "/tests/lua/helpers.lua")

local problems = {}

-- 0. A plugin's function taken before its plugin loads (a stub that loads it on first call) is
-- documented as the real one: here xg.predictor.meta, which the model plugin defines. (Whether
-- the walk below met such a stub first depended on the table's hash order.)
local stub = xg.predictor.meta
local entry = xg.docs(stub)
H.expect(entry and entry.documented and entry.signature:find("xg.predictor.meta(dir)", 1, true),
  "a stub taken before its plugin loaded has the real function's documentation")

-- 1. Every bound function is documented: walk the live xg table and every registered type.
local missing, seen = {}, {}
local function check(name, fn)
  local e = xg.docs(fn)
  if not (e and e.documented) then missing[name] = true end
end
local function walk(t, prefix)
  if seen[t] then return end
  seen[t] = true
  for k, v in pairs(t) do
    if type(k) == "string" then
      local name = prefix .. "." .. k
      if type(v) == "function" then
        check(name, v)
      elseif type(v) == "table" then
        walk(v, name)
      end
    end
  end
end
walk(xg, "xg")
-- xg types: the metatables in the registry that share Image's __gc (the Proxy's)
local registry = debug.getregistry()
local proxy_gc = assert(registry.Image and registry.Image.__gc, "type Image is not registered")
local types = 0
for name, mt in pairs(registry) do
  if type(name) == "string" and type(mt) == "table" and rawget(mt, "__gc") == proxy_gc then
    types = types + 1
    local methods = rawget(mt, "__index")
    H.expect(type(methods) == "table", name .. " has no method table")
    for k, v in pairs(methods) do
      if type(v) == "function" then check(name .. ":" .. tostring(k), v) end
    end
  end
end
H.expect(types >= 9, "expected at least 9 xg types in the registry, found " .. types)
-- the registry's own walk agrees
for _, name in ipairs(xg.docs().undocumented) do missing[name] = true end
local names = {}
for name in pairs(missing) do names[#names + 1] = name end
table.sort(names)
if #names > 0 then
  problems[#problems + 1] = ("%d bound functions have no documentation (give each a doc string in "
    .. "its Function entry, see scripting/runtime.h):\n  %s"):format(#names, table.concat(names, "\n  "))
end

-- 2. The committed reference is what the generator writes now, byte for byte.
local function read(path)
  local f = assert(io.open(path, "rb"))
  local text = f:read("a")
  f:close()
  return text
end
local fresh = H.work .. "/lua-api.md"
H.expect_run(0, nil, "api-docs", "--out", fresh)
local generated = read(fresh)
local committed = read(xg.home .. "/docs/lua-api.md")
if generated ~= committed then
  local line, a, b = 1
  local ga, ca = generated:gmatch("([^\n]*)\n?"), committed:gmatch("([^\n]*)\n?")
  repeat
    a, b = ga(), ca()
    if a ~= b then break end
    line = line + 1
  until a == nil and b == nil
  problems[#problems + 1] = ("docs/lua-api.md differs from the bindings' documentation (first at "
    .. "line %d:\n  committed: %s\n  generated: %s)\nrun `xgrasp api-docs --out docs/lua-api.md` "
    .. "and commit the result"):format(line, tostring(b), tostring(a))
end

if #problems > 0 then error(table.concat(problems, "\n\n"), 0) end
print("test_api_docs: ok")
