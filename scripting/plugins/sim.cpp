// libxgrasp_lua_sim.so: xg.sim (MuJoCo), loaded on first use (scripting/modules.cpp).
#include "scripting/modules.h"

extern "C" __attribute__((visibility("default"))) void xgrasp_lua_open(lua_State* L) {
  xg::lua::open_sim(L);
}
