// xg.viz.tsne, xg.viz.scatter and xg.viz.action_labels: t-SNE of AWP embeddings and its 2D / 3D
// scatter images, with the decision rule's labels to colour them. Added to xg.viz by
// add_viz_tsne (called from open_viz).
//
// Options are read inside catch_except and bad ones thrown as xg::Error, so that no Lua error
// jumps over a live C++ object.
#include <cmath>
#include <string>
#include <vector>

#include "core/common/error.h"
#include "scripting/modules.h"
#include "scripting/runtime.h"
#include "scripting/wrap_Dataset.h"
#include "scripting/wrap_Image.h"
#include "scripting/wrap_Tensor.h"
#include "viz/scatter.h"
#include "viz/tsne.h"

namespace xg::lua {

namespace {

// ---- option readers that throw (fn names the binding in messages) ----

// Field `key` of the option table at idx pushed (nil when the table is absent); returns its type.
int push_option(lua_State* L, int idx, const char* key) {
  if (lua_isnoneornil(L, idx)) {
    lua_pushnil(L);
    return LUA_TNIL;
  }
  return lua_getfield(L, idx, key);
}

double number_option(lua_State* L, int idx, const char* key, double fallback, const char* fn) {
  const int t = push_option(L, idx, key);
  double v = fallback;
  if (t != LUA_TNIL) {
    if (!lua_isnumber(L, -1)) {
      lua_pop(L, 1);
      fail(fn, ": option '", key, "' must be a number, got ", lua_typename(L, t));
    }
    v = lua_tonumber(L, -1);
    if (!std::isfinite(v)) {
      lua_pop(L, 1);
      fail(fn, ": option '", key, "' must be a finite number, got ", v);
    }
  }
  lua_pop(L, 1);
  return v;
}

// Range-checked before the cast, as runtime.h's opt_field_int (these throw xg::Error instead:
// they run inside the binding's try block, beside the progress callback).
int int_option(lua_State* L, int idx, const char* key, int fallback, const char* fn) {
  const double v = number_option(L, idx, key, fallback, fn);
  if (!(std::abs(v) < 2e9) || v != std::floor(v))
    fail(fn, ": option '", key, "' must be an integer, got ", v);
  return int(v);
}

std::string string_option(lua_State* L, int idx, const char* key, const std::string& fallback,
                          const char* fn) {
  const int t = push_option(L, idx, key);
  std::string v = fallback;
  if (t != LUA_TNIL) {
    if (t != LUA_TSTRING && t != LUA_TNUMBER) {
      lua_pop(L, 1);
      fail(fn, ": option '", key, "' must be a string, got ", lua_typename(L, t));
    }
    v = lua_tostring(L, -1);
  }
  lua_pop(L, 1);
  return v;
}

// Length of the list in option `key` (pushed on the stack, to be popped by the caller), or -1
// when absent.
lua_Integer list_option(lua_State* L, int idx, const char* key, const char* fn) {
  const int t = push_option(L, idx, key);
  if (t == LUA_TNIL) return -1;
  if (t != LUA_TTABLE) {
    lua_pop(L, 1);
    fail(fn, ": option '", key, "' must be a list, got ", lua_typename(L, t));
  }
  return lua_Integer(lua_rawlen(L, -1));
}

// ---- xg.viz.tsne ----

// The Tensor, or list of Tensors, at idx stacked row-wise (all with the same column count).
viz::TsnePoints points_arg(lua_State* L, int idx, const char* fn) {
  int rows = 0, cols = 0;
  if (const float* d = test_tensor(L, idx, &rows, &cols)) {
    viz::TsnePoints x(rows, cols);
    std::copy(d, d + size_t(rows) * size_t(cols), x.data());
    return x;
  }
  if (!lua_istable(L, idx))
    fail(fn, ": argument 1 must be a Tensor or a list of Tensors, got ", luaL_typename(L, idx));
  const lua_Integer n = lua_Integer(lua_rawlen(L, idx));
  size_t total = 0;
  int width = -1;
  for (lua_Integer k = 1; k <= n; ++k) {  // sizes first
    lua_rawgeti(L, idx, k);
    int r = 0, c = 0;
    const bool ok = test_tensor(L, -1, &r, &c) != nullptr;
    const std::string type = luaL_typename(L, -1);
    lua_pop(L, 1);
    if (!ok) fail(fn, ": element ", k, " of the list is a ", type, ", not a Tensor");
    if (width >= 0 && c != width)
      fail(fn, ": Tensor ", k, " has ", c, " columns, the first has ", width);
    width = c;
    total += size_t(r);
  }
  viz::TsnePoints x(Eigen::Index(total), std::max(width, 0));
  size_t row = 0;
  for (lua_Integer k = 1; k <= n; ++k) {
    lua_rawgeti(L, idx, k);
    int r = 0, c = 0;
    const float* d = test_tensor(L, -1, &r, &c);
    std::copy(d, d + size_t(r) * size_t(c), x.data() + row * size_t(c));
    row += size_t(r);
    lua_pop(L, 1);
  }
  return x;
}

int w_viz_tsne(lua_State* L) {
  const char* fn = "xg.viz.tsne";
  if (!lua_isnoneornil(L, 2)) check_table_arg(L, 2);
  int progress_ref = LUA_NOREF;
  if (lua_istable(L, 2)) {
    lua_getfield(L, 2, "progress");
    if (lua_isfunction(L, -1)) {
      progress_ref = luaL_ref(L, LUA_REGISTRYINDEX);
    } else {
      const bool absent = lua_isnil(L, -1);
      lua_pop(L, 1);
      if (!absent) return raise_error(L, "%s: option 'progress' must be a function", fn);
    }
  }
  viz::TsneResult r;
  std::string error;
  try {
    viz::TsnePoints x = points_arg(L, 1, fn);
    viz::TsneOptions o;
    o.dims = int_option(L, 2, "dims", o.dims, fn);
    o.perplexity = number_option(L, 2, "perplexity", o.perplexity, fn);
    o.theta = number_option(L, 2, "theta", o.theta, fn);
    o.iterations = int_option(L, 2, "iterations", o.iterations, fn);
    o.learning_rate = number_option(L, 2, "learning_rate", o.learning_rate, fn);
    o.exaggeration = number_option(L, 2, "exaggeration", o.exaggeration, fn);
    o.exaggeration_iterations =
        int_option(L, 2, "exaggeration_iterations", o.exaggeration_iterations, fn);
    const double seed = number_option(L, 2, "seed", double(o.seed), fn);
    if (!(seed >= 0 && seed <= 0x1p53) || seed != std::floor(seed))
      fail(fn, ": option 'seed' must be an integer in [0, 2^53], got ", seed);
    o.seed = uint64_t(seed);
    o.threads = int_option(L, 2, "threads", o.threads, fn);
    if (progress_ref != LUA_NOREF)
      o.progress = [&](int done, int total) {
        lua_rawgeti(L, LUA_REGISTRYINDEX, progress_ref);
        lua_pushinteger(L, done);
        lua_pushinteger(L, total);
        if (lua_pcall(L, 2, 0, 0) != LUA_OK) {
          std::string msg = lua_isstring(L, -1) ? lua_tostring(L, -1) : "error in progress";
          lua_pop(L, 1);
          fail(fn, ": ", msg);
        }
      };
    r = viz::tsne(x, o);
  } catch (const std::exception& e) {
    error = e.what();
  }
  luaL_unref(L, LUA_REGISTRYINDEX, progress_ref);
  if (!error.empty()) return raise_error(L, "%s", error.c_str());
  std::vector<float> data(size_t(r.coords.size()));
  for (Eigen::Index i = 0; i < r.coords.rows(); ++i)
    for (Eigen::Index d = 0; d < r.coords.cols(); ++d)
      data[size_t(i * r.coords.cols() + d)] = float(r.coords(i, d));
  push_tensor(L, int(r.coords.rows()), int(r.coords.cols()), std::move(data));
  lua_newtable(L);
  set_number(L, "kl", r.kl);
  set_number(L, "seconds_affinities", r.seconds_affinities);
  set_number(L, "seconds_optimise", r.seconds_optimise);
  return 2;
}

// ---- xg.viz.scatter ----

int w_viz_scatter(lua_State* L) {
  const char* fn = "xg.viz.scatter";
  int rows = 0, cols = 0;
  const float* data = test_tensor(L, 1, &rows, &cols);
  if (!data)
    return raise_error(L, "%s: argument 1 must be a Tensor (N x 2 or N x 3), got %s", fn,
                       luaL_typename(L, 1));
  if (!lua_isnoneornil(L, 2)) check_table_arg(L, 2);
  cv::Mat img;
  catch_except(L, [&] {
    Eigen::MatrixXd coords(rows, cols);
    for (int i = 0; i < rows; ++i)
      for (int d = 0; d < cols; ++d) coords(i, d) = data[size_t(i) * cols + d];
    const int dims = int_option(L, 2, "dims", cols, fn);
    if (dims != cols) fail(fn, ": dims = ", dims, " but the coordinates have ", cols, " columns");
    viz::ScatterOptions o;
    o.title = string_option(L, 2, "title", "", fn);
    o.x_label = string_option(L, 2, "x_label", o.x_label, fn);
    o.y_label = string_option(L, 2, "y_label", o.y_label, fn);
    o.z_label = string_option(L, 2, "z_label", o.z_label, fn);
    o.width = int_option(L, 2, "width", o.width, fn);
    o.height = int_option(L, 2, "height", o.height, fn);
    o.point_px = int_option(L, 2, "point_px", o.point_px, fn);
    o.azimuth_deg = number_option(L, 2, "azimuth", o.azimuth_deg, fn);
    o.elevation_deg = number_option(L, 2, "elevation", o.elevation_deg, fn);
    o.value_label = string_option(L, 2, "value_label", o.value_label, fn);
    o.value_min = number_option(L, 2, "value_min", o.value_min, fn);
    o.value_max = number_option(L, 2, "value_max", o.value_max, fn);
    if (lua_Integer n = list_option(L, 2, "classes", fn); n >= 0) {
      for (lua_Integer k = 1; k <= n; ++k) {
        const int t = lua_rawgeti(L, -1, k);
        if (t == LUA_TBOOLEAN) {
          o.classes.push_back(lua_toboolean(L, -1) ? 1 : 0);
        } else if (lua_isinteger(L, -1) && lua_tointeger(L, -1) >= INT32_MIN &&
                   lua_tointeger(L, -1) <= INT32_MAX) {
          o.classes.push_back(int(lua_tointeger(L, -1)));
        } else {
          lua_pop(L, 2);
          fail(fn, ": classes[", k, "] must be an integer class id or a boolean, got ",
               lua_typename(L, t));
        }
        lua_pop(L, 1);
      }
      lua_pop(L, 1);
    }
    if (lua_Integer n = list_option(L, 2, "class_names", fn); n >= 0) {
      for (lua_Integer k = 1; k <= n; ++k) {
        lua_rawgeti(L, -1, k);
        const char* s = lua_tostring(L, -1);
        const std::string name = s ? s : "";
        lua_pop(L, 1);
        if (!s) {
          lua_pop(L, 1);
          fail(fn, ": class_names[", k, "] must be a string");
        }
        o.class_names.push_back(name);
      }
      lua_pop(L, 1);
    }
    if (lua_Integer n = list_option(L, 2, "colours", fn); n >= 0) {
      for (lua_Integer k = 1; k <= n; ++k) {
        lua_rawgeti(L, -1, k);
        double rgb[3] = {-1, -1, -1};
        if (lua_istable(L, -1))
          for (int c = 0; c < 3; ++c) {
            lua_rawgeti(L, -1, c + 1);
            if (lua_isnumber(L, -1)) rgb[c] = lua_tonumber(L, -1);
            lua_pop(L, 1);
          }
        lua_pop(L, 1);
        for (double c : rgb)
          if (!(c >= 0 && c <= 255)) {
            lua_pop(L, 1);
            fail(fn, ": colours[", k, "] must be {r, g, b} with values 0 to 255");
          }
        o.class_colours.emplace_back(rgb[2], rgb[1], rgb[0]);
      }
      lua_pop(L, 1);
    }
    if (lua_Integer n = list_option(L, 2, "values", fn); n >= 0) {
      for (lua_Integer k = 1; k <= n; ++k) {
        lua_rawgeti(L, -1, k);
        o.values.push_back(lua_isnumber(L, -1) ? lua_tonumber(L, -1) : std::nan(""));
        lua_pop(L, 1);
      }
      lua_pop(L, 1);
    }
    img = viz::scatter(coords, o);
    return 0;
  });
  push_image(L, std::move(img));
  return 1;
}

// ---- xg.viz.action_labels ----

int w_viz_action_labels(lua_State* L) {
  return push_rule_actions(L, "xg.viz.action_labels");
}

const Function functions[] = {
    {"tsne", w_viz_tsne,
     "xg.viz.tsne(points{, {dims = 2, perplexity = 30, theta = 0.5, iterations = 1000, "
     "learning_rate = 0, exaggeration = 12, exaggeration_iterations = 250, seed = 1, threads = 0, "
     "progress = function(done, total) end}}) -> Tensor, info\n"
     "Barnes-Hut t-SNE of the rows of `points` (a Tensor N x D, or a list of Tensors with the "
     "same columns, stacked: e.g. several model:embeddings results) into `dims` = 2 or 3 "
     "dimensions. Returns the coordinates (Tensor N x dims, centred, no unit) and info = {kl, "
     "seconds_affinities, seconds_optimise}. learning_rate 0 = max(N / exaggeration / 4, 50); "
     "theta 0 = exact gradient. Deterministic for a seed (any thread count). Errors: no rows, a "
     "NaN or infinite value (row and column named), N <= 3 * perplexity + 1 (too few points "
     "for the perplexity)."},
    {"scatter", w_viz_scatter,
     "xg.viz.scatter(coords{, {classes = {...} | values = {...}, class_names = {...}, colours = "
     "{{r, g, b}, ...}, value_label = \"value\", value_min, value_max, title = \"\", x_label, "
     "y_label, z_label, width = 640, height = 480, point_px = 3, azimuth = -60, elevation = 30, "
     "dims}}) -> Image\n"
     "Scatter image (BGR) of a Tensor N x 2 (OpenCV) or N x 3 (OSMesa: shaded cubes, back panes, "
     "labelled axes, seen from azimuth / elevation in degrees). classes: one 0-based integer "
     "id (or boolean: false = 0, true = 1) per point, with a legend (class_names, colours per id; "
     "higher ids drawn on top); values: one number per point on the viridis map with a colour "
     "bar. Errors: image below 240 x 180, no points, NaN, lists whose length is not N, a class "
     "without colour or name, both classes and values."},
    {"action_labels", w_viz_action_labels,
     "xg.viz.action_labels(rule, scene, u, v) or (rule, scene, {u, v}) -> feasible, q\n"
     "The decision rule (a RuleAtlas from xg.label.rule) for all 864 actions at one grasp point "
     "of a scene with object masks, as the dataset labels them: feasible[a + 1] (boolean) and "
     "q[a + 1] (quality, 0 when infeasible) for action a = angle_index * 12 + width_index, the "
     "row order of model:embeddings."},
    {nullptr, nullptr, nullptr}};

}  // namespace

void add_viz_tsne(lua_State* L) {
  extend_module(L, "viz", functions);
}

}  // namespace xg::lua
