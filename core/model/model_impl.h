#pragma once
// GraspModel::Impl: the torch side of the model, shared by model.cpp and the trainer.
#include <map>
#include <mutex>

#include "core/model/model.h"
#include "core/model/networks.h"

namespace xg {

struct GraspModel::Impl {
  ModelMeta meta;
  nets::Gpp gpp;
  nets::Awp awp;
  // Gripper features per atlas (content hash + resolution), computed once.
  mutable std::mutex cache_mutex;
  mutable std::map<std::pair<uint64_t, int64_t>, torch::Tensor> gripper_cache;

  torch::Tensor angle_grid;  // (72, 5, 5, 2): each angle's turned grid, grid_sample coordinates

  torch::Tensor gripper_features(const Atlas& atlas) const;
  // The scene at (u, v) as each listed angle sees it: (angles, 32, 5, 5).
  torch::Tensor scene_features(const Scene& scene, int u, int v,
                               const std::vector<int64_t>& angles) const;
  void check(const Scene& scene, const Atlas& atlas, const char* what) const;
};

// CHW float vectors as tensors (N, C, H, W).
torch::Tensor to_tensor(const std::vector<float>& data, int64_t n, int64_t c, int64_t h, int64_t w);

}  // namespace xg
