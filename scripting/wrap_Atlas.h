#pragma once
#include <lua.hpp>

#include <memory>

#include "core/gripper/atlas.h"

namespace xg::lua {

inline constexpr const char* kAtlasType = "Atlas";
void push_atlas(lua_State* L, std::shared_ptr<Atlas> atlas);
// atlas:sheet(opts) (also xg.viz.atlas_sheet(atlas, opts)): the contact sheet as an Image.
int w_atlas_sheet(lua_State* L);

}  // namespace xg::lua
