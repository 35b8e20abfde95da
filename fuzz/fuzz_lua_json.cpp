// The Lua JSON codec (scripting/wrap_json.cpp, xg.json.decode / encode): text to Lua values and
// back. Whatever decode accepts, encode must turn back into JSON that decode accepts again; a
// Lua error from decode or encode is the expected answer to bad input (pcall), a crash is not.
#include <cstdlib>

#include "fuzz/fuzz_util.h"
#include "scripting/state.h"

namespace {

constexpr const char* kRoundTrip = R"lua(
local ok, value = pcall(xg.json.decode, FUZZ_INPUT)
if not ok then return 0 end
local ok2, text = pcall(xg.json.encode, value)
if not ok2 then return 0 end
local ok3, err = pcall(xg.json.decode, text)
assert(ok3, "xg.json.decode refused what xg.json.encode wrote: " .. tostring(err))
return 0
)lua";

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static xg::lua::State* state = [] {
    xg::lua::StateOptions o;
    o.timeout_s = 8;
    o.max_mem_mb = 512;
    return new xg::lua::State(o);
  }();
  lua_State* L = state->L();
  lua_pushglobaltable(L);
  lua_pushlstring(L, reinterpret_cast<const char*>(data), size);
  lua_setfield(L, -2, "FUZZ_INPUT");  // from C: a raw set, strict globals do not apply
  lua_pop(L, 1);
  if (state->run_string(kRoundTrip, "=fuzz_lua_json") != 0) std::abort();
  return 0;
}
