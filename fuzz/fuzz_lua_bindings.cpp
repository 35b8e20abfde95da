// Every documented binding (xg.docs()) called with arguments decoded from the input: the first
// two bytes pick the binding, the rest give up to four arguments (nil, 64-bit integers, floats
// with every bit pattern, so NaN and inf, strings, booleans, tables, a function, or one of the
// live objects of each type). tests/hostile/bindings.lua calls the same bindings with a fixed
// hostile list; this searches beyond it. The state is sandboxed into the scratch folder, so no
// file outside it is written and no process is started or signalled. A Lua error is the expected
// answer; a crash, a sanitiser report or a hang is a finding.
#include <cstdlib>

#include "fuzz/fuzz_util.h"
#include "scripting/state.h"

namespace {

constexpr const char* kSetUp = R"lua(
-- Slow by design (training, physics trials, datasets) or ending the script: not fuzzed.
local skip = { ["xg.exit"] = true, ["xg.window.wait_key"] = true, ["xg.window.show"] = true,
  ["xg.model.train"] = true, ["xg.grconvnet.train"] = true, ["xg.predictor.train"] = true,
  ["xg.predictor.train_ranks"] = true, ["xg.sim.trial"] = true, ["xg.sim.trials"] = true,
  ["xg.choose"] = true, ["xg.viz.tsne"] = true, ["Dataset:write"] = true }
-- f(...) or nil; f is a function that reads the bindings itself, so that touching a module whose
-- plugin cannot load (xg.object, xg.sim: loaded on first use) is caught too.
local function try(f, ...)
  local ok, v = pcall(f, ...)
  return ok and v or nil
end
OBJECTS = {}
local o = OBJECTS
o.Scene = try(function() return xg.scene.synthetic({ seed = 1, size_px = 96 }) end)
o.Image = o.Scene and try(o.Scene.rgb, o.Scene)
o.Gripper = try(function() return xg.gripper.load("wsg50") end)
o.Atlas = o.Gripper and try(o.Gripper.atlas, o.Gripper)
o.RuleAtlas = o.Atlas and try(function() return xg.label.rule(o.Atlas) end)
local families = try(function() return xg.object.families() end) or {}
local family = families[1]
o.Object = try(function() return xg.object.procedural(type(family) == "table" and family.name or family) end)
BINDINGS = {}
for _, section in ipairs(try(function() return xg.docs().sections end) or {}) do
  for _, entry in ipairs(section.functions or {}) do
    local name = entry.name
    local type_name, method = name:match("^([%w_]+):([%w_]+)$")
    -- Every part of the setup under pcall: a module whose plugin is not built is skipped.
    if skip[name] or method == "release" then
    elseif type_name and o[type_name] then
      local obj = o[type_name]
      BINDINGS[#BINDINGS + 1] = { name, function(...) return obj[method](obj, ...) end }
    elseif not type_name then
      local v = _G
      for part in name:gmatch("[^%.]+") do
        local ok, field = pcall(function() return type(v) == "table" and v[part] or nil end)
        v = ok and field or nil
      end
      if type(v) == "function" then BINDINGS[#BINDINGS + 1] = { name, v } end
    end
  end
end
OBJECT_LIST = {}
for _, v in pairs(o) do OBJECT_LIST[#OBJECT_LIST + 1] = v end
)lua";

constexpr const char* kCall = R"lua(
local data = FUZZ_INPUT .. ("\0"):rep(64)
local pos = 3
local function take(n) -- n bytes, zeros past the end of the input
  local s = data:sub(pos, pos + n - 1)
  pos = pos + n
  return #s < n and s .. ("\0"):rep(n - #s) or s
end
local function value()
  local kind = take(1):byte() % 13
  if kind == 0 then return nil end
  if kind == 1 then return (string.unpack("<i8", take(8))) end
  if kind == 2 then return (string.unpack("<d", take(8))) end
  if kind == 3 then return take(take(1):byte()) end
  if kind == 4 then return take(1):byte() % 2 == 0 end
  if kind == 5 then return {} end
  if kind == 6 then
    local t = {}
    for k = 1, take(1):byte() do t[k] = (string.unpack("<i2", take(2))) end
    return t
  end
  if kind == 7 then return { (string.unpack("<i4", take(4))), (string.unpack("<i4", take(4))) } end
  if kind == 8 then return function() return 0 end end
  if kind == 9 then return OBJECT_LIST[take(1):byte() % math.max(1, #OBJECT_LIST) + 1] end
  if kind == 10 then return math.maxinteger end
  if kind == 11 then return math.mininteger end
  return -1
end
if #BINDINGS == 0 then return 0 end
local pick = string.unpack("<I2", data) % #BINDINGS + 1
local args = { value(), value(), value(), value() }
pcall(BINDINGS[pick][2], table.unpack(args, 1, 4))
return 0
)lua";

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static xg::lua::State* state = [] {
    xg::lua::StateOptions o;
    o.timeout_s = 8;
    o.max_mem_mb = 512;
    o.sandbox_out = (xg::fuzz::scratch() / "sandbox").string();
    auto* s = new xg::lua::State(o);
    if (s->run_string(kSetUp, "=fuzz_lua_bindings setup") != 0) std::abort();
    return s;
  }();
  lua_State* L = state->L();
  lua_pushglobaltable(L);
  lua_pushlstring(L, reinterpret_cast<const char*>(data), size);
  lua_setfield(L, -2, "FUZZ_INPUT");  // from C: a raw set, strict globals do not apply
  lua_pop(L, 1);
  // 124 (the instruction budget) counts as an answer: a Lua loop over a huge table argument is
  // bounded by the timeout, not a crash.
  const int rc = state->run_string(kCall, "=fuzz_lua_bindings");
  if (rc != 0 && rc != xg::lua::kTimeoutExitCode) std::abort();
  return 0;
}
