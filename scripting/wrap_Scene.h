#pragma once
#include <lua.hpp>

#include <memory>

#include "core/objects/object.h"
#include "core/scene/scene.h"
#include "core/scene/synthetic.h"

namespace xg::lua {

inline constexpr const char* kSceneType = "Scene";
void push_scene(lua_State* L, std::shared_ptr<Scene> scene);
Scene& check_scene(lua_State* L, int idx);
// The Object at idx, or null (wrap_Object.cpp).
const Object* test_object(lua_State* L, int idx);
// The options table of xg.scene.synthetic at idx (split, seed, sizes, objects, ...); raises
// naming `who` on a bad entry.
SyntheticSceneOptions synthetic_options(lua_State* L, int idx, const char* who);
// A grasp pose as {position_m = {x, y, z}, approach = {...}, closing = {...}}.
void push_pose(lua_State* L, const GraspPose& pose);

}  // namespace xg::lua
