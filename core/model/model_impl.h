#pragma once
// GraspModel::Impl: the torch side of the model, shared by model.cpp and the trainer.
#include <map>
#include <mutex>

#include "core/model/aligned_awp.h"
#include "core/model/model.h"
#include "core/model/networks.h"

namespace xg {

struct GraspModel::Impl {
  ModelMeta meta;
  nets::Gpp gpp{nullptr};
  nets::Awp awp{nullptr};                // the additive AWP or the one with the overlap term
  aligned::AlignedAwp aligned{nullptr};  // or the aligned AWP (meta.awp_aligned)
  // Gripper features per atlas (content hash + resolution), computed once for both networks.
  struct GripperFeatures {
    nets::AwpFeatures awp;           // map (12, 32, 6, 6); empty for the aligned AWP
    std::vector<torch::Tensor> gpp;  // the GPP gripper branch, per scale
    std::shared_ptr<const aligned::GripperIndex> index;  // the aligned AWP's atlas index
  };
  // The AWP's parameters, whichever kind it is.
  torch::nn::Module& awp_module() const;
  mutable std::mutex cache_mutex;
  mutable std::map<std::pair<uint64_t, int64_t>, GripperFeatures> gripper_cache;

  torch::Tensor angle_grid;  // (72, 41, 41, 2): each angle's turned crop, grid_sample coordinates

  GripperFeatures gripper_features(const Atlas& atlas) const;
  // GPP logits (1, 1, rows, cols) with the cached gripper branch.
  torch::Tensor gpp_logits(const Scene& scene, const Atlas& atlas) const;
  // The scene at (u, v) as each listed angle sees it: map (angles, 32, 6, 6), and with the
  // overlap term the stem features (angles, 8, 41, 41).
  nets::AwpFeatures scene_features(const Scene& scene, int u, int v,
                                   const std::vector<int64_t>& angles) const;
  void check(const Scene& scene, const Atlas& atlas, const char* what) const;
  // The aligned AWP: the scene's maps (1, 1 + D, rows, cols), once per scene, and the 864
  // embeddings at a point from them.
  torch::Tensor aligned_maps(const Scene& scene) const;
  AwpOutput aligned_at(const torch::Tensor& maps, int u, int v, const Atlas& atlas) const;
  // Embeddings (864, 128) as an AwpOutput: with distances and ranking once there is a prototype.
  AwpOutput ranked(const torch::Tensor& embeddings) const;
};

// CHW float vectors as tensors (N, C, H, W).
torch::Tensor to_tensor(const std::vector<float>& data, int64_t n, int64_t c, int64_t h, int64_t w);

}  // namespace xg
