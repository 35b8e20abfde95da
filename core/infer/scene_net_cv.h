#pragma once
// SceneNetCv: the search predictor's scene network run through OpenCV's DNN module, without
// LibTorch, from the folded weights a scene network folder keeps beside its LibTorch weights
// (DIR/inference.bin, core/search/scene_net_io.h; SceneNet::save writes it). A process that
// predicts one frame then starts in about 0.1 s instead of the 0.6 s LibTorch takes to load; a
// forward pass takes about twice LibTorch's (12 against 5 ms at 224 x 224 on one core here), so
// long-running work keeps LibTorch (docs/results/robot-loop/). The maps equal SceneNet::maps within
// float rounding (tests/core/infer/test_scene_net_cv.cpp).
#include <memory>
#include <string>

#include "core/scene/scene.h"
#include "core/search/predictor.h"

namespace xg {

class SceneNetCv {
 public:
  // Reads DIR/model.json (an xgrasp model of kind scene_net, format version 1) and the folded
  // weights it records under "inference", checked against their size and checksum. Throws
  // xg::Error naming the file: missing, truncated or corrupt, another kind or version, or a
  // model.json without an "inference" entry (a folder saved before the runtime existed:
  // xg.predictor.write_inference adds one).
  static std::shared_ptr<const SceneNetCv> load(const std::string& dir);
  // Whether DIR/model.json records folded weights (it is not read further).
  static bool available(const std::string& dir);

  double m_per_px() const { return m_per_px_; }
  // The three maps, for a scene of any size from kMinScenePx to kMaxScenePx a side (padded to
  // the network's stride and cropped back, as SceneNet::maps does). Throws when the scene's
  // resolution differs from the model's or its size is out of range. Thread-safe: calls take
  // turns on the one network.
  SceneMaps maps(const Scene& scene) const;

  ~SceneNetCv();
  struct Impl;

 private:
  SceneNetCv() = default;
  double m_per_px_ = 0;
  std::unique_ptr<Impl> impl_;
};

// "search" over the OpenCV runtime of the scene network in DIR.
std::shared_ptr<Predictor> make_search_predictor_cv(const std::string& dir);

}  // namespace xg
