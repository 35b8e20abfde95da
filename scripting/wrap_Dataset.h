#pragma once
// What other wrap files share of wrap_Dataset.cpp (types Dataset and RuleAtlas).
#include <lua.hpp>

namespace xg::lua {

inline constexpr const char* kRuleType = "RuleAtlas";

// rule:check_all(scene, u, v) and xg.viz.action_labels(rule, scene, u, v): the decision rule of
// the RuleAtlas at argument 1 for all 864 actions at the pixel (u, v) (arguments 3 and 4, or a
// {u, v} table at 3) of the scene at argument 2, which needs object masks and the atlas's
// resolution. Pushes feasible (864 booleans) and q (864 qualities, 0 when infeasible), indexed
// a + 1 for action a = angle_index * 12 + width_index; errors name `who`. Returns 2.
int push_rule_actions(lua_State* L, const char* who);

}  // namespace xg::lua
