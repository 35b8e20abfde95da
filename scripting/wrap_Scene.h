#pragma once
#include <lua.hpp>

#include <memory>

#include "core/scene/scene.h"

namespace xg::lua {

inline constexpr const char* kSceneType = "Scene";
void push_scene(lua_State* L, std::shared_ptr<Scene> scene);
Scene& check_scene(lua_State* L, int idx);

}  // namespace xg::lua
