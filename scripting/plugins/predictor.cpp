// libxgrasp_lua_predictor.so: xg.predictor without LibTorch (the search and truth predictors, the
// scene network through OpenCV's DNN module), loaded on first use (scripting/modules.cpp). What
// needs LibTorch is made or added by the model plugin.
#include "scripting/modules.h"

extern "C" __attribute__((visibility("default"))) void xgrasp_lua_open(lua_State* L) {
  xg::lua::open_predictor(L);
}
