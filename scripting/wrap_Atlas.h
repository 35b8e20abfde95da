#pragma once
#include <lua.hpp>

#include <memory>

#include "core/gripper/atlas.h"

namespace xg::lua {

inline constexpr const char* kAtlasType = "Atlas";
void push_atlas(lua_State* L, std::shared_ptr<Atlas> atlas);
// atlas:sheet(opts) (also xg.viz.atlas_sheet(atlas, opts)): the contact sheet as an Image.
int w_atlas_sheet(lua_State* L);
// The atlas for argument idx: an Atlas as it is, or a Gripper's atlas at m_per_px (from the
// cache). Keeps a cached atlas alive in `holder`; raises a Lua error naming `who` otherwise.
const Atlas& atlas_or_gripper_arg(lua_State* L, int idx, double m_per_px,
                                  std::shared_ptr<Atlas>& holder, const char* who);

}  // namespace xg::lua
