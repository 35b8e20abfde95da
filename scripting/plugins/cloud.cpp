// libxgrasp_lua_cloud.so: xg.cloud and xg.scene's real-input constructors (PCL), loaded on first
// use (scripting/modules.cpp).
#include "scripting/modules.h"

extern "C" __attribute__((visibility("default"))) void xgrasp_lua_open(lua_State* L) {
  xg::lua::open_cloud(L);
}
