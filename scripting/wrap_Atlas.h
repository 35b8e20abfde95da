#pragma once
#include <lua.hpp>

#include <memory>

#include "core/gripper/atlas.h"

namespace xg::lua {

inline constexpr const char* kAtlasType = "Atlas";
void push_atlas(lua_State* L, std::shared_ptr<Atlas> atlas);

}  // namespace xg::lua
