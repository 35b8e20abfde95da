// Lua type SimWorld (objects with their poses, for physics trials) and module xg.sim: MuJoCo
// trials of planar grasps (core/sim/sim.h). Lengths in the Lua options and results say their
// unit in the name (_mm, _m), as everywhere user-facing.
#include <cmath>

#include "core/gripper/gripper.h"
#include "core/label/rule.h"
#include "core/sim/reference.h"
#include "core/sim/sim.h"
#include "scripting/modules.h"
#include "scripting/runtime.h"
#include "scripting/wrap_Image.h"
#include "scripting/wrap_Scene.h"

namespace xg::lua {

namespace {

constexpr const char* kWorldType = "SimWorld";
constexpr const char* kGripperType = "Gripper";
constexpr double kPi = 3.14159265358979323846;

// Options table at idx (absent = defaults). Only trivially destructible values live here, so a
// Lua error raised while reading leaks nothing.
SimOptions check_options(lua_State* L, int idx) {
  SimOptions o;
  if (lua_isnoneornil(L, idx)) return o;
  check_table_arg(L, idx);
  o.timestep_s = opt_field_number(L, idx, "timestep_s", o.timestep_s);
  o.contact_dmin = opt_field_number(L, idx, "contact_dmin", o.contact_dmin);
  o.contact_dmax = opt_field_number(L, idx, "contact_dmax", o.contact_dmax);
  o.contact_time_s = opt_field_number(L, idx, "contact_time_s", o.contact_time_s);
  o.elliptic_cones = opt_field_bool(L, idx, "elliptic_cones", o.elliptic_cones);
  o.multi_ccd = opt_field_bool(L, idx, "multi_ccd", o.multi_ccd);
  o.solver_iterations = opt_field_int(L, idx, "solver_iterations", o.solver_iterations);
  o.settle_s = opt_field_number(L, idx, "settle_s", o.settle_s);
  o.close_s = opt_field_number(L, idx, "close_s", o.close_s);
  o.finger_speed_m_s =
      opt_field_number(L, idx, "finger_speed_mm_s", o.finger_speed_m_s * 1000) / 1000;
  o.density_kg_m3 = opt_field_number(L, idx, "density_kg_m3", o.density_kg_m3);
  o.friction = opt_field_number(L, idx, "friction", o.friction);
  o.torsional_friction_m = opt_field_number(L, idx, "torsional_friction_m", o.torsional_friction_m);
  o.table_friction = opt_field_number(L, idx, "table_friction", o.table_friction);
  o.finger_force_n = opt_field_number(L, idx, "finger_force_n", o.finger_force_n);
  o.couple_fingers = opt_field_bool(L, idx, "couple_fingers", o.couple_fingers);
  o.finger_length_m = opt_field_number(L, idx, "finger_length_mm", o.finger_length_m * 1000) / 1000;
  o.clearance_m = opt_field_number(L, idx, "clearance_mm", o.clearance_m * 1000) / 1000;
  o.lift_m = opt_field_number(L, idx, "lift_mm", o.lift_m * 1000) / 1000;
  o.hold_s = opt_field_number(L, idx, "hold_s", o.hold_s);
  o.shake_amplitude_m =
      opt_field_number(L, idx, "shake_amplitude_mm", o.shake_amplitude_m * 1000) / 1000;
  o.shake_hz = opt_field_number(L, idx, "shake_hz", o.shake_hz);
  o.shake_cycles = opt_field_int(L, idx, "shake_cycles", o.shake_cycles);
  o.success_lift_m = opt_field_number(L, idx, "success_lift_mm", o.success_lift_m * 1000) / 1000;
  o.frames = opt_field_bool(L, idx, "frames", o.frames);
  o.frame_interval_s = opt_field_number(L, idx, "frame_interval_s", o.frame_interval_s);
  o.frame_width_px = opt_field_int(L, idx, "frame_width_px", o.frame_width_px);
  o.frame_height_px = opt_field_int(L, idx, "frame_height_px", o.frame_height_px);
  return o;
}

// Number field `key` of the table at idx, or NAN when absent.
double field_or_nan(lua_State* L, int idx, const char* key) {
  lua_getfield(L, idx, key);
  double v = NAN;
  if (!lua_isnil(L, -1)) {
    if (lua_type(L, -1) != LUA_TNUMBER)
      raise_error(L, "xg.sim: grasp field '%s' must be a number", key);
    v = lua_tonumber(L, -1);
  }
  lua_pop(L, 1);
  return v;
}

// A grasp table as `xgrasp predict` writes it: point_px = {u, v} (0-based pixels), angle_deg or
// angle_index, width_mm or width_index.
SimGrasp check_grasp(lua_State* L, int idx, const Gripper& g) {
  check_table_arg(L, idx);
  SimGrasp s;
  if (lua_getfield(L, idx, "point_px") != LUA_TTABLE)
    raise_error(L, "xg.sim: the grasp needs point_px = {u, v}");
  const bool pair = lua_rawlen(L, -1) == 2;
  lua_rawgeti(L, -1, 1);
  lua_rawgeti(L, -2, 2);
  // Numbers only: Lua would turn the strings "108" and "90" into numbers.
  if (!pair || lua_type(L, -2) != LUA_TNUMBER || lua_type(L, -1) != LUA_TNUMBER)
    raise_error(L, "xg.sim: grasp point_px must hold two numbers");
  s.u_px = lua_tonumber(L, -2);
  s.v_px = lua_tonumber(L, -1);
  lua_pop(L, 3);
  const double deg = field_or_nan(L, idx, "angle_deg"), ai = field_or_nan(L, idx, "angle_index");
  if (!std::isnan(deg)) {
    s.angle_rad = deg * kPi / 180;
  } else if (!std::isnan(ai)) {
    if (ai != std::floor(ai) || ai < 0 || ai >= kNumAngles)
      raise_error(L, "xg.sim: grasp angle_index %f is not an integer in [0, %d)", ai, kNumAngles);
    s.angle_rad = ai * kAngleStepDeg * kPi / 180;
  } else {
    raise_error(L, "xg.sim: the grasp needs angle_deg or angle_index");
  }
  const double mm = field_or_nan(L, idx, "width_mm"), wi = field_or_nan(L, idx, "width_index");
  if (!std::isnan(mm)) {
    s.width_m = mm / 1000;
  } else if (!std::isnan(wi)) {
    if (wi != std::floor(wi) || wi < 0 || wi >= kNumWidths)
      raise_error(L, "xg.sim: grasp width_index %f is not an integer in [0, %d)", wi, kNumWidths);
    s.width_m = g.width_m(int(wi));
  } else {
    raise_error(L, "xg.sim: the grasp needs width_mm or width_index");
  }
  return s;
}

const Gripper& check_gripper(lua_State* L, int idx) {
  return check_type<const Gripper>(L, idx, kGripperType);
}

void push_world(lua_State* L, std::shared_ptr<SimWorld> w) {
  push_type(L, kWorldType, std::move(w));
}

// The SimWorld at idx, or one rebuilt from the Scene at idx (pushed in its place, so it lives as
// long as the call). Returns its stack index.
int world_arg(lua_State* L, int idx) {
  if (test_type<SimWorld>(L, idx, kWorldType)) return idx;
  Scene& scene = check_scene(L, idx);
  std::shared_ptr<SimWorld> w;
  catch_except(L, [&] {
    w = std::make_shared<SimWorld>(rebuild_sim_world(scene));
    return 0;
  });
  push_world(L, std::move(w));
  lua_replace(L, idx);
  return idx;
}

void push_result(lua_State* L, const SimResult& r) {
  lua_createtable(L, 0, 20);
  lua_pushboolean(L, r.success);
  lua_setfield(L, -2, "success");
  lua_pushstring(L, r.outcome.c_str());
  lua_setfield(L, -2, "outcome");
  set_int(L, "target_label", r.target_label);
  set_number(L, "rest_height_m", r.rest_height_m);
  set_number(L, "object_height_m", r.object_height_m);
  set_number(L, "lift_m", r.lift_m);
  set_number(L, "held_lift_m", r.held_lift_m);
  set_int(L, "others", r.others);
  set_number(L, "others_moved_m", r.others_moved_m);
  set_int(L, "contacts", r.contacts);
  set_int(L, "fingers_touching", r.fingers_touching);
  set_int(L, "contacts_end", r.contacts_end);
  set_number(L, "grasp_height_m", r.grasp_height_m);
  lua_pushboolean(L, r.descent_blocked);
  lua_setfield(L, -2, "descent_blocked");
  set_number(L, "sim_time_s", r.sim_time_s);
  set_int(L, "steps", r.steps);
  set_number(L, "build_ms", r.build_ms);
  set_number(L, "run_ms", r.run_ms);
  if (!r.frames.empty()) {
    lua_createtable(L, int(r.frames.size()), 0);
    for (size_t k = 0; k < r.frames.size(); ++k) {
      push_image(L, r.frames[k]);
      lua_rawseti(L, -2, lua_Integer(k + 1));
    }
    lua_setfield(L, -2, "frames");
    lua_createtable(L, int(r.frame_labels.size()), 0);
    for (size_t k = 0; k < r.frame_labels.size(); ++k) {
      lua_pushstring(L, r.frame_labels[k].c_str());
      lua_rawseti(L, -2, lua_Integer(k + 1));
    }
    lua_setfield(L, -2, "frame_labels");
  }
}

// ---- SimWorld ----

int w_World_scene(lua_State* L) {
  auto& w = check_type<SimWorld>(L, 1, kWorldType);
  push_scene(L, std::make_shared<Scene>(w.scene));
  return 1;
}

int w_World_objects(lua_State* L) {
  auto& w = check_type<SimWorld>(L, 1, kWorldType);
  lua_createtable(L, int(w.bodies.size()), 0);
  for (size_t k = 0; k < w.bodies.size(); ++k) {
    const SimBody& b = w.bodies[k];
    lua_createtable(L, 0, 6);
    set_int(L, "label", b.label);
    lua_pushstring(L, b.object.name.c_str());
    lua_setfield(L, -2, "name");
    lua_pushstring(L, b.object.family.c_str());
    lua_setfield(L, -2, "family");
    lua_pushboolean(L, b.object.complexity == Complexity::Complex);
    lua_setfield(L, -2, "complex");
    set_number(L, "volume_cm3", b.object.volume_m3 * 1e6);
    const Eigen::Vector3d c = b.world_from_object * b.object.com;
    lua_createtable(L, 3, 0);
    for (int i = 0; i < 3; ++i) {
      lua_pushnumber(L, c[i] * 1000);
      lua_rawseti(L, -2, i + 1);
    }
    lua_setfield(L, -2, "com_mm");
    lua_rawseti(L, -2, lua_Integer(k + 1));
  }
  return 1;
}

// ---- xg.sim ----

int w_sim_synthetic(lua_State* L) {
  SyntheticSceneOptions o;
  const std::string split = opt_field_string(L, 1, "split", "test");
  o.seed = opt_field_seed(L, 1, "seed");
  o.max_objects = opt_field_int(L, 1, "max_objects", o.max_objects);
  o.multi_fraction = opt_field_number(L, 1, "multi_fraction", o.multi_fraction);
  o.view.rows = o.view.cols = opt_field_int(L, 1, "size_px", o.view.rows);
  o.view.m_per_px = opt_field_number(L, 1, "res_mm", o.view.m_per_px * 1000) / 1000;
  o.render_camera = false;
  o.each_user_object_once = opt_field_bool(L, 1, "each_object_once", false);
  o.rest_pose_rank = opt_field_int(L, 1, "rest_pose", -1);
  if (lua_istable(L, 1) && lua_getfield(L, 1, "objects") == LUA_TTABLE) {
    for (lua_Integer k = 1; k <= lua_Integer(lua_rawlen(L, -1)); ++k) {
      lua_rawgeti(L, -1, k);
      const Object* obj = test_object(L, -1);
      if (!obj) return raise_error(L, "xg.sim.synthetic: objects[%d] is not an Object", int(k));
      o.user_objects.push_back(*obj);
      lua_pop(L, 1);
    }
  }
  std::shared_ptr<SimWorld> w;
  catch_except(L, [&] {
    o.split = parse_split(split);
    w = std::make_shared<SimWorld>(sim_world(generate_scene(o)));
    w->scene.name = "sim-" + split + "-" + std::to_string(o.seed);
    return 0;
  });
  push_world(L, std::move(w));
  return 1;
}

int w_sim_world(lua_State* L) {
  world_arg(L, 1);
  lua_pushvalue(L, 1);
  return 1;
}

// The arguments (world, gripper, grasp [, opts]) of xg.sim.trial and xg.sim.mjcf, checked in
// the order that raises before any C++ object needs destroying.
struct TrialArgs {
  SimOptions options;
  const Gripper* gripper;
  SimGrasp grasp;
  const SimWorld* world;
};
TrialArgs trial_args(lua_State* L) {
  TrialArgs a;
  a.options = check_options(L, 4);
  a.gripper = &check_gripper(L, 2);
  a.grasp = check_grasp(L, 3, *a.gripper);
  world_arg(L, 1);
  a.world = &check_type<SimWorld>(L, 1, kWorldType);
  return a;
}

int w_sim_trial(lua_State* L) {
  const TrialArgs a = trial_args(L);
  return catch_except(L, [&] {
    push_result(L, run_trial(*a.world, *a.gripper, a.grasp, a.options));
    return 1;
  });
}

int w_sim_mjcf(lua_State* L) {
  const TrialArgs a = trial_args(L);
  return catch_except(L, [&] {
    const std::string xml = trial_mjcf(*a.world, *a.gripper, a.grasp, a.options);
    lua_pushlstring(L, xml.data(), xml.size());
    return 1;
  });
}

// xg.sim.trials({{world =, gripper =, grasp =}, ...} [, opts]) -> list of results
int w_sim_trials(lua_State* L) {
  check_table_arg(L, 1);
  const SimOptions o = check_options(L, 2);
  const int threads = lua_istable(L, 2) ? opt_field_int(L, 2, "threads", 0) : 0;
  catch_except(L, [&] {
    validate(o);
    return 0;
  });
  const lua_Integer n = lua_Integer(lua_rawlen(L, 1));
  // First pass: check every entry (Lua errors possible, so the grasps go into Lua-owned memory
  // and no C++ object is alive yet); Scenes are replaced by their rebuilt worlds in place.
  lua_settop(L, 2);
  auto* grasps = static_cast<SimGrasp*>(lua_newuserdatauv(L, sizeof(SimGrasp) * size_t(n + 1), 0));
  for (lua_Integer k = 1; k <= n; ++k) {
    if (lua_rawgeti(L, 1, k) != LUA_TTABLE)
      return raise_error(L, "xg.sim.trials: entry %d is not a table", int(k));
    const int e = lua_gettop(L);
    lua_getfield(L, e, "gripper");
    const Gripper& g = check_gripper(L, lua_gettop(L));
    lua_getfield(L, e, "grasp");
    if (!lua_istable(L, -1)) return raise_error(L, "xg.sim.trials: entry %d has no grasp", int(k));
    grasps[k - 1] = check_grasp(L, lua_gettop(L), g);
    lua_getfield(L, e, "world");
    if (lua_isnil(L, -1)) return raise_error(L, "xg.sim.trials: entry %d has no world", int(k));
    world_arg(L, lua_gettop(L));
    lua_setfield(L, e, "world");
    lua_pop(L, 3);
  }
  std::vector<SimJob> jobs;
  jobs.reserve(size_t(n));
  for (lua_Integer k = 1; k <= n; ++k) {
    lua_rawgeti(L, 1, k);
    lua_getfield(L, -1, "world");
    lua_getfield(L, -2, "gripper");
    jobs.push_back({check_shared<SimWorld>(L, -2, kWorldType),
                    check_shared<const Gripper>(L, -1, kGripperType), grasps[k - 1]});
    lua_pop(L, 3);
  }
  std::vector<SimJobResult> results;
  catch_except(L, [&] {
    results = run_trials(jobs, o, threads);
    return 0;
  });
  lua_createtable(L, int(results.size()), 0);
  for (size_t k = 0; k < results.size(); ++k) {
    if (results[k].ok) {
      push_result(L, results[k].result);
    } else {
      lua_createtable(L, 0, 3);
      lua_pushboolean(L, false);
      lua_setfield(L, -2, "success");
      lua_pushstring(L, "error");
      lua_setfield(L, -2, "outcome");
      lua_pushstring(L, results[k].error.c_str());
      lua_setfield(L, -2, "error");
    }
    lua_rawseti(L, -2, lua_Integer(k + 1));
  }
  return 1;
}

// xg.sim.rule_grasp(rule, world_or_scene [, label]) -> grasp table
int w_sim_rule_grasp(lua_State* L) {
  const RuleAtlas& rule = check_type<RuleAtlas>(L, 1, "RuleAtlas");
  const int label_arg = opt_int_arg(L, 3, 0, "xg.sim.rule_grasp", "label", 0, 65535);
  const Scene* scene = nullptr;
  if (auto* w = test_type<SimWorld>(L, 2, kWorldType))
    scene = &w->scene;
  else
    scene = &check_scene(L, 2);
  int label = int(label_arg);
  if (label == 0 && !scene->object_info.empty()) label = scene->object_info.front().label;
  RuleReferenceGrasp g;
  catch_except(L, [&] {
    g = rule_reference_grasp(rule, *scene, label);
    return 0;
  });
  lua_createtable(L, 0, 8);
  lua_createtable(L, 2, 0);
  lua_pushinteger(L, g.u);
  lua_rawseti(L, -2, 1);
  lua_pushinteger(L, g.v);
  lua_rawseti(L, -2, 2);
  lua_setfield(L, -2, "point_px");
  set_int(L, "angle_index", g.angle_index);
  set_number(L, "angle_deg", g.angle_index * kAngleStepDeg);
  set_int(L, "width_index", g.width_index);
  set_int(L, "feasible_actions", g.feasible_actions);
  set_int(L, "points", g.points);
  set_int(L, "target_label", label);
  return 1;
}

#define XG_SIM_OPTS                                                                             \
  "opts: density_kg_m3 = 500, friction = 1 (pads), table_friction = 0.5, finger_force_n = 40 "  \
  "(each finger), finger_speed_mm_s = 200, couple_fingers = true, finger_length_mm = 100, "     \
  "clearance_mm = 2, settle_s = 0.1, close_s = 0.35, lift_mm = 100, hold_s = 1, "               \
  "shake_amplitude_mm = 10, shake_hz = 3, shake_cycles = 1 (per axis), success_lift_mm = 50, "  \
  "timestep_s = 0.002, elliptic_cones = true, multi_ccd = true, solver_iterations = 50, "       \
  "frames = false, frame_interval_s = 0 (frames after each phase only), frame_width_px = 320, " \
  "frame_height_px = 240."

const Function world_methods[] = {
    {"scene", w_World_scene,
     "world:scene() -> Scene\nA copy of the canonical top-down scene the world was seen in (for "
     "model:predict and the rule)."},
    {"objects", w_World_objects,
     "world:objects() -> {{label =, name =, family =, complex =, volume_cm3 =, com_mm = {x, y, "
     "z}}, ...}\nThe objects and where their centres of mass are (world frame, mm)."},
    {nullptr, nullptr, nullptr}};

const Function functions[] = {
    {"synthetic", w_sim_synthetic,
     "xg.sim.synthetic{split = \"test\", seed = 0, max_objects = 3, multi_fraction = 0.4, "
     "size_px = 224, res_mm = 1.5, objects = {Object, ...}} -> SimWorld\n"
     "The synthetic scene xg.scene.synthetic makes for the same options (no camera view), with "
     "its objects' geometry and poses for physics; objects draws from these Objects instead of "
     "the families (each_object_once and rest_pose as there): the way to trials on user meshes, "
     "whose scene folders xg.sim.world cannot rebuild."},
    {"world", w_sim_world,
     "xg.sim.world(scene) -> SimWorld\n"
     "Rebuilds the objects of a saved synthetic scene (a folder keeps families and seeds, not "
     "poses) by regenerating it and checking the label map; error naming the scene when it is "
     "not synthetic, holds user meshes or does not match."},
    {"trial", w_sim_trial,
     "xg.sim.trial(world_or_scene, gripper, grasp [, opts]) -> {success, outcome, "
     "object_height_m, lift_m, held_lift_m, rest_height_m, others, others_moved_m, contacts, "
     "fingers_touching, "
     "contacts_end, target_label, grasp_height_m, descent_blocked, sim_time_s, steps, build_ms, "
     "run_ms, frames = {Image...}?, frame_labels?}\n"
     "One MuJoCo trial of a top-down grasp (spec grippers; URDF grippers approximated): descend, "
     "close with the force "
     "limit, lift, hold, shake; success = the target lifted >= success_lift_mm and still "
     "touched; others counts the other objects and others_moved_m is the farthest any of "
     "their centres of mass moved between settling and the end (a clutter grasp should leave "
     "them in place). grasp as grasp.json: point_px = {u, v}, angle_deg or angle_index, width_mm "
     "or "
     "width_index. Errors name the bad value (grasp outside the scene, width outside the "
     "gripper's range, degenerate object part). " XG_SIM_OPTS},
    {"trials", w_sim_trials,
     "xg.sim.trials({{world =, gripper =, grasp =}, ...} [, opts]) -> {result, ...}\n"
     "Runs the trials in parallel (opts.threads, 0 = all cores), in order; a trial that fails "
     "gives {success = false, outcome = \"error\", error = message} and the rest carry on. "
     "world may be a Scene (rebuilt once per entry). Same opts as xg.sim.trial."},
    {"rule_grasp", w_sim_rule_grasp,
     "xg.sim.rule_grasp(rule, world_or_scene [, label]) -> {point_px = {u, v}, angle_index, "
     "angle_deg, width_index, feasible_actions, points, target_label}\n"
     "A reference grasp from the decision rule on the ground-truth masks (an oracle, not a "
     "model): near the centroid of object `label` (default: the first), the point with the "
     "most feasible actions, its smallest feasible width, the middle of the longest run of "
     "feasible angles there. feasible_actions = 0 when nothing passed (then the centroid, "
     "i = 0, j = 11). rule from xg.label.rule(atlas) at the scene's resolution."},
    {"mjcf", w_sim_mjcf,
     "xg.sim.mjcf(world_or_scene, gripper, grasp [, opts]) -> string\n"
     "The MuJoCo model (MJCF XML) xg.sim.trial would compile, for inspection."},
    {nullptr, nullptr, nullptr}};

}  // namespace

void open_sim(lua_State* L) {
  register_type(L, kWorldType, world_methods,
                "Objects with their poses on the table, for physics trials (xg.sim).");
  register_module(L, "sim", functions,
                  "Physics trials in MuJoCo: does a planar grasp lift the object?");
}

}  // namespace xg::lua
