// libxgrasp_lua_model.so: xg.model, xg.grconvnet and what xg.predictor needs LibTorch for
// (LibTorch), loaded on first use (scripting/modules.cpp).
#include "scripting/modules.h"

extern "C" __attribute__((visibility("default"))) void xgrasp_lua_open(lua_State* L) {
  xg::lua::open_model(L);
  xg::lua::open_grconvnet(L);
  xg::lua::open_predictor_torch(L);
}
