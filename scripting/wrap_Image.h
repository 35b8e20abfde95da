#pragma once
// Lua type Image: shared by every binding that returns a picture.
#include <lua.hpp>
#include <opencv2/core.hpp>

namespace xg::lua {

inline constexpr const char* kImageType = "Image";
void push_image(lua_State* L, cv::Mat image);

}  // namespace xg::lua
