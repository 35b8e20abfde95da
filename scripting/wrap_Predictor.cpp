// Lua types Predictor (one interface for every grasp method: search, truth, awp) and
// SceneAnalysis (a predictor's per-scene work), and module xg.predictor (load). Without
// LibTorch: the methods that need it are made by the model plugin (wrap_PredictorTorch.cpp), which
// also adds train, train_ranks, meta and write_inference to xg.predictor.
#include <array>
#include <cmath>
#include <memory>
#include <string>

#include "core/common/error.h"
#include "core/common/plugin.h"
#include "core/infer/scene_net_cv.h"
#include "core/label/labeler.h"
#include "core/search/hold.h"
#include "core/search/lift_head.h"
#include "core/search/predictor.h"
#include "scripting/modules.h"
#include "scripting/runtime.h"
#include "scripting/state.h"
#include "scripting/wrap_Atlas.h"
#include "scripting/wrap_Image.h"
#include "scripting/wrap_Scene.h"

namespace xg::lua {

namespace {

constexpr const char* kPredictorType = "Predictor";
constexpr const char* kAnalysisType = "SceneAnalysis";

struct LuaPredictor {
  std::shared_ptr<Predictor> predictor;
  std::string model_dir;  // "" for truth
  std::string runtime;    // search, awp: "torch" or "opencv"; "" for truth
  // search: the lift confidence of MODEL/hold.json, when the folder has one
  std::shared_ptr<const LiftHead> lift_head;
};

LuaPredictor& check_predictor(lua_State* L, int idx) {
  return check_type<LuaPredictor>(L, idx, kPredictorType);
}

const SceneAnalysis& check_analysis(lua_State* L, int idx) {
  return check_type<const SceneAnalysis>(L, idx, kAnalysisType);
}

int w_Predictor_method(lua_State* L) {
  lua_pushstring(L, check_predictor(L, 1).predictor->method().c_str());
  return 1;
}

int w_Predictor_runtime(lua_State* L) {
  const std::string& r = check_predictor(L, 1).runtime;
  if (r.empty()) {
    lua_pushnil(L);
  } else {
    lua_pushstring(L, r.c_str());
  }
  return 1;
}

int w_Predictor_mm_per_px(lua_State* L) {
  lua_pushnumber(L, check_predictor(L, 1).predictor->m_per_px() * 1000);
  return 1;
}

int w_Predictor_analyse(lua_State* L) {
  LuaPredictor& p = check_predictor(L, 1);
  const Scene& scene = check_scene(L, 2);
  std::shared_ptr<const SceneAnalysis> a;
  catch_except(L, [&] {
    a = p.predictor->analyse(scene);
    return 0;
  });
  push_type(L, kAnalysisType, std::const_pointer_cast<SceneAnalysis>(a));
  return 1;
}

// The hold score's features as a new table (with_score: its score too; a grasp keeps that in
// its own `hold` field).
void push_hold_features(lua_State* L, const HoldFeatures& h, bool with_score) {
  lua_createtable(L, 0, 9);
  set_int(L, "contacts", h.contacts);
  set_int(L, "nested", h.nested);
  set_number(L, "cone", h.cone);
  set_bool(L, "force_closure", h.force_closure);
  set_number(L, "pad_mm", h.pad_m * 1000);
  set_number(L, "depth_mm", h.depth_m * 1000);
  set_number(L, "offset_mm", h.offset_m * 1000);
  set_number(L, "torque_nm", h.torque_nm);
  if (with_score) set_number(L, "score", h.score);
}

void push_grasp_fields(lua_State* L, const PredictedGrasp& g, const Atlas& atlas) {
  lua_createtable(L, 2, 0);
  lua_pushinteger(L, g.u);
  lua_rawseti(L, -2, 1);
  lua_pushinteger(L, g.v);
  lua_rawseti(L, -2, 2);
  lua_setfield(L, -2, "point_px");
  set_int(L, "angle_index", g.angle_index);
  set_number(L, "angle_deg", Atlas::angle_deg(g.angle_index));
  set_int(L, "width_index", g.width_index);
  set_number(L, "width_mm", atlas.width_m(g.width_index) * 1000);
  set_number(L, "score", g.score);
  set_number(L, "robustness", g.robustness);
  if (g.lift >= 0) set_number(L, "lift_confidence", g.lift);
  if (g.hold >= 0) {
    set_number(L, "hold", g.hold);
    push_hold_features(L, g.hold_features, false);
    lua_setfield(L, -2, "hold_features");
  }
  set_number(L, "quality", g.quality);
  set_number(L, "prior", g.prior);
  set_int(L, "point_feasible", g.point_feasible);
  set_int(L, "target", g.target);
}

PredictorOptions predictor_options(lua_State* L, int idx, const std::string& method) {
  PredictorOptions o;
  o.top_k = opt_field_int(L, idx, "top_k", o.top_k);
  if (method == "awp") {
    o.awp.points = opt_field_int(L, idx, "points", o.awp.points);
    o.awp.heat_blur_px = opt_field_int(L, idx, "heat_blur_px", o.awp.heat_blur_px);
    o.awp.rank = opt_field_string(L, idx, "rank", o.awp.rank);
    o.awp.width_margin = opt_field_int(L, idx, "width_margin", o.awp.width_margin);
    o.awp.pick = opt_field_string(L, idx, "pick", o.awp.pick);
    o.awp.angle_window = opt_field_int(L, idx, "angle_window", o.awp.angle_window);
  } else {
    SearchOptions& s = o.search;
    s.grow_px = opt_field_int(L, idx, "grow_px", s.grow_px);
    s.shrink_px = opt_field_int(L, idx, "shrink_px", s.shrink_px);
    s.stability_margin_mm = opt_field_number(L, idx, "stability_margin_mm", s.stability_margin_mm);
    s.grown_contact = opt_field_bool(L, idx, "grown_contact", s.grown_contact);
    s.stride_px = opt_field_int(L, idx, "stride_px", s.stride_px);
    s.max_points = opt_field_int(L, idx, "max_points", s.max_points);
    s.angle_window = opt_field_int(L, idx, "angle_window", s.angle_window);
    s.width_window = opt_field_int(L, idx, "width_window", s.width_window);
    s.point_window = opt_field_int(L, idx, "point_window", s.point_window);
    s.hold_weight = opt_field_number(L, idx, "hold_weight", s.hold_weight);
    s.hold_candidates = opt_field_int(L, idx, "hold_candidates", s.hold_candidates);
    s.lift_weight = opt_field_number(L, idx, "lift_weight", s.lift_weight);
    s.lift_candidates = opt_field_int(L, idx, "lift_candidates", s.lift_candidates);
    s.min_distance_px = opt_field_number(L, idx, "min_distance_px", s.min_distance_px);
    s.min_angle_deg = opt_field_number(L, idx, "min_angle_deg", s.min_angle_deg);
    s.threads = opt_field_int(L, idx, "threads", s.threads);
    s.collision_threshold = opt_field_number(L, idx, "collision_threshold", s.collision_threshold);
    s.fallback_all_points = opt_field_bool(L, idx, "fallback_all_points", s.fallback_all_points);
    s.fallback_in_batches = opt_field_bool(L, idx, "fallback_in_batches", s.fallback_in_batches);
    s.fallback_no_clearance =
        opt_field_bool(L, idx, "fallback_no_clearance", s.fallback_no_clearance);
    s.fallback_budget_points =
        opt_field_int(L, idx, "fallback_budget_points", s.fallback_budget_points);
    // Unseen space is always an obstacle now (core/model/predictor.h); asking otherwise is an
    // error rather than a silent no-op.
    if (!opt_field_bool(L, idx, "unseen_is_object", true))
      raise_error(L,
                  "Predictor:predict: unseen_is_object = false is not supported: unmeasured "
                  "pixels are never free space (see holes_are_unseen)");
    o.holes_are_unseen = opt_field_bool(L, idx, "holes_are_unseen", o.holes_are_unseen);
    o.geometry_check = opt_field_bool(L, idx, "geometry_check", o.geometry_check);
    o.min_agreement = opt_field_number(L, idx, "min_agreement", o.min_agreement);
    o.geometry_grow_px = opt_field_int(L, idx, "geometry_grow_px", o.geometry_grow_px);
    o.geometry_stability_margin_mm =
        opt_field_number(L, idx, "geometry_stability_margin_mm", o.geometry_stability_margin_mm);
    if (o.geometry_grow_px > 10)
      raise_error(L, "Predictor:predict: geometry_grow_px must be at most 10, got %d",
                  o.geometry_grow_px);
    GeometryOptions& g = o.geometry;
    g.object_height_m =
        opt_field_number(L, idx, "object_height_mm", g.object_height_m * 1000) / 1000;
    g.flat_height_m = opt_field_number(L, idx, "flat_height_mm", g.flat_height_m * 1000) / 1000;
    g.segment_height_m =
        opt_field_number(L, idx, "segment_height_mm", g.segment_height_m * 1000) / 1000;
    g.step_m = opt_field_number(L, idx, "step_mm", g.step_m * 1000) / 1000;
    g.min_pixels = opt_field_int(L, idx, "geometry_min_pixels", g.min_pixels);
    g.support_quantile = opt_field_number(L, idx, "support_quantile", g.support_quantile);
    if (!(g.support_quantile >= 0 && g.support_quantile <= 1))
      raise_error(L, "Predictor:predict: support_quantile must be in [0, 1], got %f",
                  g.support_quantile);
    if (!(o.min_agreement >= 0 && o.min_agreement <= 1))
      raise_error(L, "Predictor:predict: min_agreement must be in [0, 1], got %f", o.min_agreement);
  }
  if (o.top_k < 1) raise_error(L, "Predictor:predict: top_k must be >= 1, got %d", o.top_k);
  return o;
}

int w_Predictor_predict(lua_State* L) {
  LuaPredictor& p = check_predictor(L, 1);
  const Scene& scene = check_scene(L, 2);
  std::shared_ptr<Atlas> holder;
  const Atlas& atlas =
      atlas_or_gripper_arg(L, 3, p.predictor->m_per_px(), holder, "Predictor:predict");
  PredictorOptions o = predictor_options(L, 4, p.predictor->method());
  o.search.lift_head = p.lift_head;
  std::shared_ptr<const SceneAnalysis> given;
  if (lua_istable(L, 4) && lua_getfield(L, 4, "analysis") != LUA_TNIL) {
    given = check_shared<SceneAnalysis>(L, -1, kAnalysisType);
    lua_pop(L, 1);
  }
  PredictorResult r;
  catch_except(L, [&] {
    // A given analysis' time is counted in full for each gripper, as if it ran alone.
    r = given ? p.predictor->predict(scene, *given, atlas, o)
              : p.predictor->predict(scene, atlas, o);
    return 0;
  });
  lua_newtable(L);
  lua_pushstring(L, r.method.c_str());
  lua_setfield(L, -2, "method");
  lua_pushboolean(L, r.feasible);
  lua_setfield(L, -2, "feasible");
  lua_pushstring(L, atlas.gripper_name().c_str());
  lua_setfield(L, -2, "gripper");
  if (r.feasible) {
    const PredictedGrasp& best = r.grasps.front();
    push_grasp_fields(L, best, atlas);
    const GraspPose world =
        grasp_pose_world(scene, best.u, best.v, Atlas::angle_deg(best.angle_index) * M_PI / 180);
    push_pose(L, world);
    lua_setfield(L, -2, "pose_world");
    if (scene.camera) {
      push_pose(L, transform_pose(scene.world_from_camera.inverse(), world));
      lua_setfield(L, -2, "pose_camera");
    }
  }
  lua_createtable(L, int(r.grasps.size()), 0);
  for (size_t k = 0; k < r.grasps.size(); ++k) {
    lua_newtable(L);
    push_grasp_fields(L, r.grasps[k], atlas);
    lua_rawseti(L, -2, lua_Integer(k + 1));
  }
  lua_setfield(L, -2, "candidates");
  set_int(L, "instances", r.instances);
  set_int(L, "points_checked", r.points_checked);
  set_int(L, "feasible_points", r.feasible_points);
  lua_pushboolean(L, r.clearance_dropped);
  lua_setfield(L, -2, "clearance_dropped");
  if (r.agreement >= 0) {  // search: the learned objects checked against the heights
    set_number(L, "agreement", r.agreement);
    lua_pushboolean(L, r.geometry_fallback);
    lua_setfield(L, -2, "geometry_fallback");
    if (r.geometry_fallback) set_number(L, "segment_height_mm", r.segment_height_m * 1000);
  }
  lua_newtable(L);
  set_number(L, "scene", r.scene_ms);
  set_number(L, "gripper", r.gripper_ms);
  set_number(L, "total", r.total_ms);
  lua_setfield(L, -2, "timing_ms");
  if (r.heatmap.empty())
    lua_pushnil(L);
  else
    push_image(L, r.heatmap);
  // What the search took for objects (the height segmentation's, when it fell back).
  if (r.labels.empty())
    lua_pushnil(L);
  else
    push_image(L, r.labels.clone());
  return 3;
}

int w_SceneAnalysis_occupancy(lua_State* L) {
  const SceneAnalysis& a = check_analysis(L, 1);
  if (a.maps.occupancy.empty()) return 0;
  push_image(L, a.maps.occupancy);
  return 1;
}
int w_SceneAnalysis_separation(lua_State* L) {
  const SceneAnalysis& a = check_analysis(L, 1);
  if (a.maps.separation.empty()) return 0;
  push_image(L, a.maps.separation);
  return 1;
}
int w_SceneAnalysis_prior(lua_State* L) {
  const SceneAnalysis& a = check_analysis(L, 1);
  if (a.maps.prior.empty()) return 0;
  push_image(L, a.maps.prior);
  return 1;
}
int w_SceneAnalysis_instances(lua_State* L) {
  const SceneAnalysis& a = check_analysis(L, 1);
  if (a.instances.empty()) return 0;
  push_image(L, a.instances.clone());
  double n = 0;
  cv::minMaxLoc(a.instances, nullptr, &n);
  lua_pushinteger(L, lua_Integer(n));
  return 2;
}
int w_SceneAnalysis_ms(lua_State* L) {
  const SceneAnalysis& a = check_analysis(L, 1);
  lua_pushnumber(L, a.ms);
  lua_pushnumber(L, a.maps.ms);
  return 2;
}

// The predictors that need LibTorch ("awp", "search" on LibTorch), made by the model plugin
// (wrap_PredictorTorch.cpp), which this loads only then.
std::shared_ptr<Predictor> torch_predictor(lua_State* L, const std::string& method,
                                           const std::string& dir) {
  using Make = int (*)(const char*, const char*, std::shared_ptr<Predictor>*, char*, size_t);
  Make make = nullptr;
  try {
    make = reinterpret_cast<Make>(plugin_symbol("xgrasp_lua_model", "xgrasp_torch_predictor"));
  } catch (const std::exception& e) {
    raise_error(L, "xg.predictor.load: %s", e.what());
  }
  std::shared_ptr<Predictor> out;
  char why[2048] = "";
  if (make(method.c_str(), dir.c_str(), &out, why, sizeof why) != 0) raise_error(L, "%s", why);
  return out;
}

int w_predictor_load(lua_State* L) {
  check_table_arg(L, 1);
  const std::string method = opt_field_string(L, 1, "method", "search");
  const std::string runtime = opt_field_string(L, 1, "runtime", "torch");
  if (runtime != "torch" && runtime != "opencv" && runtime != "auto")
    return raise_error(L, "xg.predictor.load: runtime must be torch, opencv or auto, got '%s'",
                       runtime.c_str());
  auto p = std::make_shared<LuaPredictor>();
  if (method == "truth") {
    const double res_mm = opt_field_number(L, 1, "res_mm", kDefaultMetresPerPixel * 1000);
    if (!(res_mm > 0)) return raise_error(L, "xg.predictor.load: res_mm must be > 0");
    p->predictor = make_truth_predictor(res_mm / 1000);
  } else if (method == "search" || method == "awp") {
    p->model_dir = opt_path_field(L, 1, "model", false);
    if (p->model_dir.empty())
      return raise_error(L, "xg.predictor.load: method '%s' needs model = DIR", method.c_str());
    if (method == "awp" && runtime == "opencv")
      return raise_error(L,
                         "xg.predictor.load: runtime 'opencv' runs the search's scene "
                         "network only; awp needs LibTorch");
    const bool opencv =
        method == "search" &&
        (runtime == "opencv" || (runtime == "auto" && SceneNetCv::available(p->model_dir)));
    if (opencv) {
      catch_except(L, [&] {
        p->predictor = make_search_predictor_cv(p->model_dir);
        return 0;
      });
      p->runtime = "opencv";
    } else {
      p->predictor = torch_predictor(L, method, p->model_dir);
      p->runtime = "torch";
    }
    if (method == "search")
      catch_except(L, [&] {
        p->lift_head = lift_head_of_model(p->model_dir);
        return 0;
      });
  } else {
    return raise_error(L, "xg.predictor.load: unknown method '%s' (search, awp or truth)",
                       method.c_str());
  }
  push_type(L, kPredictorType, std::move(p));
  return 1;
}

const Function predictor_methods[] = {
    {"method", w_Predictor_method, "p:method() -> string\nsearch, truth or awp."},
    {"runtime", w_Predictor_runtime,
     "p:runtime() -> string | nil\nWhat runs the scene network: torch (LibTorch) or opencv "
     "(OpenCV's DNN module, core/infer/scene_net_cv.h); nil for truth."},
    {"mm_per_px", w_Predictor_mm_per_px,
     "p:mm_per_px() -> number\nThe resolution the predictor's scenes and atlases must have."},
    {"analyse", w_Predictor_analyse,
     "p:analyse(scene) -> SceneAnalysis\n"
     "The per-scene work (the scene network and its instances for search, the true masks for "
     "truth, nothing for awp), to pass as predict's `analysis` for every gripper of the scene."},
    {"predict", w_Predictor_predict,
     "p:predict(scene, atlas_or_gripper [, {top_k = 5, analysis = SceneAnalysis, grow_px = 1, "
     "shrink_px = 1, grown_contact = true, stability_margin_mm = 0, stride_px = 2, max_points = "
     "48, angle_window = 2, width_window = 2, "
     "point_window = 1, "
     "min_distance_px = 6, min_angle_deg = 30, collision_threshold = 0.1, fallback_all_points = "
     "true, fallback_in_batches = true, "
     "fallback_no_clearance = true, fallback_budget_points = 480, holes_are_unseen = false, "
     "geometry_check = true, "
     "min_agreement = 0.97, geometry_grow_px = 3, geometry_stability_margin_mm = -1, "
     "object_height_mm = 10, flat_height_mm = 3, segment_height_mm = 5, step_mm = 20, "
     "geometry_min_pixels = 30, support_quantile = 0.9, hold_weight = 0, hold_candidates = 8, "
     "lift_weight = 1, lift_candidates = 5, "
     "threads = 0}]) -> "
     "grasp, heatmap, labels\n"
     "The best grasps for the gripper (an Atlas, or a Gripper whose atlas at the predictor's "
     "resolution comes from the cache). search and truth run the decision rule with the "
     "gripper's atlas at every stride_px-th pixel of every object (max_points > 0 keeps the "
     "highest prior; when none of them has a feasible action, fallback_all_points checks the "
     "others in batches of max_points, highest prior first, up to the first batch with one, or "
     "all at once with fallback_in_batches = false; with the clearance at most "
     "fallback_budget_points candidates, then the same without it, then the rest), R1 against the "
     "objects grown by grow_px, "
     "R2/R3 against them shrunk by "
     "shrink_px and (grown_contact) grown by grow_px, both holding, R3 within 6 mm minus "
     "stability_margin_mm, and rank feasible actions by robustness (the share of feasible actions "
     "within "
     "angle_window angle steps and width_window width steps). Unmeasured regions at least "
     "5 px thick that reach the canvas edge, and everything off the canvas, are obstacles in "
     "every pass and never targets; the other unmeasured pixels (holes) are never a grasp centre "
     "and kept clear of with the clearance (holes_are_unseen = true: obstacles and never targets "
     "too). search checks the "
     "scene network's objects against the measured heights (object_height_mm: above is object, "
     "flat_height_mm: below is flat); when their agreement (IoU) is below min_agreement it "
     "searches on the height segmentation instead (segment_height_mm, split at steps over "
     "step_mm, components of geometry_min_pixels or more), R1 against those objects grown by "
     "geometry_grow_px (negative: grow_px; R3's margin geometry_stability_margin_mm, negative: "
     "stability_margin_mm), and multiplies the scores by the "
     "agreement; both heights rise with the support's own unevenness (the support_quantile of "
     "the heights of the measured pixels clear of objects, plus 2 mm; 0: fixed heights). "
     "Each point's hold_candidates best actions are ranked by score x hold^hold_weight (0: score "
     "alone) "
     "(friction cone, force closure, pad length, pressed depth, gravity torque: "
     "core/search/hold.h); with lift_weight > 0 and a model with a lift confidence "
     "(DIR/hold.json: a logistic head over those features fitted on MuJoCo outcomes, "
     "core/search/lift_head.h) the lift_candidates best distinct grasps are re-ordered by that "
     "rank x lift_confidence^lift_weight. For awp "
     "the options are those of "
     "model:predict (points, heat_blur_px, rank, width_margin, pick, angle_window). grasp = "
     "{method, feasible, "
     "gripper, "
     "point_px = {u, v}, angle_index, angle_deg, width_index, width_mm, score, robustness, "
     "quality, prior, point_feasible, target, lift_confidence (search with DIR/hold.json: the "
     "calibrated probability that the grasp lifts and holds, [0, 1]), hold (search: the hold "
     "score, [0, 1]) and "
     "hold_features = {contacts, nested (fingers in a concave corner), cone (worst tan(angle to "
     "the inward normal) / mu), force_closure, "
     "pad_mm, depth_mm, offset_mm, torque_nm}, pose_world = "
     "{position_m, approach, closing, "
     "orientation_xyzw} (the table frame; docs/guide-your-camera.md), pose_camera (with a camera), "
     "candidates = {top_k distinct grasps, best first}, instances (their count), points_checked, "
     "feasible_points, clearance_dropped, agreement and geometry_fallback (search; with the "
     "fallback, segment_height_mm: the height it segmented at, raised by the support's measured "
     "unevenness), timing_ms = "
     "{scene, gripper, total}}; with feasible = "
     "false there is no "
     "point_px and candidates is empty. heatmap: the prior (search) or GPP heatmap (awp), nil "
     "for truth. labels: the 16-bit instance Image the search ran on (the height "
     "segmentation's on a geometry fallback), nil for awp."},
    {nullptr, nullptr, nullptr}};

const Function analysis_methods[] = {
    {"occupancy", w_SceneAnalysis_occupancy,
     "a:occupancy() -> Image | nil\nThe scene network's object probability (float, [0, 1])."},
    {"separation", w_SceneAnalysis_separation,
     "a:separation() -> Image | nil\nThe probability that a pixel lies where two objects meet."},
    {"prior", w_SceneAnalysis_prior,
     "a:prior() -> Image | nil\nThe grasp-point prior (float, [0, 1])."},
    {"instances", w_SceneAnalysis_instances,
     "a:instances() -> Image, n | nil\nThe instance labels the search runs on (16-bit, 0 = free) "
     "and their count."},
    {"ms", w_SceneAnalysis_ms,
     "a:ms() -> total_ms, network_ms\nWhat the analysis took, and its network pass."},
    {nullptr, nullptr, nullptr}};

// xg.predictor.lift_features(hold_features, fingers, width_index) -> {x1, ..., x12}
int w_predictor_lift_features(lua_State* L) {
  const char* who = "xg.predictor.lift_features";
  check_table_arg(L, 1);
  const int fingers = int(luaL_checkinteger(L, 2));
  const int j = int(luaL_checkinteger(L, 3));
  if (fingers < 2 || fingers > 4)
    return raise_error(L, "%s: fingers must be 2, 3 or 4, got %d", who, fingers);
  if (j < 0 || j >= kNumWidths)
    return raise_error(L, "%s: width index %d is outside 0..%d", who, j, kNumWidths - 1);
  HoldFeatures h;
  h.contacts = opt_field_int(L, 1, "contacts", 0);
  h.nested = opt_field_int(L, 1, "nested", 0);
  h.cone = opt_field_number(L, 1, "cone", 0);
  h.force_closure = opt_field_bool(L, 1, "force_closure", false);
  h.pad_m = opt_field_number(L, 1, "pad_mm", 0) / 1000;
  h.depth_m = opt_field_number(L, 1, "depth_mm", 0) / 1000;
  h.offset_m = opt_field_number(L, 1, "offset_mm", 0) / 1000;
  h.torque_nm = opt_field_number(L, 1, "torque_nm", 0);
  h.score = opt_field_number(L, 1, "score", 0);
  const auto x = lift_features(h, fingers, j);
  lua_createtable(L, kLiftFeatures, 0);
  for (int k = 0; k < kLiftFeatures; ++k) {
    lua_pushnumber(L, x[size_t(k)]);
    lua_rawseti(L, -2, k + 1);
  }
  return 1;
}

// xg.predictor.hold_features(scene, atlas_or_gripper, {{u, v, i, j}, ...}) -> {{...}, ...}
int w_predictor_hold_features(lua_State* L) {
  const char* who = "xg.predictor.hold_features";
  Scene& s = check_scene(L, 1);
  std::shared_ptr<Atlas> holder;
  const Atlas& atlas = atlas_or_gripper_arg(L, 2, s.m_per_px, holder, who);
  luaL_checktype(L, 3, LUA_TTABLE);
  struct Action {
    int u, v, i, j;
  };
  std::vector<Action> actions;
  const lua_Integer n = luaL_len(L, 3);
  for (lua_Integer k = 1; k <= n; ++k) {
    lua_rawgeti(L, 3, k);
    if (!lua_istable(L, -1))
      return raise_error(L, "%s: actions[%d] must be {u, v, i, j}", who, int(k));
    int field[4];
    for (int f = 0; f < 4; ++f) {
      lua_rawgeti(L, -1, f + 1);
      if (!lua_isinteger(L, -1))
        return raise_error(L, "%s: actions[%d] must be {u, v, i, j}, four integers", who, int(k));
      field[f] = int(lua_tointeger(L, -1));
      lua_pop(L, 1);
    }
    lua_pop(L, 1);
    if (field[0] < 0 || field[1] < 0 || field[0] >= s.cols() || field[1] >= s.rows())
      return raise_error(L, "%s: actions[%d]: pixel (%d, %d) is outside the %d x %d scene", who,
                         int(k), field[0], field[1], s.cols(), s.rows());
    if (field[2] < 0 || field[2] >= kNumAngles || field[3] < 0 || field[3] >= kNumWidths)
      return raise_error(L, "%s: actions[%d]: action (%d, %d) is outside 72 angles x 12 widths",
                         who, int(k), field[2], field[3]);
    actions.push_back({field[0], field[1], field[2], field[3]});
  }
  std::vector<HoldFeatures> out;
  catch_except(L, [&] {
    if (!s.has_ground_truth()) fail(who, ": scene '", s.name, "' has no object masks");
    if (std::abs(s.m_per_px - atlas.m_per_px()) > 1e-12)
      fail(who, ": scene at ", s.m_per_px * 1000, " mm/px, atlas at ", atlas.m_per_px() * 1000,
           " mm/px");
    std::vector<std::array<int, 2>> pixels;
    for (const auto& a : actions) pixels.push_back({a.u, a.v});
    const auto targets = assign_targets(s.objects, pixels);
    const HoldGeometry geometry(atlas);
    const HoldScene scene(s.objects, s.height);
    for (size_t k = 0; k < actions.size(); ++k)
      out.push_back(scene.features(geometry, actions[k].u, actions[k].v, targets[k].target,
                                   actions[k].i, actions[k].j));
    return 0;
  });
  lua_createtable(L, int(out.size()), 0);
  for (size_t k = 0; k < out.size(); ++k) {
    push_hold_features(L, out[k], true);
    lua_rawseti(L, -2, lua_Integer(k + 1));
  }
  return 1;
}

const Function functions[] = {
    {"lift_features", w_predictor_lift_features,
     "xg.predictor.lift_features(hold_features, fingers, width_index) -> {x1, ..., x12}\n"
     "The lift confidence's feature vector of one action (core/search/lift_head.h), as the search "
     "computes it: from a hold_features table (contacts, nested, cone, force_closure, pad_mm, "
     "depth_mm, offset_mm, torque_nm, score; missing fields read 0), the gripper's finger count "
     "and the width index. What `xgrasp hold fit` fits the head on. Error for a finger count "
     "other than 2-4 or a width index outside 0-11."},
    {"hold_features", w_predictor_hold_features,
     "xg.predictor.hold_features(scene, atlas_or_gripper, {{u, v, i, j}, ...}) -> {{contacts, "
     "nested, cone, force_closure, pad_mm, depth_mm, offset_mm, torque_nm, score}, ...}\n"
     "The hold score's exact features (core/search/hold.h) of each action (angle index i, width "
     "index j) at pixel (u, v), on the scene's true masks and heights, the target the object the "
     "point belongs to (the nearest), as the search computes them for its candidates: what "
     "`xgrasp hold fit` learns the lift confidence from. Error naming the entry for a pixel or "
     "action out of range, and for a scene without masks or at another resolution."},
    {"load", w_predictor_load,
     "xg.predictor.load{method = 'search', model = DIR, res_mm = 1.5, runtime = 'torch'} -> "
     "Predictor\n"
     "search: the scene network in DIR (kind scene_net) + the exact rule search; awp: the GPP + "
     "AWP model in DIR; truth: the search on the scene's true masks at res_mm (a reference, needs "
     "no model). runtime (search): torch runs the scene network in LibTorch (the fastest per "
     "scene), opencv in OpenCV's DNN module from DIR/inference.bin without loading LibTorch (a "
     "process that predicts once starts in about 0.1 s instead of 0.7 s, and a scene takes about "
     "twice as long), auto opencv where DIR has those weights, else torch. search also reads "
     "DIR/hold.json, the lift confidence its grasps report (when the folder has one). Error "
     "naming the file for a bad model folder."},
    {nullptr, nullptr, nullptr}};

}  // namespace

void open_predictor(lua_State* L) {
  register_type(L, kPredictorType, predictor_methods,
                "A grasp predictor (search, truth or awp) behind one interface.");
  register_type(L, kAnalysisType, analysis_methods,
                "A predictor's per-scene work, reused for every gripper of the scene.");
  register_module(L, "predictor", functions,
                  "Grasp predictors behind one interface: load, meta, train (the scene network).");
}

}  // namespace xg::lua
