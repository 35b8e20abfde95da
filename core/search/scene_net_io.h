#pragma once
// What the search predictor's scene network reads and what its inference runs on, without
// LibTorch (the network itself: core/model/scene_net.h; its OpenCV runtime:
// core/infer/scene_net_cv.h): its input channels, the padding of a scene to the network's
// stride, and the file of its folded weights.
//
// The folded weights (DIR/inference.bin, recorded in DIR/model.json as "inference": {file,
// bytes, fnv1a64}) are the network as inference runs it: every convolution with its batch norm
// folded in (w' = w g / sqrt(var + eps), b' = beta - mean g / sqrt(var + eps)), in the order
// kSceneNetLayers names them. Little-endian:
//   "XGSNFOLD" (8 bytes), uint32 format version (1), uint32 tensor count, then per tensor:
//   uint32 name length, the name, uint32 rank, int32 dims[rank], float32 values (row-major).
#include <opencv2/core.hpp>

#include <array>
#include <string>
#include <vector>

#include "core/scene/scene.h"
#include "core/search/predictor.h"

namespace xg {

// The network's input (5 channels at scene size): B, G, R / 255, height / 0.1 m (0 where
// unknown) and the validity mask (1 where the height is measured).
inline constexpr int kSceneNetInputChannels = 5;
// The network halves its input five times and doubles it back: scenes run padded to multiples
// of this.
inline constexpr int kSceneNetStride = 32;
inline constexpr int kMinScenePx = 32, kMaxScenePx = 4096;  // the scene sides it takes

// Throws xg::Error (naming `fn` and both values) when the scene's resolution is not the
// network's m_per_px or a side is outside kMinScenePx..kMaxScenePx.
void check_network_scene(const Scene& scene, double m_per_px, const char* fn);

// The input channels of a scene (CHW, 5 x rows x cols).
std::vector<float> scene_net_channels(const Scene& scene);

// A scene whose sides are not multiples of kSceneNetStride, padded on the right and at the
// bottom with unmeasured pixels (the network's own "no data": colour, height and validity 0);
// the maps of the padded scene are cropped back with crop_maps.
bool needs_network_padding(const Scene& scene);
Scene network_padded(const Scene& scene);
SceneMaps crop_maps(SceneMaps maps, int rows, int cols);

// The network's layers, in the file's order: each a convolution (3 x 3 with padding 1, or
// 1 x 1), "<name>.weight" (out, in, k, k) and "<name>.bias" (out).
struct SceneNetLayer {
  const char* name;
  int in, out, kernel, stride;
};
inline constexpr std::array<SceneNetLayer, 12> kSceneNetLayers = {{
    {"e0", kSceneNetInputChannels, 16, 3, 1},
    {"e1", 16, 32, 3, 2},
    {"e2", 32, 48, 3, 2},
    {"e3", 48, 64, 3, 2},
    {"e4", 64, 64, 3, 2},
    {"d3", 64 + 64, 64, 3, 1},
    {"d2", 64 + 48, 48, 3, 1},
    {"d1", 48 + 32, 24, 3, 1},
    {"d0", 24 + 16, 16, 3, 1},
    {"reduce", 16, 8, 1, 1},
    {"refine", 8 + kSceneNetInputChannels, 8, 3, 1},
    {"out", 8, 3, 1, 1},
}};

struct FoldedTensor {
  std::string name;
  std::vector<int> shape;
  std::vector<float> values;  // row-major, the product of shape
};

inline constexpr const char* kSceneNetInferenceFile = "inference.bin";

// The file's bytes for `tensors`. Throws xg::Error when a tensor's values do not fill its shape.
std::string encode_folded(const std::vector<FoldedTensor>& tensors);
// The tensors of a file's bytes, checked against kSceneNetLayers (every weight and bias, in
// order, with its shape). Throws xg::Error naming `path` for a bad magic, version, size or
// layer.
std::vector<FoldedTensor> decode_folded(const std::string& bytes, const std::string& path);

}  // namespace xg
