// Lua type Tensor: a row-major float matrix, e.g. the 864 x 128 AWP embeddings (xg.model) or the
// t-SNE coordinates (xg.viz.tsne). Torch-free, so that xg.viz takes and returns Tensors without
// loading the model plugin.
#include <memory>
#include <vector>

#include "scripting/modules.h"
#include "scripting/runtime.h"
#include "scripting/wrap_Tensor.h"

namespace xg::lua {

namespace {

constexpr const char* kTensorType = "Tensor";

// A row-major float matrix.
struct Tensor {
  int rows = 0, cols = 0;
  std::vector<float> data;
};

Tensor& check_tensor(lua_State* L, int idx) {
  return check_type<Tensor>(L, idx, kTensorType);
}

int w_Tensor_size(lua_State* L) {
  const Tensor& t = check_tensor(L, 1);
  lua_pushinteger(L, t.rows);
  lua_pushinteger(L, t.cols);
  return 2;
}

int w_Tensor_get(lua_State* L) {
  const Tensor& t = check_tensor(L, 1);
  // Integers first (in full, before any cast), then the shape, as the old message named it.
  const lua_Integer r = check_integer_in(L, 2, "Tensor:get", "row", LUA_MININTEGER, LUA_MAXINTEGER);
  const lua_Integer c =
      opt_integer_in(L, 3, 0, "Tensor:get", "column", LUA_MININTEGER, LUA_MAXINTEGER);
  if (r < 0 || c < 0 || r >= t.rows || c >= t.cols)
    return raise_error(L, "Tensor:get: (%I, %I) is outside %d x %d", r, c, t.rows, t.cols);
  lua_pushnumber(L, t.data[size_t(r) * t.cols + size_t(c)]);
  return 1;
}

int w_Tensor_row(lua_State* L) {
  const Tensor& t = check_tensor(L, 1);
  const int r = check_int_arg(L, 2, "Tensor:row", "row", 0, t.rows - 1);
  lua_createtable(L, t.cols, 0);
  for (int c = 0; c < t.cols; ++c) {
    lua_pushnumber(L, t.data[size_t(r) * t.cols + size_t(c)]);
    lua_rawseti(L, -2, c + 1);
  }
  return 1;
}

int w_Tensor_dot(lua_State* L) {
  const Tensor& t = check_tensor(L, 1);
  const int a = check_int_arg(L, 2, "Tensor:dot", "row a", 0, t.rows - 1);
  const int b = check_int_arg(L, 3, "Tensor:dot", "row b", 0, t.rows - 1);
  double s = 0;
  for (int c = 0; c < t.cols; ++c)
    s += double(t.data[size_t(a) * t.cols + size_t(c)]) * t.data[size_t(b) * t.cols + size_t(c)];
  lua_pushnumber(L, s);
  return 1;
}

const Function tensor_methods[] = {
    {"size", w_Tensor_size, "t:size() -> rows, cols\nThe matrix's shape."},
    {"get", w_Tensor_get,
     "t:get(row [, col = 0]) -> number\nOne element, 0-based; error outside the matrix."},
    {"row", w_Tensor_row, "t:row(r) -> {numbers}\nRow r (0-based) as a list of cols numbers."},
    {"dot", w_Tensor_dot, "t:dot(r1, r2) -> number\nThe dot product of rows r1 and r2 (0-based)."},
    {nullptr, nullptr, nullptr}};

}  // namespace

// ---- Tensor access for other bindings (scripting/wrap_Tensor.h) ----

const float* test_tensor(lua_State* L, int idx, int* rows, int* cols) {
  const Tensor* t = test_type<const Tensor>(L, idx, kTensorType);
  if (!t) return nullptr;
  *rows = t->rows;
  *cols = t->cols;
  return t->data.data();
}

void push_tensor(lua_State* L, int rows, int cols, std::vector<float> data) {
  auto t = std::make_shared<Tensor>();
  t->rows = rows;
  t->cols = cols;
  t->data = std::move(data);
  push_type(L, kTensorType, t);
}

void open_tensor(lua_State* L) {
  register_type(L, kTensorType, tensor_methods,
                "A row-major float matrix, e.g. the 864 x 128 AWP embeddings.");
}

}  // namespace xg::lua
