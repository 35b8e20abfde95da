// The scene network's input and folded weights without LibTorch (core/search/scene_net_io.h).
#include "core/search/scene_net_io.h"

#include <cmath>
#include <cstdint>
#include <cstring>

#include "core/common/error.h"

namespace xg {

void check_network_scene(const Scene& scene, double m_per_px, const char* fn) {
  if (std::abs(scene.m_per_px - m_per_px) > 1e-12)
    fail(fn, ": scene resolution ", scene.m_per_px * 1000, " mm/px does not match the model's ",
         m_per_px * 1000, " mm/px");
  if (scene.rows() < kMinScenePx || scene.cols() < kMinScenePx || scene.rows() > kMaxScenePx ||
      scene.cols() > kMaxScenePx)
    fail(fn, ": scene is ", scene.cols(), " x ", scene.rows(), " px, the model takes ", kMinScenePx,
         " to ", kMaxScenePx, " px a side");
}

std::vector<float> scene_net_channels(const Scene& scene) {
  scene.validate("scene_net_channels");
  const int rows = scene.rows(), cols = scene.cols();
  const size_t plane = size_t(rows) * cols;
  std::vector<float> out(kSceneNetInputChannels * plane);
  for (int v = 0; v < rows; ++v) {
    const cv::Vec3b* rgb = scene.rgb.ptr<cv::Vec3b>(v);
    const float* h = scene.height.ptr<float>(v);
    const uint8_t* ok = scene.valid.ptr<uint8_t>(v);
    for (int u = 0; u < cols; ++u) {
      const size_t k = size_t(v) * cols + u;
      for (int c = 0; c < 3; ++c) out[c * plane + k] = rgb[u][c] / 255.f;
      const bool valid = ok[u] && std::isfinite(h[u]);
      out[3 * plane + k] = valid ? h[u] / 0.1f : 0.f;
      out[4 * plane + k] = valid ? 1.f : 0.f;
    }
  }
  return out;
}

namespace {

int round_up(int n, int k) {
  return (n + k - 1) / k * k;
}

}  // namespace

bool needs_network_padding(const Scene& s) {
  return s.rows() % kSceneNetStride != 0 || s.cols() % kSceneNetStride != 0;
}

Scene network_padded(const Scene& scene) {
  const int rows = round_up(scene.rows(), kSceneNetStride),
            cols = round_up(scene.cols(), kSceneNetStride);
  Scene p;
  p.m_per_px = scene.m_per_px;
  p.rgb = cv::Mat(rows, cols, CV_8UC3, cv::Scalar::all(0));
  p.height = cv::Mat(rows, cols, CV_32F, cv::Scalar(0));
  p.valid = cv::Mat(rows, cols, CV_8U, cv::Scalar(0));
  const cv::Rect inside(0, 0, scene.cols(), scene.rows());
  scene.rgb.copyTo(p.rgb(inside));
  scene.height.copyTo(p.height(inside));
  scene.valid.copyTo(p.valid(inside));
  return p;
}

SceneMaps crop_maps(SceneMaps m, int rows, int cols) {
  const cv::Rect inside(0, 0, cols, rows);
  m.occupancy = m.occupancy(inside).clone();
  m.separation = m.separation(inside).clone();
  m.prior = m.prior(inside).clone();
  return m;
}

namespace {

constexpr char kMagic[8] = {'X', 'G', 'S', 'N', 'F', 'O', 'L', 'D'};
constexpr uint32_t kFoldedVersion = 1;

void put_u32(std::string& out, uint32_t v) {
  for (int k = 0; k < 4; ++k) out.push_back(char((v >> (8 * k)) & 0xff));
}

// A bounds-checked reader of the file's bytes.
struct Reader {
  const std::string& bytes;
  const std::string& path;
  size_t at = 0;
  void need(size_t n, const char* what) const {
    if (bytes.size() - at < n)
      fail("decode_folded: '", path, "' is truncated (", bytes.size(), " bytes, at ", at,
           " it needs ", n, " more for ", what, ")");
  }
  uint32_t u32(const char* what) {
    need(4, what);
    uint32_t v = 0;
    for (int k = 0; k < 4; ++k) v |= uint32_t(uint8_t(bytes[at + size_t(k)])) << (8 * k);
    at += 4;
    return v;
  }
};

// The tensors the layers ask for, in order: (name, shape).
std::vector<std::pair<std::string, std::vector<int>>> expected_tensors() {
  std::vector<std::pair<std::string, std::vector<int>>> out;
  for (const auto& l : kSceneNetLayers) {
    out.push_back({std::string(l.name) + ".weight", {l.out, l.in, l.kernel, l.kernel}});
    out.push_back({std::string(l.name) + ".bias", {l.out}});
  }
  return out;
}

}  // namespace

std::string encode_folded(const std::vector<FoldedTensor>& tensors) {
  std::string out(kMagic, sizeof kMagic);
  put_u32(out, kFoldedVersion);
  put_u32(out, uint32_t(tensors.size()));
  for (const auto& t : tensors) {
    size_t n = 1;
    for (const int d : t.shape) {
      if (d <= 0) fail("encode_folded: tensor '", t.name, "' has a dimension ", d);
      n *= size_t(d);
    }
    if (n != t.values.size())
      fail("encode_folded: tensor '", t.name, "' has ", t.values.size(), " values for ", n);
    put_u32(out, uint32_t(t.name.size()));
    out += t.name;
    put_u32(out, uint32_t(t.shape.size()));
    for (const int d : t.shape) put_u32(out, uint32_t(d));
    const size_t at = out.size();
    out.resize(at + n * sizeof(float));
    std::memcpy(&out[at], t.values.data(), n * sizeof(float));  // little-endian hosts only
  }
  return out;
}

std::vector<FoldedTensor> decode_folded(const std::string& bytes, const std::string& path) {
  Reader r{bytes, path};
  r.need(sizeof kMagic, "the magic");
  if (std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0)
    fail("decode_folded: '", path, "' is not a folded scene network (bad magic)");
  r.at = sizeof kMagic;
  const uint32_t version = r.u32("the version");
  if (version != kFoldedVersion)
    fail("decode_folded: '", path, "' has format version ", version, ", this build reads ",
         kFoldedVersion);
  const auto expected = expected_tensors();
  const uint32_t count = r.u32("the tensor count");
  if (count != expected.size())
    fail("decode_folded: '", path, "' holds ", count, " tensors, the network has ",
         expected.size());
  std::vector<FoldedTensor> out(count);
  for (uint32_t k = 0; k < count; ++k) {
    FoldedTensor& t = out[k];
    const uint32_t name_size = r.u32("a name's length");
    if (name_size > 64)
      fail("decode_folded: '", path, "': tensor ", k, " has a name of ", name_size, " bytes");
    r.need(name_size, "a name");
    t.name = bytes.substr(r.at, name_size);
    r.at += name_size;
    const uint32_t rank = r.u32("a rank");
    if (rank > 4) fail("decode_folded: '", path, "': tensor '", t.name, "' has rank ", rank);
    for (uint32_t d = 0; d < rank; ++d) t.shape.push_back(int(int32_t(r.u32("a dimension"))));
    if (t.name != expected[k].first || t.shape != expected[k].second) {
      std::string want;
      for (const int d : expected[k].second)
        want += (want.empty() ? "" : " x ") + std::to_string(d);
      fail("decode_folded: '", path, "': tensor ", k, " is '", t.name, "', expected '",
           expected[k].first, "' (", want, ")");
    }
    size_t n = 1;
    for (const int d : t.shape) n *= size_t(d);
    r.need(n * sizeof(float), "a tensor's values");
    t.values.resize(n);
    std::memcpy(t.values.data(), bytes.data() + r.at, n * sizeof(float));
    r.at += n * sizeof(float);
    for (const float v : t.values)
      if (!std::isfinite(v))
        fail("decode_folded: '", path, "': tensor '", t.name, "' holds a non-finite value");
  }
  if (r.at != bytes.size())
    fail("decode_folded: '", path, "' has ", bytes.size() - r.at, " bytes after its tensors");
  return out;
}

}  // namespace xg
