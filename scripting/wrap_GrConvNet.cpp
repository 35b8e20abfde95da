// Lua type GrConvNet (the GR-ConvNet-style 2-finger baseline, core/model/grconvnet.h) and module
// xg.grconvnet (load, create, train). Angle and width indices are 0-based, as in Atlas.
#include <cmath>
#include <memory>
#include <string>

#include "core/common/error.h"
#include "core/model/grconvnet.h"
#include "scripting/modules.h"
#include "scripting/runtime.h"
#include "scripting/trainer_options.h"
#include "scripting/wrap_Atlas.h"
#include "scripting/wrap_Image.h"
#include "scripting/wrap_Scene.h"

namespace xg::lua {

namespace {

constexpr const char* kGrConvType = "GrConvNet";
constexpr const char* kGripperType = "Gripper";

GrConvNet& check_net(lua_State* L, int idx) {
  return check_type<GrConvNet>(L, idx, kGrConvType);
}

GrConvPredictOptions predict_options(lua_State* L, int idx) {
  GrConvPredictOptions o;
  o.quality_sigma_px = opt_field_number(L, idx, "quality_sigma_px", o.quality_sigma_px);
  o.angle_sigma_px = opt_field_number(L, idx, "angle_sigma_px", o.angle_sigma_px);
  o.width_sigma_px = opt_field_number(L, idx, "width_sigma_px", o.width_sigma_px);
  o.width_margin = opt_field_int(L, idx, "width_margin", o.width_margin);
  return o;
}

int w_GrConvNet_predict(lua_State* L) {
  const GrConvNet& net = check_net(L, 1);
  const Scene& scene = check_scene(L, 2);
  const Atlas* atlas = test_type<const Atlas>(L, 3, kAtlasType);
  const Gripper* gripper = atlas ? nullptr : test_type<const Gripper>(L, 3, kGripperType);
  if (!atlas && !gripper)
    return raise_error(L, "GrConvNet:predict: argument 3 must be an Atlas or a Gripper, got %s",
                       luaL_typename(L, 3));
  const GrConvPredictOptions o = predict_options(L, 4);
  GrConvGrasp g;
  catch_except(L, [&] {
    g = atlas ? net.predict(scene, *atlas, o) : net.predict(scene, *gripper, o);
    return 0;
  });
  const double width_m = atlas ? atlas->width_m(g.width_index) : gripper->width_m(g.width_index);
  lua_newtable(L);
  lua_createtable(L, 2, 0);
  lua_pushinteger(L, g.u);
  lua_rawseti(L, -2, 1);
  lua_pushinteger(L, g.v);
  lua_rawseti(L, -2, 2);
  lua_setfield(L, -2, "point_px");
  set_int(L, "angle_index", g.angle_index);
  set_number(L, "angle_deg", Atlas::angle_deg(g.angle_index));
  set_number(L, "theta_deg", g.angle_rad * 180 / M_PI);
  set_int(L, "width_index", g.width_index);
  set_number(L, "width_mm", width_m * 1000);
  set_number(L, "predicted_width_mm", g.width_mm);
  set_number(L, "score", g.quality);
  lua_pushstring(L, (atlas ? atlas->gripper_name() : gripper->name()).c_str());
  lua_setfield(L, -2, "gripper");
  lua_newtable(L);
  set_number(L, "net", g.net_ms);
  set_number(L, "total", g.total_ms);
  lua_setfield(L, -2, "timing_ms");
  return 1;
}

int w_GrConvNet_maps(lua_State* L) {
  const GrConvNet& net = check_net(L, 1);
  const Scene& scene = check_scene(L, 2);
  GrConvMaps m;
  catch_except(L, [&] {
    m = net.maps(scene);
    return 0;
  });
  lua_newtable(L);
  push_image(L, m.quality);
  lua_setfield(L, -2, "quality");
  push_image(L, m.cos2);
  lua_setfield(L, -2, "cos2");
  push_image(L, m.sin2);
  lua_setfield(L, -2, "sin2");
  push_image(L, m.width);
  lua_setfield(L, -2, "width");
  cv::Mat angle(m.cos2.size(), CV_32F), width_mm = m.width * net.meta().w_max_mm;
  for (int v = 0; v < angle.rows; ++v)
    for (int u = 0; u < angle.cols; ++u)
      angle.at<float>(v, u) =
          float(grconv_decode_angle(m.cos2.at<float>(v, u), m.sin2.at<float>(v, u)) * 180 / M_PI);
  push_image(L, angle);
  lua_setfield(L, -2, "angle_deg");
  push_image(L, width_mm);
  lua_setfield(L, -2, "width_mm");
  return 1;
}

int w_GrConvNet_meta(lua_State* L) {
  const GrConvNet& net = check_net(L, 1);
  const GrConvMeta& m = net.meta();
  lua_newtable(L);
  lua_pushstring(L, kGrConvKind);
  lua_setfield(L, -2, "kind");
  set_int(L, "version", m.version);
  set_number(L, "mm_per_px", m.m_per_px * 1000);
  set_int(L, "scene_px", m.scene_px);
  lua_pushstring(L, m.training_gripper.c_str());
  lua_setfield(L, -2, "training_gripper");
  set_number(L, "w_min_mm", m.w_min_mm);
  set_number(L, "w_max_mm", m.w_max_mm);
  set_number(L, "seed", double(m.seed));
  lua_pushstring(L, m.notes.c_str());
  lua_setfield(L, -2, "notes");
  set_int(L, "parameters", net.parameter_count());
  return 1;
}

int w_GrConvNet_save(lua_State* L) {
  const GrConvNet& net = check_net(L, 1);
  std::string dir = check_path_arg(L, 2, true);
  return catch_except(L, [&] {
    net.save(dir);
    return 0;
  });
}

int w_grconvnet_load(lua_State* L) {
  std::string dir = check_path_arg(L, 1, false);
  std::shared_ptr<GrConvNet> net;
  catch_except(L, [&] {
    net = std::make_shared<GrConvNet>(GrConvNet::load(dir));
    return 0;
  });
  push_type(L, kGrConvType, std::move(net));
  return 1;
}

int w_grconvnet_create(lua_State* L) {
  GrConvMeta meta;
  meta.seed = opt_field_seed(L, 1, "seed");
  meta.m_per_px = opt_field_number(L, 1, "res_mm", meta.m_per_px * 1000) / 1000;
  meta.scene_px = opt_field_int(L, 1, "scene_px", meta.scene_px);
  meta.w_max_mm = opt_field_number(L, 1, "w_max_mm", meta.w_max_mm);
  meta.training_gripper = opt_field_string(L, 1, "training_gripper", "");
  std::shared_ptr<GrConvNet> net;
  catch_except(L, [&] {
    net = std::make_shared<GrConvNet>(GrConvNet::create(meta));
    return 0;
  });
  push_type(L, kGrConvType, std::move(net));
  return 1;
}

void push_epoch(lua_State* L, const GrConvEpochStats& e) {
  lua_newtable(L);
  set_int(L, "epoch", e.epoch);
  set_number(L, "train", e.train);
  set_number(L, "val", e.val);
  set_number(L, "quality_train", e.quality_train);
  set_number(L, "quality_val", e.quality_val);
  set_number(L, "angle_train", e.angle_train);
  set_number(L, "angle_val", e.angle_val);
  set_number(L, "width_train", e.width_train);
  set_number(L, "width_val", e.width_val);
  set_number(L, "seconds", e.seconds);
}

int w_grconvnet_train(lua_State* L) {
  const char* who = "xg.grconvnet.train";
  GrConvTrainOptions o;
  read_trainer_options(L, 1, who, o);
  o.gripper = opt_field_string(L, 1, "gripper", o.gripper);
  return run_trainer(
      L, who,
      [&](int progress_ref, const auto& on_epoch) {
        o.on_step = [&, progress_ref](const GrConvTrainProgress& pr) {
          call_back(L, progress_ref, who, [&] {
            push_progress(L, pr);
            set_number(L, "loss", pr.loss);
          });
        };
        return train_grconvnet(o, on_epoch);
      },
      [](lua_State* L, const GrConvEpochStats& e) { push_epoch(L, e); });
}

const Function net_methods[] = {
    {"predict", w_GrConvNet_predict,
     "net:predict(scene, atlas_or_gripper [, {width_margin = 0, quality_sigma_px = 2, "
     "angle_sigma_px = 2, width_sigma_px = 1}]) -> grasp\n"
     "The network's grasp for the gripper (an Atlas at the model's resolution, or a Gripper): "
     "the argmax of the Gaussian-smoothed quality map, θ = atan2(sin 2θ, cos 2θ) / 2 at that "
     "point mapped to the nearest of the 72 angle indices, and the predicted width (in mm of the "
     "training gripper) mapped to the gripper's nearest width index, plus width_margin steps. "
     "grasp = {point_px = {u, v}, angle_index, angle_deg, theta_deg (the unrounded θ, -90..90), "
     "width_index, width_mm (W(width_index)), predicted_width_mm, score (smoothed quality at the "
     "point, 0..1), gripper, timing_ms = {net, total}}. The gripper is used for its width range "
     "only: every gripper gets the 2-finger answer."},
    {"maps", w_GrConvNet_maps,
     "net:maps(scene) -> {quality, cos2, sin2, width, angle_deg, width_mm}\n"
     "The network's maps as float Images of scene size: quality (sigmoid, 0..1, not smoothed), "
     "cos2 and sin2 (cos 2θ, sin 2θ heads), width (in units of the training gripper's w_max), "
     "and from them angle_deg (θ, -90..90) and width_mm. Error when the scene's resolution or "
     "size differ from the model's."},
    {"meta", w_GrConvNet_meta,
     "net:meta() -> table\n"
     "{kind = \"grconvnet\", version, mm_per_px, scene_px, training_gripper, w_min_mm, "
     "w_max_mm (the width map's unit), seed, notes, parameters}."},
    {"save", w_GrConvNet_save,
     "net:save(dir)\nWrites dir/model.json and dir/weights.pt atomically."},
    {nullptr, nullptr, nullptr}};

const Function functions[] = {
    {"load", w_grconvnet_load,
     "xg.grconvnet.load(dir) -> GrConvNet\n"
     "Reads a GR-ConvNet folder (model.json with kind \"grconvnet\" + weights.pt); error naming "
     "the file for a missing, truncated or corrupt file, another kind or version."},
    {"create", w_grconvnet_create,
     "xg.grconvnet.create{seed = 0, res_mm = 1.5, scene_px = 224, w_max_mm = 70, "
     "training_gripper = \"\"} -> GrConvNet\n"
     "A network with random weights, for tests and timing. Error unless scene_px is a multiple "
     "of 4, res_mm > 0 and w_max_mm > 0."},
    {"train", w_grconvnet_train,
     "xg.grconvnet.train{data = DIR, out = DIR, gripper = \"2f-v1\", epochs = 10, batch = 4, "
     "lr = 1e-3, val_fraction = 0.1, seed = 0, threads = 1, resume = false, max_scenes = -1, "
     "progress = function(p), epoch = function(e)} -> {epochs}\n"
     "Trains a GR-ConvNet on the labels of one dataset gripper only (smooth-L1 on the quality "
     "at labelled points and far from objects, on cos 2θ, sin 2θ and width at points with a "
     "feasible action; random quarter turns). A checkpoint is written every epoch to "
     "out.checkpoint, resume continues from it; out gets model.json, weights.pt, losses.csv. "
     "threads 0 uses the hardware. progress gets {epoch, epochs, step, steps, validation, "
     "loss}; epoch and the result list get {epoch, train, val, quality_train, quality_val, "
     "angle_train, angle_val, width_train, width_val, seconds}."},
    {nullptr, nullptr, nullptr}};

}  // namespace

void open_grconvnet(lua_State* L) {
  register_type(L, kGrConvType, net_methods,
                "A GR-ConvNet-style grasp network (2-finger baseline): quality, angle and width "
                "maps from the scene alone.");
  register_module(L, "grconvnet", functions,
                  "The GR-ConvNet baseline trained on 2-finger labels: load, create, train.");
}

}  // namespace xg::lua
