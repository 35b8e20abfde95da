// Lua type Model (GPP + AWP with their metadata) and module xg.model (load, create, train). Actions
// are 0-based, as in Atlas: action a = angle_index * 12 + width_index.
#include <cmath>
#include <memory>
#include <string>

#include "core/common/error.h"
#include "core/common/search_paths.h"
#include "core/dataset/dataset.h"
#include "core/model/model.h"
#include "core/model/trainer.h"
#include "loader/gripper_loader.h"
#include "scripting/modules.h"
#include "scripting/runtime.h"
#include "scripting/trainer_options.h"
#include "scripting/wrap_Atlas.h"
#include "scripting/wrap_Image.h"
#include "scripting/wrap_Scene.h"
#include "scripting/wrap_Tensor.h"

namespace xg::lua {

namespace {

constexpr const char* kModelType = "Model";

GraspModel& check_model(lua_State* L, int idx) {
  return check_type<GraspModel>(L, idx, kModelType);
}

// The atlas for argument idx: an Atlas, or a Gripper's atlas at the model's resolution.
const Atlas& atlas_arg(lua_State* L, int idx, const GraspModel& model,
                       std::shared_ptr<Atlas>& holder, const char* fn) {
  return atlas_or_gripper_arg(L, idx, model.meta().m_per_px, holder,
                              (std::string("Model:") + fn).c_str());
}

// The grasp point arguments (u, v) at idx, idx + 1, checked against the scene.
std::pair<int, int> point_arg(lua_State* L, int idx, const Scene& scene, const char* fn) {
  const std::string who = std::string("Model:") + fn;
  return check_pixel_args(L, idx, who.c_str(), scene.cols(), scene.rows());
}

void push_candidate(lua_State* L, const GraspCandidate& c, const Atlas& atlas) {
  lua_newtable(L);
  lua_createtable(L, 2, 0);
  lua_pushinteger(L, c.u);
  lua_rawseti(L, -2, 1);
  lua_pushinteger(L, c.v);
  lua_rawseti(L, -2, 2);
  lua_setfield(L, -2, "point_px");
  set_int(L, "angle_index", c.angle_index);
  set_number(L, "angle_deg", Atlas::angle_deg(c.angle_index));
  set_int(L, "width_index", c.width_index);
  set_int(L, "awp_width_index", c.awp_width_index);
  set_number(L, "width_mm", atlas.width_m(c.width_index) * 1000);
  set_number(L, "score", c.score);
  set_number(L, "heat", c.heat);
  set_number(L, "distance", c.distance);
}

int w_Model_predict(lua_State* L) {
  const GraspModel& m = check_model(L, 1);
  const Scene& scene = check_scene(L, 2);
  std::shared_ptr<Atlas> holder;
  const Atlas& atlas = atlas_arg(L, 3, m, holder, "predict");
  PredictOptions o;
  o.top_k = opt_field_int(L, 4, "top_k", o.top_k);
  o.points = opt_field_int(L, 4, "points", o.points);
  o.peak_spacing_px = opt_field_number(L, 4, "peak_spacing_px", o.peak_spacing_px);
  o.heat_blur_px = opt_field_int(L, 4, "heat_blur_px", o.heat_blur_px);
  o.rank = opt_field_string(L, 4, "rank", o.rank);
  o.width_margin = opt_field_int(L, 4, "width_margin", o.width_margin);
  o.pick = opt_field_string(L, 4, "pick", o.pick);
  o.angle_window = opt_field_int(L, 4, "angle_window", o.angle_window);
  Prediction p;
  catch_except(L, [&] {
    p = m.predict(scene, atlas, o);
    return 0;
  });
  const GraspCandidate& best = p.candidates.front();
  push_candidate(L, best, atlas);
  lua_pushstring(L, atlas.gripper_name().c_str());
  lua_setfield(L, -2, "gripper");
  lua_newtable(L);
  set_number(L, "gpp", p.gpp_ms);
  set_number(L, "awp", p.awp_ms);
  set_number(L, "total", p.total_ms);
  lua_setfield(L, -2, "timing_ms");
  lua_createtable(L, int(p.candidates.size()), 0);
  for (size_t k = 0; k < p.candidates.size(); ++k) {
    push_candidate(L, p.candidates[k], atlas);
    lua_rawseti(L, -2, lua_Integer(k + 1));
  }
  lua_setfield(L, -2, "candidates");
  const GraspPose world =
      grasp_pose_world(scene, best.u, best.v, Atlas::angle_deg(best.angle_index) * M_PI / 180);
  push_pose(L, world);
  lua_setfield(L, -2, "pose_world");
  if (scene.camera) {
    push_pose(L, transform_pose(scene.world_from_camera.inverse(), world));
    lua_setfield(L, -2, "pose_camera");
  }
  push_image(L, p.heatmap);
  return 2;
}

int w_Model_heatmap(lua_State* L) {
  const GraspModel& m = check_model(L, 1);
  const Scene& scene = check_scene(L, 2);
  std::shared_ptr<Atlas> holder;
  const Atlas& atlas = atlas_arg(L, 3, m, holder, "heatmap");
  cv::Mat heat;
  catch_except(L, [&] {
    heat = m.heatmap(scene, atlas);
    return 0;
  });
  push_image(L, heat);
  return 1;
}

int w_Model_embeddings(lua_State* L) {
  const GraspModel& m = check_model(L, 1);
  const Scene& scene = check_scene(L, 2);
  // The point as two integers (u, v) or as one table {u, v} (e.g. a grasp's point_px).
  if (lua_istable(L, 3)) {  // stack: model, scene, {u, v}, gripper -> model, scene, u, v, gripper
    lua_rawgeti(L, 3, 1);
    lua_rawgeti(L, 3, 2);
    lua_replace(L, 3);
    lua_insert(L, 3);
  }
  // Not a structured binding: the lambda below captures u and v, which clang before 16 refuses.
  const std::pair<int, int> point = point_arg(L, 3, scene, "embeddings");
  const int u = point.first, v = point.second;
  std::shared_ptr<Atlas> holder;
  const Atlas& atlas = atlas_arg(L, 5, m, holder, "embeddings");
  AwpOutput out;
  catch_except(L, [&] {
    out = m.awp(scene, u, v, atlas);
    return 0;
  });
  push_tensor(L, kNumActions, kEmbeddingDim, std::move(out.embeddings));
  lua_createtable(L, int(out.ranking.size()), 0);
  for (size_t k = 0; k < out.ranking.size(); ++k) {
    lua_pushinteger(L, out.ranking[k]);
    lua_rawseti(L, -2, lua_Integer(k + 1));
  }
  if (out.distance.empty()) {
    lua_pushnil(L);
  } else {
    push_tensor(L, kNumActions, 1, std::move(out.distance));
  }
  return 3;
}

int w_Model_meta(lua_State* L) {
  const GraspModel& m = check_model(L, 1);
  const ModelMeta& meta = m.meta();
  lua_newtable(L);
  set_int(L, "version", meta.version);
  set_number(L, "mm_per_px", meta.m_per_px * 1000);
  set_int(L, "scene_px", meta.scene_px);
  set_int(L, "awp_crop_px", meta.crop_px);
  set_int(L, "awp_downsample", meta.downsample);
  set_int(L, "embedding", meta.embedding);
  lua_createtable(L, int(meta.training_grippers.size()), 0);
  for (size_t k = 0; k < meta.training_grippers.size(); ++k) {
    lua_pushstring(L, meta.training_grippers[k].c_str());
    lua_rawseti(L, -2, lua_Integer(k + 1));
  }
  lua_setfield(L, -2, "training_grippers");
  set_number(L, "seed", double(meta.seed));
  lua_pushstring(L, meta.notes.c_str());
  lua_setfield(L, -2, "notes");
  lua_pushstring(L, meta.gripper_channels.c_str());
  lua_setfield(L, -2, "gripper_channels");
  lua_pushboolean(L, meta.awp_overlap);
  lua_setfield(L, -2, "awp_overlap");
  lua_pushstring(L, awp_fusion_name(meta));
  lua_setfield(L, -2, "awp_fusion");
  lua_pushboolean(L, !meta.prototype.empty());
  lua_setfield(L, -2, "trained");
  auto [gpp, awp] = m.parameter_counts();
  lua_newtable(L);
  set_int(L, "gpp", gpp);
  set_int(L, "awp", awp);
  lua_setfield(L, -2, "parameters");
  return 1;
}

int w_Model_save(lua_State* L) {
  const GraspModel& m = check_model(L, 1);
  std::string dir = check_path_arg(L, 2, true);
  return catch_except(L, [&] {
    m.save(dir);
    return 0;
  });
}

int w_Model_set_notes(lua_State* L) {
  check_model(L, 1).meta().notes = check_string_arg(L, 2);
  return 0;
}

int w_model_load(lua_State* L) {
  std::string dir = check_path_arg(L, 1, false);
  std::shared_ptr<GraspModel> m;
  catch_except(L, [&] {
    m = std::make_shared<GraspModel>(GraspModel::load(dir));
    return 0;
  });
  push_type(L, kModelType, std::move(m));
  return 1;
}

int w_model_create(lua_State* L) {
  ModelMeta meta;
  meta.seed = opt_field_seed(L, 1, "seed");
  meta.m_per_px = opt_field_number(L, 1, "res_mm", meta.m_per_px * 1000) / 1000;
  meta.scene_px = opt_field_int(L, 1, "scene_px", meta.scene_px);
  if (!(meta.m_per_px > 0) || meta.scene_px < 32)
    return raise_error(L, "xg.model.create: res_mm must be > 0 and scene_px >= 32");
  std::shared_ptr<GraspModel> m;
  catch_except(L, [&] {
    m = std::make_shared<GraspModel>(GraspModel::create(meta));
    return 0;
  });
  push_type(L, kModelType, std::move(m));
  return 1;
}

void push_epoch(lua_State* L, const EpochStats& e) {
  lua_newtable(L);
  set_int(L, "epoch", e.epoch);
  set_number(L, "gpp_train", e.gpp_train);
  set_number(L, "gpp_val", e.gpp_val);
  set_number(L, "awp_train", e.awp_train);
  set_number(L, "awp_val", e.awp_val);
  set_number(L, "awp_val_hit", e.awp_val_hit);
  set_number(L, "seconds", e.seconds);
}

int w_model_train(lua_State* L) {
  const char* who = "xg.model.train";
  TrainOptions o;
  read_trainer_options(L, 1, who, o);
  o.margin = opt_field_number(L, 1, "margin", o.margin);
  o.points_per_scene = opt_field_int(L, 1, "points_per_scene", o.points_per_scene);
  o.labels = opt_field_string(L, 1, "labels", o.labels);
  o.gripper_channels = opt_field_string(L, 1, "gripper_channels", o.gripper_channels);
  o.awp_aligned = opt_field_bool(L, 1, "awp_aligned", o.awp_aligned);
  // The aligned AWP's own loss unless another is asked for.
  o.awp_loss = opt_field_string(L, 1, "awp_loss", o.awp_aligned ? "listwise" : o.awp_loss);
  o.camera_views = opt_field_number(L, 1, "camera_views", o.camera_views);
  o.awp_overlap = opt_field_bool(L, 1, "awp_overlap", o.awp_overlap);
  o.listwise_temperature = opt_field_number(L, 1, "listwise_temperature", o.listwise_temperature);
  lua_getfield(L, 1, "grippers");
  if (lua_istable(L, -1)) {
    for (lua_Integer k = 1;; ++k) {
      lua_rawgeti(L, -1, k);
      if (lua_isnil(L, -1)) {
        lua_pop(L, 1);
        break;
      }
      if (!lua_isstring(L, -1))
        return raise_error(L, "xg.model.train: grippers[%d] must be a gripper name", int(k));
      o.grippers.push_back(lua_tostring(L, -1));
      lua_pop(L, 1);
    }
  } else if (!lua_isnil(L, -1)) {
    return raise_error(L, "xg.model.train: 'grippers' must be a list of gripper names");
  }
  lua_pop(L, 1);
  const std::string home = home_dir(L);
  std::vector<std::shared_ptr<Atlas>> atlases;
  return run_trainer(
      L, who,
      [&](int progress_ref, const auto& on_epoch) {
        DatasetParams p = read_dataset_params(o.data_dir);
        std::map<std::string, const Atlas*> by_name;
        for (const auto& dg : p.grippers) {
          GripperPtr g = load_gripper(resolve_gripper_file(dg.name, home), home);
          if (g->content_hash() != dg.hash)
            fail("xg.model.train: gripper '", dg.name, "' has changed since '", o.data_dir,
                 "' was labelled; relabel the dataset");
          AtlasOptions ao;
          ao.m_per_px = p.m_per_px;
          atlases.push_back(std::make_shared<Atlas>(Atlas::cached(*g, ao, cache_dir() + "/atlas")));
          by_name[dg.name] = atlases.back().get();
        }
        o.on_step = [&, progress_ref](const TrainProgress& pr) {
          call_back(L, progress_ref, who, [&] {
            push_progress(L, pr);
            set_number(L, "gpp_loss", pr.gpp_loss);
            set_number(L, "awp_loss", pr.awp_loss);
          });
        };
        return train_model(o, by_name, on_epoch);
      },
      [](lua_State* L, const EpochStats& e) { push_epoch(L, e); });
}

const Function model_methods[] = {
    {"predict", w_Model_predict,
     "model:predict(scene, atlas_or_gripper [, {top_k = 5, points = 4, peak_spacing_px = 8, "
     "heat_blur_px = 2, rank = 'distance', width_margin = 1, pick = 'window', angle_window = 1}]) "
     "-> grasp, heatmap\n"
     "The best grasp for the gripper (an Atlas, or a Gripper whose atlas at the model's "
     "resolution comes from the cache): the AWP runs at the `points` best peaks, at "
     "least peak_spacing_px apart, of the GPP heatmap averaged over a (2 heat_blur_px + 1)^2 box; "
     "rank 'distance' takes the point and action nearest the prototype (ties: the higher score), "
     "'score' the highest heat * (1 - distance / 4). width_margin widens the action nearest the "
     "prototype by "
     "that many steps. pick 'window' keeps that width and takes the angle whose neighbourhood "
     "(angle_window steps either side, the widths up to the widened one) is nearest the "
     "prototype on average; 'nearest' keeps the nearest action's angle (the paper's rule). grasp = "
     "{point_px = {u, v}, angle_index, angle_deg, width_index, "
     "awp_width_index, width_mm, score, heat, distance, gripper, timing_ms = {gpp, awp, total}, "
     "candidates = {top_k of the same, best first}, pose_world = {position_m, approach, "
     "closing, orientation_xyzw}, pose_camera (when the scene has a camera)}; heatmap is the "
     "float GPP Image. "
     "Needs a trained model (docs/model.md)."},
    {"heatmap", w_Model_heatmap,
     "model:heatmap(scene, atlas_or_gripper) -> Image\n"
     "The GPP heatmap for the gripper: float in [0, 1], scene size."},
    {"embeddings", w_Model_embeddings,
     "model:embeddings(scene, u, v | {u, v}, atlas_or_gripper) -> Tensor, ranking, distances\n"
     "The AWP's 864 x 128 action embeddings at pixel (u, v), row a = i * 12 + j (0-based); "
     "ranking lists the 864 actions nearest the prototype first and distances (864 x 1 Tensor) "
     "their squared distances; both empty/nil for an untrained model. Error for a point outside "
     "the scene."},
    {"meta", w_Model_meta,
     "model:meta() -> table\n"
     "The model's metadata: {version, mm_per_px, scene_px, awp_crop_px, awp_downsample, "
     "embedding, training_grippers = {names}, seed, notes, gripper_channels, awp_overlap, "
     "awp_fusion (add, overlap or aligned), trained "
     "(has a "
     "prototype), "
     "parameters = {gpp, awp}}."},
    {"save", w_Model_save, "model:save(dir)\nWrites dir/model.json and dir/weights.pt atomically."},
    {"set_notes", w_Model_set_notes,
     "model:set_notes(text)\nSets the free-text notes saved with the metadata."},
    {nullptr, nullptr, nullptr}};
const Function functions[] = {
    {"load", w_model_load,
     "xg.model.load(dir) -> Model\n"
     "Reads a model folder (model.json + weights.pt); error naming the file when the metadata "
     "or checksums do not match."},
    {"create", w_model_create,
     "xg.model.create{seed = 0, res_mm = 1.5, scene_px = 224} -> Model\n"
     "A model with random weights and no prototype, for tests and timing (predict needs a "
     "trained one). Error unless res_mm > 0 and scene_px >= 32."},
    {"train", w_model_train,
     "xg.model.train{data = DIR, out = DIR, epochs = 10, lr = 1e-3, margin = 0.5, "
     "points_per_scene = 8, val_fraction = 0.1, seed = 0, threads = 0, resume = false, "
     "max_scenes = -1, grippers = {names}, labels = 'relabelled', gripper_channels = 'both', "
     "awp_loss = 'triplet', camera_views = 0, awp_overlap = true, awp_aligned = false, "
     "listwise_temperature = 0.05, progress = function(p), "
     "epoch = function(e)} -> "
     "{epochs}\n"
     "Trains GPP and AWP on the dataset in data and writes the model to out (checkpoint each "
     "epoch; resume continues from it). margin is the triplet margin, points_per_scene the AWP "
     "training points per scene and gripper (one triplet at each; all 864 actions at each for "
     "triplet-all), max_scenes < 0 uses all complete scenes, threads 0 the "
     "hardware. The ablation options: grippers, the dataset grippers trained on (default all); "
     "labels 'base' keeps one annotated grasp per point instead of every feasible action; "
     "gripper_channels 'mask' or 'path' zeroes the other channel (recorded in the model); "
     "awp_loss 'triplet-all' (the triplet terms over every action at a point), 'contrastive' "
     "(pairwise) or 'regression' (MSE of q) instead of the sampled triplets. camera_views is "
     "the share of training steps on the scene rebuilt from its noisy camera frame (the dataset "
     "needs camera views). awp_overlap false leaves out the AWP's overlap term (the scene "
     "times the mask and the path, averaged per cell of the crop; recorded in the model). "
     "awp_aligned true trains the aligned AWP instead (scene maps at 1.5 mm times the mask and "
     "each finger's path, summed exactly per action; docs/model.md), by default with awp_loss "
     "'listwise' "
     "(the softmax over all 864 distances to the prototype, at temperature "
     "listwise_temperature; triplet, contrastive and regression also train it, triplet-all "
     "does not). "
     "progress gets {epoch, epochs, step, steps, validation, gpp_loss, awp_loss}; "
     "epoch and the result list get {epoch, gpp_train, gpp_val, awp_train, awp_val, awp_val_hit, "
     "seconds}; awp_val_hit is the share of validation points whose action nearest the "
     "prototype is feasible (-1 without validation). "
     "The dataset's grippers are loaded by name; one whose definition changed since labelling "
     "is an error."},
    {nullptr, nullptr, nullptr}};

}  // namespace

void open_model(lua_State* L) {
  register_type(L, kModelType, model_methods,
                "A grasp model: GPP (where) + AWP (angle and width) with its metadata.");
  register_module(L, "model", functions, "Grasp models: load, create, train.");
}

}  // namespace xg::lua
