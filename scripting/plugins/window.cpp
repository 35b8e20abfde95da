// libxgrasp_lua_window.so: xg.window (OpenCV's windows), loaded on first use
// (scripting/modules.cpp).
#include "scripting/modules.h"

extern "C" __attribute__((visibility("default"))) void xgrasp_lua_open(lua_State* L) {
  xg::lua::open_window(L);
}
