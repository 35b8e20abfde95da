#pragma once
// The aligned AWP (ModelMeta::awp_fusion "aligned", model format 3; docs/model.md, "The aligned
// AWP"). Private to core/model: include only from its .cpp files and its tests.
//
// The scene and the gripper image G(a) meet at the input, pixel by pixel at the atlas's own
// resolution (1.5 mm, where the decision rule flips), for every action and every finger:
//   - A scene network (no batch statistics: plain convolutions with biases) turns the whole
//     scene into per-pixel maps once: an object logit o and a D-dimensional instance code z.
//     occ = sigmoid(o); at a grasp point c, tgt(x) = occ(x) * exp(-|z(x) - z(c)|^2), "x is on the
//     object under the point". Both have their own supervision in training (the object masks).
//   - For action a = (i, j) the products of these maps with the atlas images are summed exactly
//     over the image's pixels: occ and tgt over the mask M(a); occ and tgt over each finger's path;
//     tgt, tgt * dx and tgt * dy over the union path (dx, dy: offsets from the grasp point in units
//     of the R3 tolerance). Each is a channel-wise product of the scene crop with one channel of
//     G(a), which is what fusing them on channels at the input and summing over the crop gives
//     for its first layer. The images are sparse: the sums are gathers over their pixels, paths
//     through their increments from width j - 1 to j (a cumulative sum over j).
//   - Per action, 10 numbers (collision, the weakest/mean/strongest finger contact, the contact
//     centroid's offset, the width, the finger count) go through a small MLP to a 128-d unit
//     embedding. The chosen action is the one nearest the prototype, as for the other AWPs.
// The gripper enters only through its atlas, so a quarter turn of scene and atlas together (angle
// i -> i + 18) gives the same features exactly.
#include <torch/torch.h>

#include "core/gripper/atlas.h"
#include "core/model/model.h"
#include "core/scene/scene.h"

namespace xg::aligned {

inline constexpr int kInstanceDim = 8;        // D: channels of the instance code z
inline constexpr int kMaxFingers = 4;         // finger paths kept per action
inline constexpr int kFeatureCount = 10;      // per-action inputs of the head
inline constexpr int kSceneChannels = 5;      // B, G, R / 255, height / 1 cm (<= 20), valid
inline constexpr double kHeightUnitM = 0.01;  // a 3 mm object reads 0.3

// Scene pixels as the aligned scene network reads them (CHW, kSceneChannels planes).
std::vector<float> scene_channels(const Scene& scene);

// The atlas as index lists into its size() x size() image (pixel y * size + x), built once per
// gripper. Segments: masks by action a = i * 12 + j; path increments by action, per finger
// (row a * kMaxFingers + k) and for the union (with dx, dy weights).
struct GripperIndex {
  int size = 0, fingers = 0;
  torch::Tensor mask_pixel, mask_action;
  torch::Tensor finger_pixel, finger_row;
  torch::Tensor union_pixel, union_action, union_dx, union_dy;
  // Pixels in all: a measure of the gathers' cost.
  int64_t entries() const;
};
GripperIndex gripper_index(const Atlas& atlas);

// Per-action sums, exactly as GripperIndex defines them, from occ and tgt on the atlas's pixel
// grid (each (size, size)): (864, 2) mask sums [occ, tgt], (864, fingers, 2) finger path sums
// [occ, tgt], (864, 3) union path sums [tgt, tgt dx, tgt dy].
struct ActionSums {
  torch::Tensor mask, finger, path;
};
ActionSums action_sums(const torch::Tensor& occ, const torch::Tensor& tgt, const GripperIndex& g);
// The head's inputs (864, kFeatureCount) from the sums. `channels` "mask" or "path" zeroes the
// inputs that come from the other channel of G(a) (Table 5's ablation), "both" keeps all.
torch::Tensor action_features(const ActionSums& s, int fingers,
                              const std::string& channels = "both");

struct AlignedAwpImpl : torch::nn::Module {
  AlignedAwpImpl();
  // Scene (1, kSceneChannels, H, W) -> (1, 1 + kInstanceDim, H, W): o, then z.
  torch::Tensor scene_maps(const torch::Tensor& scene);
  // occ and tgt (size, size) around pixel (u, v) of maps (1, 1 + D, H, W); zero outside the scene.
  std::pair<torch::Tensor, torch::Tensor> around(const torch::Tensor& maps, int u, int v,
                                                 int size) const;
  // All 864 embeddings (864, 128) at (u, v), row i * 12 + j (channels: as action_features).
  torch::Tensor embed(const torch::Tensor& maps, int u, int v, const GripperIndex& g,
                      const std::string& channels = "both");
  torch::Tensor head(const torch::Tensor& features);
  torch::nn::Conv2d c1{nullptr}, c2{nullptr}, c3{nullptr}, f1{nullptr}, f2{nullptr};
  torch::nn::Conv2d l1{nullptr}, l2{nullptr}, l3{nullptr};
};
TORCH_MODULE(AlignedAwp);

}  // namespace xg::aligned
