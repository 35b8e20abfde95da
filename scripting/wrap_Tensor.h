#pragma once
// Lua type Tensor (defined in wrap_Model.cpp): a row-major float matrix, e.g. the 864 x 128 AWP
// embeddings. For bindings in other files that read or return one.
#include <lua.hpp>

#include <vector>

namespace xg::lua {

// The Tensor at idx: its data (rows * cols floats, row-major) and size, or null when the value
// is not a live Tensor.
const float* test_tensor(lua_State* L, int idx, int* rows, int* cols);
// Pushes a new rows x cols Tensor holding `data` (rows * cols values, row-major).
void push_tensor(lua_State* L, int rows, int cols, std::vector<float> data);

}  // namespace xg::lua
