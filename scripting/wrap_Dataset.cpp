// Lua type Dataset (a dataset being generated: parameters, grippers, compiled rule atlases) and
// module xg.dataset; type RuleAtlas and module xg.label for the decision rule itself.
#include <unistd.h>

#include <array>
#include <cmath>
#include <memory>
#include <optional>
#include <tuple>
#include <vector>

#include "core/common/error.h"
#include "core/common/launch_env.h"
#include "core/common/search_paths.h"
#include "core/dataset/dataset.h"
#include "core/dataset/label_file.h"
#include "core/dataset/shard_runs.h"
#include "core/label/labeler.h"
#include "loader/gripper_loader.h"
#include "scripting/modules.h"
#include "scripting/runtime.h"
#include "scripting/wrap_Atlas.h"
#include "scripting/wrap_Dataset.h"
#include "scripting/wrap_Scene.h"

namespace xg::lua {

namespace {

constexpr const char* kDatasetType = "Dataset";

struct DatasetJob {
  std::string dir;
  DatasetParams params;
  std::vector<std::shared_ptr<Atlas>> atlases;
  std::vector<std::unique_ptr<RuleAtlas>> rules;
  std::optional<ShardRun> shard_run;  // this launch's record (a sharded run only)
  std::vector<const RuleAtlas*> rule_ptrs() const {
    std::vector<const RuleAtlas*> out;
    for (const auto& r : rules) out.push_back(r.get());
    return out;
  }
};

DatasetJob& check_job(lua_State* L, int idx) {
  return check_type<DatasetJob>(L, idx, kDatasetType);
}

// Reads a list of strings from field `key` of the table at idx.
std::vector<std::string> string_list(lua_State* L, int idx, const char* key) {
  std::vector<std::string> out;
  lua_getfield(L, idx, key);
  if (!lua_istable(L, -1)) raise_error(L, "xg.dataset.create: '%s' must be a list of names", key);
  for (lua_Integer k = 1; k <= lua_Integer(lua_rawlen(L, -1)); ++k) {
    lua_rawgeti(L, -1, k);
    if (!lua_isstring(L, -1))
      raise_error(L, "xg.dataset.create: %s[%d] must be a string", key, int(k));
    out.push_back(lua_tostring(L, -1));
    lua_pop(L, 1);
  }
  lua_pop(L, 1);
  return out;
}

int w_dataset_create(lua_State* L) {
  check_table_arg(L, 1);
  std::string dir = opt_field_string(L, 1, "out", "");
  if (dir.empty())
    return raise_error(L, "xg.dataset.create: 'out' (the dataset folder) is required");
  lua_pushstring(L, dir.c_str());
  std::string checked = check_path_arg(L, -1, true);
  lua_pop(L, 1);
  auto names = string_list(L, 1, "grippers");
  auto job = std::make_shared<DatasetJob>();
  job->dir = dir;
  DatasetParams& p = job->params;
  std::string split = opt_field_string(L, 1, "split", "train");
  p.seed = opt_field_seed(L, 1, "seed");
  p.scenes = opt_field_int(L, 1, "scenes", 0);
  p.sampling.stride_px = opt_field_int(L, 1, "stride_px", p.sampling.stride_px);
  p.sampling.margin_px = opt_field_int(L, 1, "margin_px", p.sampling.margin_px);
  p.max_objects = opt_field_int(L, 1, "max_objects", p.max_objects);
  p.multi_fraction = opt_field_number(L, 1, "multi_fraction", p.multi_fraction);
  p.camera = opt_field_bool(L, 1, "camera", true);
  p.realism = opt_field_bool(L, 1, "realism", false);
  std::string cache = opt_field_string(L, 1, "cache_dir", cache_dir() + "/atlas");
  std::string home = home_dir(L);
  catch_except(L, [&] {
    p.split = parse_split(split);
    if (names.empty()) fail("xg.dataset.create: no grippers given");
    for (const auto& name : names) {
      GripperPtr g = load_gripper(name, home);
      AtlasOptions o;
      o.m_per_px = p.m_per_px;
      auto atlas = std::make_shared<Atlas>(Atlas::cached(*g, o, cache));
      p.grippers.push_back({g->name(), g->content_hash(), g->finger_count(), g->w_min_m() * 1000,
                            g->w_max_m() * 1000});
      job->rules.push_back(std::make_unique<RuleAtlas>(*atlas));
      job->atlases.push_back(std::move(atlas));
    }
    open_dataset(dir, p);
    return 0;
  });
  push_type(L, kDatasetType, std::move(job));
  return 1;
}

int w_Dataset_scenes(lua_State* L) {
  lua_pushinteger(L, check_job(L, 1).params.scenes);
  return 1;
}
int w_Dataset_complete(lua_State* L) {
  DatasetJob& j = check_job(L, 1);
  lua_pushboolean(L, scene_complete(j.dir, check_int_arg(L, 2, "ds:complete", "scene", 0)));
  return 1;
}
int w_Dataset_write(lua_State* L) {
  DatasetJob& j = check_job(L, 1);
  const int k = check_int_arg(L, 2, "ds:write", "scene", 0);
  const int threads = opt_int_arg(L, 3, 0, "ds:write", "threads", 0, 1024);
  return catch_except(L, [&] {
    write_dataset_scene(j.dir, j.params, k, j.rule_ptrs(), threads);
    return 0;
  });
}

// ds:begin_shard{shard = K, count = N, engine =, source =, launch =, owned =}
int w_Dataset_begin_shard(lua_State* L) {
  DatasetJob& j = check_job(L, 1);
  check_table_arg(L, 2);
  ShardRun r;
  r.shard = opt_field_int(L, 2, "shard", 1);
  r.count = opt_field_int(L, 2, "count", 1);
  r.engine = opt_field_string(L, 2, "engine", "--shard");
  r.source = opt_field_string(L, 2, "source", "");
  r.launch = opt_field_string(L, 2, "launch", "pid " + std::to_string(getpid()));
  r.owned = opt_field_int(L, 2, "owned", 0);
  if (r.count < 1 || r.shard < 1 || r.shard > r.count)
    return raise_error(L, "ds:begin_shard: shard %d of %d is not a shard", r.shard, r.count);
  r.host = host_name();
  r.pid = getpid();
  r.started_ms = r.updated_ms = unix_ms();
  return catch_except(L, [&] {
    write_shard_run(j.dir, r);
    j.shard_run = r;
    return 0;
  });
}

// ds:shard_progress(made [, finished])
int w_Dataset_shard_progress(lua_State* L) {
  DatasetJob& j = check_job(L, 1);
  const int made = check_int_arg(L, 2, "ds:shard_progress", "made", 0);
  const bool finished = lua_toboolean(L, 3);
  if (!j.shard_run) return raise_error(L, "ds:shard_progress: no ds:begin_shard before it");
  return catch_except(L, [&] {
    j.shard_run->made = made;
    j.shard_run->finished = finished;
    j.shard_run->updated_ms = std::max(unix_ms(), j.shard_run->started_ms);
    write_shard_run(j.dir, *j.shard_run);
    return 0;
  });
}

// xg.dataset.shard_from_env() -> nil | {shard, count, engine, source, launch}
int w_dataset_shard_from_env(lua_State* L) {
  std::optional<LaunchShard> s;
  catch_except(L, [&] {
    s = shard_from_environment();
    return 0;
  });
  if (!s) {
    lua_pushnil(L);
    return 1;
  }
  lua_newtable(L);
  set_int(L, "shard", s->index + 1);
  set_int(L, "count", s->count);
  lua_pushstring(L, s->engine.c_str());
  lua_setfield(L, -2, "engine");
  lua_pushstring(L, s->source.c_str());
  lua_setfield(L, -2, "source");
  lua_pushstring(L, s->launch.c_str());
  lua_setfield(L, -2, "launch");
  return 1;
}

int w_dataset_shard(lua_State* L) {
  std::string text = check_string_arg(L, 1);
  Shard s;
  catch_except(L, [&] {
    s = Shard::parse(text);
    return 0;
  });
  lua_pushinteger(L, s.index);
  lua_pushinteger(L, s.count);
  return 2;
}

int w_dataset_inspect(lua_State* L) {
  std::string dir = check_path_arg(L, 1, false);
  const int max_scenes = opt_int_arg(L, 2, -1, "xg.dataset.inspect", "max_scenes", -1);
  DatasetReport r;
  DatasetParams p;
  std::vector<ShardRun> runs;
  std::vector<ShardProblem> shard_problems;
  catch_except(L, [&] {
    p = read_dataset_params(dir);
    r = inspect_dataset(dir, max_scenes);
    runs = read_shard_runs(dir);
    std::vector<bool> complete(size_t(p.scenes));
    for (int s = 0; s < p.scenes; ++s) complete[size_t(s)] = scene_complete(dir, s);
    shard_problems = check_shard_runs(runs, complete);
    return 0;
  });
  lua_newtable(L);
  set_int(L, "scenes", p.scenes);
  set_int(L, "complete", r.scenes_complete);
  set_int(L, "missing", r.scenes_missing);
  set_int(L, "simple_objects", r.simple_objects);
  set_int(L, "complex_objects", r.complex_objects);
  lua_pushstring(L, split_name(p.split).c_str());
  lua_setfield(L, -2, "split");
  lua_newtable(L);
  for (size_t k = 0; k < r.problems.size(); ++k) {
    lua_pushstring(L, r.problems[k].c_str());
    lua_rawseti(L, -2, lua_Integer(k + 1));
  }
  lua_setfield(L, -2, "problems");
  lua_newtable(L);
  for (const auto& [family, n] : r.objects_per_family) set_int(L, family.c_str(), n);
  lua_setfield(L, -2, "families");
  lua_newtable(L);
  for (const auto& [name, g] : r.per_gripper) {
    lua_newtable(L);
    set_int(L, "points", g.points);
    set_int(L, "points_feasible", g.points_feasible);
    set_int(L, "actions", g.actions);
    set_int(L, "actions_feasible", g.actions_feasible);
    lua_newtable(L);
    for (size_t b = 0; b < g.q_histogram.size(); ++b) {
      lua_pushinteger(L, g.q_histogram[b]);
      lua_rawseti(L, -2, lua_Integer(b + 1));
    }
    lua_setfield(L, -2, "q_histogram");
    lua_setfield(L, -2, name.c_str());
  }
  lua_setfield(L, -2, "grippers");
  set_int(L, "shard_runs", int64_t(runs.size()));
  lua_newtable(L);
  for (size_t k = 0; k < shard_problems.size(); ++k) {
    const ShardProblem& sp = shard_problems[k];
    lua_newtable(L);
    lua_pushstring(L, sp.kind.c_str());
    lua_setfield(L, -2, "kind");
    set_int(L, "shard", sp.shard);
    set_int(L, "count", sp.count);
    set_int(L, "first", sp.first);
    set_int(L, "last", sp.last);
    set_int(L, "scenes", sp.scenes);
    lua_pushstring(L, sp.detail.c_str());
    lua_setfield(L, -2, "detail");
    lua_rawseti(L, -2, lua_Integer(k + 1));
  }
  lua_setfield(L, -2, "shards");
  return 1;
}

int w_dataset_labels(lua_State* L) {
  std::string path = check_path_arg(L, 1, false);
  LabelFile l;
  catch_except(L, [&] {
    l = read_labels(path);
    return 0;
  });
  lua_newtable(L);
  lua_pushstring(L, l.gripper.c_str());
  lua_setfield(L, -2, "gripper");
  lua_createtable(L, int(l.points.size()), 0);
  for (size_t k = 0; k < l.points.size(); ++k) {
    lua_createtable(L, 4, 0);
    lua_pushinteger(L, l.points[k].u);
    lua_rawseti(L, -2, 1);
    lua_pushinteger(L, l.points[k].v);
    lua_rawseti(L, -2, 2);
    lua_pushinteger(L, l.points[k].target);
    lua_rawseti(L, -2, 3);
    lua_pushinteger(L, l.feasible[k].count());
    lua_rawseti(L, -2, 4);
    lua_rawseti(L, -2, lua_Integer(k + 1));
  }
  lua_setfield(L, -2, "points");
  return 1;
}

// ---- xg.label ----

RuleAtlas& check_rule(lua_State* L, int idx) {
  return check_type<RuleAtlas>(L, idx, kRuleType);
}

int w_label_rule(lua_State* L) {
  const Atlas& a = check_type<const Atlas>(L, 1, kAtlasType);
  std::shared_ptr<RuleAtlas> r;
  catch_except(L, [&] {
    r = std::make_shared<RuleAtlas>(a);
    return 0;
  });
  push_type(L, kRuleType, std::move(r));
  return 1;
}

int w_RuleAtlas_label(lua_State* L) {
  RuleAtlas& r = check_rule(L, 1);
  Scene& s = check_scene(L, 2);
  PointSampling o;
  o.stride_px = opt_field_int(L, 3, "stride_px", o.stride_px);
  o.margin_px = opt_field_int(L, 3, "margin_px", o.margin_px);
  int threads = opt_field_int(L, 3, "threads", 0);
  std::vector<std::array<int, 2>> given;
  bool have_points = lua_istable(L, 3) && lua_getfield(L, 3, "points") == LUA_TTABLE;
  if (have_points) {
    for (lua_Integer k = 1; k <= lua_Integer(lua_rawlen(L, -1)); ++k) {
      lua_rawgeti(L, -1, k);
      lua_rawgeti(L, -1, 1);
      lua_rawgeti(L, -2, 2);
      // Finite and within int before the cast; points off the scene are dropped (documented).
      const double pu = lua_tonumber(L, -2), pv = lua_tonumber(L, -1);
      if (!lua_isnumber(L, -1) || !lua_isnumber(L, -2) || !(std::abs(pu) < 1e9) ||
          !(std::abs(pv) < 1e9))
        return raise_error(L, "RuleAtlas:label: points[%d] must be {u, v}, two finite numbers",
                           int(k));
      given.push_back({int(std::lround(pu)), int(std::lround(pv))});
      lua_pop(L, 3);
    }
  }
  int64_t feasible_points = 0, feasible_actions = 0;
  std::vector<int> per_point;
  catch_except(L, [&] {
    if (!s.has_ground_truth()) fail("RuleAtlas:label: scene '", s.name, "' has no object masks");
    if (std::abs(s.m_per_px - r.m_per_px()) > 1e-12)
      fail("RuleAtlas:label: scene at ", s.m_per_px * 1000, " mm/px, atlas at ",
           r.m_per_px() * 1000, " mm/px");
    auto pts = have_points ? assign_targets(s.objects, given) : sample_grasp_points(s.objects, o);
    auto sets = label_points(r, s.objects, pts, threads);
    for (const auto& a : sets) {
      int n = a.count();
      per_point.push_back(n);
      feasible_actions += n;
      feasible_points += n > 0;
    }
    return 0;
  });
  lua_newtable(L);
  set_int(L, "points", int64_t(per_point.size()));
  set_int(L, "feasible_points", feasible_points);
  set_int(L, "feasible_actions", feasible_actions);
  lua_createtable(L, int(per_point.size()), 0);
  for (size_t k = 0; k < per_point.size(); ++k) {
    lua_pushinteger(L, per_point[k]);
    lua_rawseti(L, -2, lua_Integer(k + 1));
  }
  lua_setfield(L, -2, "feasible");
  return 1;
}

// The rule's action set at pixel (u, v) of s, against the object the point belongs to (the
// nearest), as the labels are made; errors name `who`.
struct RuleAtPoint {
  ActionSet set;
  int target = 0;
};
RuleAtPoint rule_at_pixel(lua_State* L, const RuleAtlas& r, const Scene& s, int u, int v,
                          const char* who) {
  RuleAtPoint out;
  catch_except(L, [&] {
    if (!s.has_ground_truth()) fail(who, ": scene '", s.name, "' has no object masks");
    if (std::abs(s.m_per_px - r.m_per_px()) > 1e-12)
      fail(who, ": scene at ", s.m_per_px * 1000, " mm/px, atlas at ", r.m_per_px() * 1000,
           " mm/px");
    const auto pts = assign_targets(s.objects, {{u, v}});
    out.set = label_points(r, s.objects, pts, 1).front();
    out.target = pts.front().target;
    return 0;
  });
  return out;
}

int w_RuleAtlas_check(lua_State* L) {
  RuleAtlas& r = check_rule(L, 1);
  Scene& s = check_scene(L, 2);
  const char* who = "RuleAtlas:check";
  const int i = check_int_arg(L, 5, who, "angle index", 0, kNumAngles - 1);
  const int j = check_int_arg(L, 6, who, "width index", 0, kNumWidths - 1);
  const std::pair<int, int> pixel = check_pixel_args(L, 3, who, s.cols(), s.rows());
  const RuleAtPoint at = rule_at_pixel(L, r, s, pixel.first, pixel.second, who);
  ActionCheck why;
  catch_except(L, [&] {
    const cv::Mat labels = s.objects.isContinuous() ? s.objects : s.objects.clone();
    const ObjectPlanes planes(labels.ptr<uint16_t>(), labels.rows, labels.cols, r.radius() + 2);
    why = r.explain(planes, pixel.first, pixel.second, i, j, uint16_t(at.target));
    return 0;
  });
  lua_createtable(L, 0, 10);
  set_bool(L, "passes", at.set.test(i, j));
  set_int(L, "feasible_actions", at.set.count());
  set_int(L, "target", at.target);
  // Each part of the rule on its own: why an action fails.
  set_bool(L, "r1", why.r1);
  set_bool(L, "r2", why.r2);
  set_bool(L, "r3", why.r3);
  set_int(L, "collision_pixels", why.collision_pixels);
  set_int(L, "collided", why.collided);
  lua_createtable(L, int(why.contact_pixels.size()), 0);
  for (size_t k = 0; k < why.contact_pixels.size(); ++k) {
    lua_pushinteger(L, why.contact_pixels[k]);
    lua_rawseti(L, -2, lua_Integer(k + 1));
  }
  lua_setfield(L, -2, "contact_pixels");
  lua_pushnumber(L, why.centre_offset_mm);
  lua_setfield(L, -2, "centre_offset_mm");
  return 1;
}

int w_RuleAtlas_check_all(lua_State* L) {
  return push_rule_actions(L, "RuleAtlas:check_all");
}

const Function dataset_methods[] = {
    {"scenes", w_Dataset_scenes, "ds:scenes() -> integer\nThe dataset's scene count."},
    {"complete", w_Dataset_complete,
     "ds:complete(k) -> boolean\nWhether scene k (0-based) has been written completely."},
    {"write", w_Dataset_write,
     "ds:write(k [, threads = 0])\n"
     "Generates, labels and writes scene k in [0, scenes) atomically (threads 0: the OpenMP "
     "default); rerunning after an interruption resumes cleanly."},
    {"begin_shard", w_Dataset_begin_shard,
     "ds:begin_shard{shard = K, count = N, engine = \"--shard\", source = \"\", launch = "
     "\"pid P\", owned = 0}\n"
     "Starts this launch's record DIR/shards/shard-K-of-N.<host>.<pid>.json (host, pid, start "
     "time; docs/cluster.md), which --inspect reads to name missing and duplicate shards."},
    {"shard_progress", w_Dataset_shard_progress,
     "ds:shard_progress(made [, finished = false])\n"
     "Rewrites this launch's record atomically: scenes made so far, the time, and whether it "
     "finished."},
    {nullptr, nullptr, nullptr}};
const Function dataset_functions[] = {
    {"create", w_dataset_create,
     "xg.dataset.create{out = DIR, scenes = N, grippers = {names}, split = \"train\", seed = 0, "
     "stride_px = 3, margin_px = 12, max_objects = 3, multi_fraction = 0.4, camera = true, "
     "cache_dir = <cache>/atlas} -> Dataset\n"
     "Opens the dataset folder out for N scenes (1..999999) labelled for the named grippers: "
     "writes out/dataset.json, or checks that an existing one has the same parameters (error "
     "naming the first difference). Grasp points lie every stride_px pixels within margin_px of "
     "an object; the scene options are those of xg.scene.synthetic."},
    {"shard", w_dataset_shard,
     "xg.dataset.shard(\"K/N\") -> k, n\n"
     "Parses a shard spec: shard K of N (1-based) owns the scenes s with s % N == K - 1. Error "
     "naming the value for \"0/2\", \"5/3\" or \"a/b\"."},
    {"shard_from_env", w_dataset_shard_from_env,
     "xg.dataset.shard_from_env() -> nil | {shard, count, engine, source, launch}\n"
     "The shard (1-based) that the launching engine gives this process: a Slurm array "
     "(SLURM_ARRAY_TASK_ID/COUNT, with _MIN and _STEP), Open MPI (OMPI_COMM_WORLD_RANK/SIZE), "
     "PMI (PMI_RANK/PMI_SIZE) or torchrun (RANK/WORLD_SIZE), the first that is set; nil when "
     "none is. Error naming the variable for a value that is set but wrong."},
    {"inspect", w_dataset_inspect,
     "xg.dataset.inspect(dir [, max_scenes = -1]) -> report\n"
     "Reads every scene (verifying checksums; max_scenes < 0: all) and reports {scenes, "
     "complete, missing, split, simple_objects, complex_objects, problems = {messages}, families "
     "= {name = count}, grippers = {name = {points, points_feasible, actions, actions_feasible, "
     "q_histogram = {10 bins}}}, shard_runs = number of launch records, shards = {{kind = "
     "\"missing\"|\"incomplete\"|\"duplicate\", shard, count, first, last, scenes, detail}, "
     "...}}."},
    {"labels", w_dataset_labels,
     "xg.dataset.labels(path) -> {gripper =, points = {{u, v, target, feasible}, ...}}\n"
     "Reads one labels file: per grasp point its pixel, target object label and number of "
     "feasible actions."},
    {nullptr, nullptr, nullptr}};
const Function rule_methods[] = {
    {"label", w_RuleAtlas_label,
     "rule:label(scene [, {stride_px = 3, margin_px = 12, threads = 0, points = {{u, v}, ...}}]) "
     "-> {points =, feasible_points =, feasible_actions =, feasible = {n, ...}}\n"
     "Applies the decision rule (R1-R3) at grasp points of a scene with object masks: sampled as "
     "the dataset samples them, or exactly the given points (e.g. a Jacquard scene's grasp "
     "centres). feasible lists each point's feasible action count. Error when the scene has no "
     "masks or another resolution than the atlas."},
    {"check", w_RuleAtlas_check,
     "rule:check(scene, u, v, i, j) -> {passes, feasible_actions, target, r1, r2, r3, "
     "collision_pixels, collided, contact_pixels = {n, ...}, centre_offset_mm}\n"
     "The decision rule for action (angle index i, width index j) at pixel (u, v) of a scene "
     "with object masks, against the object the point belongs to (the nearest), as the labels "
     "are made: passes (boolean: whether this action passes R1-R3), feasible_actions (how many "
     "of the 864 actions pass there) and target (the object label the rule judged against). "
     "Why: r1, r2, r3 each part on its own (R1 no fingertip on an object: collision_pixels of "
     "the mask on one, most of them on label collided; R2 every finger's path reaches the "
     "target: contact_pixels per finger; R3 the centre of path and target within 6 mm: "
     "centre_offset_mm, -1 when the path misses it). Error when the scene has no masks or "
     "another resolution than the atlas."},
    {"check_all", w_RuleAtlas_check_all,
     "rule:check_all(scene, u, v) or (scene, {u, v}) -> feasible, q\n"
     "The decision rule for all 864 actions at pixel (u, v), in one pass (rule:check computes "
     "the same set for one action): feasible[a + 1] (boolean) and q[a + 1] (quality, 0 when "
     "infeasible) for action a = angle_index * 12 + width_index, the row order of "
     "model:embeddings. The same as xg.viz.action_labels(rule, scene, u, v)."},
    {nullptr, nullptr, nullptr}};
const Function label_functions[] = {
    {"rule", w_label_rule,
     "xg.label.rule(atlas) -> RuleAtlas\nThe atlas compiled for the decision rule."},
    {nullptr, nullptr, nullptr}};

}  // namespace

int push_rule_actions(lua_State* L, const char* who) {
  const RuleAtlas& rule = check_type<const RuleAtlas>(L, 1, kRuleType);
  const Scene& s = check_scene(L, 2);
  int u = 0, v = 0;
  if (lua_istable(L, 3)) {
    lua_rawgeti(L, 3, 1);
    lua_rawgeti(L, 3, 2);
    std::tie(u, v) = check_pixel_args(L, -2, who, s.cols(), s.rows());
    lua_pop(L, 2);
  } else {
    std::tie(u, v) = check_pixel_args(L, 3, who, s.cols(), s.rows());
  }
  const ActionSet set = rule_at_pixel(L, rule, s, u, v, who).set;
  const std::vector<float> q = action_qualities(set);
  lua_createtable(L, kNumActions, 0);
  for (int a = 0; a < kNumActions; ++a) {
    lua_pushboolean(L, set.test(a / kNumWidths, a % kNumWidths));
    lua_rawseti(L, -2, a + 1);
  }
  lua_createtable(L, kNumActions, 0);
  for (int a = 0; a < kNumActions; ++a) {
    lua_pushnumber(L, q[size_t(a)]);
    lua_rawseti(L, -2, a + 1);
  }
  return 2;
}

void open_dataset(lua_State* L) {
  register_type(L, kDatasetType, dataset_methods,
                "A dataset being generated: its parameters, grippers and compiled rule atlases.");
  register_module(L, "dataset", dataset_functions,
                  "Labelled multi-gripper datasets: create, write, shard, inspect.");
  register_type(L, kRuleType, rule_methods,
                "An atlas compiled for the decision rule (collision, contact, stability).");
  register_module(L, "label", label_functions, "The graspability decision rule itself.");
}

}  // namespace xg::lua
