// SceneNet (core/model/scene_net.h): the network, its files, inference and training.
#include "core/model/scene_net.h"
#include "core/model/distributed.h"
#include "core/model/model_files.h"
#include "core/model/networks.h"

#include <torch/torch.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <numeric>
#include <random>
#include <sstream>
#include <thread>

#include "core/common/error.h"
#include "core/common/path_gate.h"
#include "core/dataset/dataset.h"
#include "core/dataset/label_file.h"
#include "core/io/atomic_file.h"
#include "core/io/json_int.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace xg {

namespace nets {

// The U-Net at half scene size with a full-resolution refinement (see the header).
struct SceneUNetImpl : torch::nn::Module {
  SceneUNetImpl() {
    namespace nn = torch::nn;
    e0 = register_module("e0", ConvBlock(kSceneNetInputChannels, 16));
    e1 = register_module("e1", ConvBlock(16, 32, 2));
    e2 = register_module("e2", ConvBlock(32, 48, 2));
    e3 = register_module("e3", ConvBlock(48, 64, 2));
    e4 = register_module("e4", ConvBlock(64, 64, 2));
    d3 = register_module("d3", ConvBlock(64 + 64, 64));
    d2 = register_module("d2", ConvBlock(64 + 48, 48));
    d1 = register_module("d1", ConvBlock(48 + 32, 24));
    d0 = register_module("d0", ConvBlock(24 + 16, 16));
    reduce = register_module("reduce", nn::Conv2d(nn::Conv2dOptions(16, 8, 1)));
    refine = register_module(
        "refine", nn::Conv2d(nn::Conv2dOptions(8 + kSceneNetInputChannels, 8, 3).padding(1)));
    out = register_module("out", nn::Conv2d(nn::Conv2dOptions(8, 3, 1)));
  }
  static torch::Tensor up_to(const torch::Tensor& x, const torch::Tensor& like) {
    namespace F = torch::nn::functional;
    return F::interpolate(x, F::InterpolateFuncOptions()
                                 .size(std::vector<int64_t>{like.size(2), like.size(3)})
                                 .mode(torch::kBilinear)
                                 .align_corners(false));
  }
  // (N, 5, H, W) -> logits (N, 3, H, W): occupancy, separation, prior. H, W multiples of 32.
  torch::Tensor forward(const torch::Tensor& in) {
    auto half = torch::avg_pool2d(in, 2);
    auto x0 = e0(half);
    auto x1 = e1(x0);
    auto x2 = e2(x1);
    auto x3 = e3(x2);
    auto x4 = e4(x3);
    auto y = d3(torch::cat({up_to(x4, x3), x3}, 1));
    y = d2(torch::cat({up_to(y, x2), x2}, 1));
    y = d1(torch::cat({up_to(y, x1), x1}, 1));
    y = d0(torch::cat({up_to(y, x0), x0}, 1));
    y = up_to(reduce(y), in);
    y = torch::relu(refine(torch::cat({y, in}, 1)));
    return out(y);
  }
  ConvBlock e0{nullptr}, e1{nullptr}, e2{nullptr}, e3{nullptr}, e4{nullptr};
  ConvBlock d3{nullptr}, d2{nullptr}, d1{nullptr}, d0{nullptr};
  torch::nn::Conv2d reduce{nullptr}, refine{nullptr}, out{nullptr};
};
TORCH_MODULE(SceneUNet);

}  // namespace nets

namespace {

// The network as inference runs it: each convolution with its batch norm folded in (eval mode:
// w' = w * g / sqrt(var + eps), b' = beta - mean * g / sqrt(var + eps)), run through oneDNN even
// where LibTorch's heuristic would take its slow native path for a small or 1 x 1 convolution
// on one thread, and the last 1 x 1 convolution and the sigmoid done in plain C++. Same
// arithmetic as the module up to float rounding (SceneNet.FusedMatchesModule).
struct FoldedConv {
  torch::Tensor weight, bias;
  int64_t stride = 1, pad = 0;
  torch::Tensor operator()(const torch::Tensor& x) const {
    if (at::hasMKLDNN())
      return torch::mkldnn_convolution(x, weight, bias, {pad, pad}, {stride, stride}, {1, 1}, 1);
    return torch::conv2d(x, weight, bias, stride, pad);
  }
};

FoldedConv fold(const nets::ConvBlock& block) {
  const auto& bn = block->bn;
  const auto scale = bn->weight / torch::sqrt(bn->running_var + bn->options.eps());
  FoldedConv f;
  f.weight = (block->conv->weight * scale.view({-1, 1, 1, 1}))
                 .contiguous(torch::MemoryFormat::ChannelsLast);
  f.bias = (bn->bias - bn->running_mean * scale).contiguous();
  f.stride = block->conv->options.stride()->at(0);
  f.pad = 1;
  return f;
}

FoldedConv plain(const torch::nn::Conv2d& conv) {
  FoldedConv f;
  f.weight = conv->weight.contiguous(torch::MemoryFormat::ChannelsLast);
  f.bias = conv->bias.contiguous();
  f.stride = conv->options.stride()->at(0);
  f.pad = conv->options.kernel_size()->at(0) / 2;
  return f;
}

}  // namespace

struct SceneNetFused {
  FoldedConv e0, e1, e2, e3, e4, d3, d2, d1, d0, reduce, refine;
  std::vector<float> out_weight, out_bias;  // (3, 8) and (3)
};

struct SceneNet::Impl {
  SceneNetMeta meta;
  nets::SceneUNet net{nullptr};
  std::mutex fused_mutex;
  std::shared_ptr<const SceneNetFused> fused;  // built on the first maps() call
  std::shared_ptr<const SceneNetFused> fused_net() {
    std::lock_guard<std::mutex> lock(fused_mutex);
    if (fused) return fused;
    torch::NoGradGuard no_grad;
    auto f = std::make_shared<SceneNetFused>();
    const auto& n = *net;
    f->e0 = fold(n.e0), f->e1 = fold(n.e1), f->e2 = fold(n.e2), f->e3 = fold(n.e3);
    f->e4 = fold(n.e4), f->d3 = fold(n.d3), f->d2 = fold(n.d2), f->d1 = fold(n.d1);
    f->d0 = fold(n.d0), f->reduce = plain(n.reduce), f->refine = plain(n.refine);
    const auto w = n.out->weight.reshape({3, -1}).contiguous(), b = n.out->bias.contiguous();
    f->out_weight.assign(w.data_ptr<float>(), w.data_ptr<float>() + w.numel());
    f->out_bias.assign(b.data_ptr<float>(), b.data_ptr<float>() + b.numel());
    fused = f;
    return fused;
  }
};

namespace {

torch::Tensor scene_tensor(const Scene& scene) {
  std::vector<float> ch = scene_net_channels(scene);
  return torch::from_blob(ch.data(), {1, kSceneNetInputChannels, scene.rows(), scene.cols()},
                          torch::kFloat32)
      .clone();
}

cv::Mat plane_of(const torch::Tensor& t, int k) {  // t: (1, 3, H, W) contiguous
  const int rows = int(t.size(2)), cols = int(t.size(3));
  cv::Mat m(rows, cols, CV_32F);
  std::memcpy(m.data, t.data_ptr<float>() + size_t(k) * rows * cols, sizeof(float) * rows * cols);
  return m;
}

}  // namespace

void scene_net_targets(const cv::Mat& labels, cv::Mat& occupancy, cv::Mat& separation) {
  if (labels.empty() || labels.type() != CV_16U)
    fail("scene_net_targets: labels must be a non-empty CV_16U image");
  occupancy = cv::Mat(labels.size(), CV_8U);
  separation = cv::Mat::zeros(labels.size(), CV_8U);
  const int r = kSeparationRadiusPx;
  for (int v = 0; v < labels.rows; ++v)
    for (int u = 0; u < labels.cols; ++u) {
      const uint16_t l = labels.at<uint16_t>(v, u);
      occupancy.at<uint8_t>(v, u) = l ? 1 : 0;
      if (!l) continue;
      bool other = false;
      for (int dv = -r; dv <= r && !other; ++dv)
        for (int du = -r; du <= r && !other; ++du) {
          const int y = v + dv, x = u + du;
          if (y < 0 || x < 0 || y >= labels.rows || x >= labels.cols) continue;
          const uint16_t m = labels.at<uint16_t>(y, x);
          other = m && m != l;
        }
      separation.at<uint8_t>(v, u) = other ? 1 : 0;
    }
}

// ---- Model ----

SceneNet SceneNet::create(const SceneNetMeta& meta) {
  nets::tune_process();
  // scene_px is the size the network was trained at (maps() takes any size in range).
  if (meta.scene_px < kMinScenePx || meta.scene_px > kMaxScenePx || meta.scene_px % 32 != 0)
    fail("SceneNet::create: scene_px must be a multiple of 32 in [", kMinScenePx, ", ", kMaxScenePx,
         "], got ", meta.scene_px);
  if (!(meta.m_per_px > 0)) fail("SceneNet::create: m_per_px must be > 0, got ", meta.m_per_px);
  torch::manual_seed(meta.seed);
  SceneNet n;
  n.impl_ = std::make_shared<Impl>();
  n.impl_->meta = meta;
  n.impl_->net = nets::SceneUNet();
  n.impl_->net->eval();
  return n;
}

const SceneNetMeta& SceneNet::meta() const {
  return impl_->meta;
}
SceneNetMeta& SceneNet::meta() {
  return impl_->meta;
}

int64_t SceneNet::parameter_count() const {
  int64_t n = 0;
  for (const auto& p : impl_->net->parameters()) n += p.numel();
  return n;
}

void SceneNet::save(const std::string& dir) const {
  torch::serialize::OutputArchive archive;
  impl_->net->save(archive);
  std::ostringstream buf;
  archive.save_to(buf);
  const SceneNetMeta& m = impl_->meta;
  const json j = {{"format", "xgrasp-model"},
                  {"kind", kSceneNetKind},
                  {"version", m.version},
                  {"mm_per_px", m.m_per_px * 1000},
                  {"scene_px", m.scene_px},
                  {"training_grippers", m.training_grippers},
                  {"camera_views", m.camera_views},
                  {"colour_dropout", m.colour_dropout},
                  {"colour_jitter", m.colour_jitter},
                  {"seed", m.seed},
                  {"notes", m.notes}};
  model_files::write(dir, buf.str(), j, "SceneNet::save",
                     {{"inference", kSceneNetInferenceFile, encode_folded(folded())}});
}

std::vector<FoldedTensor> SceneNet::folded() const {
  const auto f = impl_->fused_net();
  auto tensor = [](const std::string& name, const torch::Tensor& t) {
    FoldedTensor out;
    out.name = name;
    const torch::Tensor c = t.contiguous();  // row-major (out, in, k, k), whatever its layout was
    for (int64_t d = 0; d < c.dim(); ++d) out.shape.push_back(int(c.size(d)));
    out.values.assign(c.data_ptr<float>(), c.data_ptr<float>() + c.numel());
    return out;
  };
  const FoldedConv* convs[] = {&f->e0, &f->e1, &f->e2, &f->e3,     &f->e4,    &f->d3,
                               &f->d2, &f->d1, &f->d0, &f->reduce, &f->refine};
  std::vector<FoldedTensor> out;
  for (size_t k = 0; k < std::size(convs); ++k) {
    const std::string name = kSceneNetLayers[k].name;
    out.push_back(tensor(name + ".weight", convs[k]->weight));
    out.push_back(tensor(name + ".bias", convs[k]->bias));
  }
  FoldedTensor w{"out.weight", {3, int(f->out_weight.size() / 3), 1, 1}, f->out_weight};
  FoldedTensor b{"out.bias", {3}, f->out_bias};
  out.push_back(std::move(w));
  out.push_back(std::move(b));
  return out;
}

void SceneNet::write_inference(const std::string& dir) {
  const char* who = "SceneNet::write_inference";
  gate_write(dir, who);
  const SceneNet net = load(dir);
  json j = model_files::read_meta(dir, who);
  const std::string bytes = encode_folded(net.folded());
  j["inference"] = model_files::file_entry(kSceneNetInferenceFile, bytes);
  write_file_atomic((fs::path(dir) / kSceneNetInferenceFile).string(), bytes);
  write_file_atomic((fs::path(dir) / "model.json").string(), j.dump(2) + "\n");
}

SceneNet SceneNet::load(const std::string& dir) {
  const std::string meta_path = (fs::path(dir) / "model.json").string();
  const std::string weights_path = (fs::path(dir) / "weights.pt").string();
  const json j = model_files::read_meta(dir, "SceneNet::load");
  SceneNetMeta m;
  try {
    const std::string kind = j.value("kind", "xgrasp");
    if (kind != kSceneNetKind)
      fail("SceneNet::load: '", meta_path, "' has kind '", kind, "', expected '", kSceneNetKind,
           "'");
    m.version = json_int<int>(j.at("version"));
    if (m.version != kSceneNetFormatVersion)
      fail("SceneNet::load: '", meta_path, "' has version ", m.version, ", this build reads ",
           kSceneNetFormatVersion);
    m.m_per_px = j.at("mm_per_px").get<double>() / 1000;
    if (!j.at("scene_px").is_number_integer())
      fail("SceneNet::load: '", meta_path, "': scene_px must be a whole number, got ",
           j.at("scene_px").dump());
    m.scene_px = json_int<int>(j.at("scene_px"));
    m.training_grippers = j.at("training_grippers").get<std::vector<std::string>>();
    m.camera_views = j.value("camera_views", 0.0);
    if (!(m.camera_views >= 0 && m.camera_views <= 1))
      fail("SceneNet::load: '", meta_path, "': camera_views must be in [0, 1], got ",
           m.camera_views);
    m.colour_dropout = j.value("colour_dropout", 0.0);
    m.colour_jitter = j.value("colour_jitter", 0.0);
    m.seed = json_int_or(j, "seed", uint64_t(0));
    m.notes = j.value("notes", "");
  } catch (const json::exception& e) {
    fail("SceneNet::load: '", meta_path, "': ", e.what());
  }
  const std::string weights = model_files::read_weights(dir, j, "SceneNet::load");
  SceneNet n;
  try {
    n = create(m);
  } catch (const Error& e) {
    fail("SceneNet::load: '", meta_path, "': ", e.what());
  }
  try {
    std::istringstream in(weights);
    torch::serialize::InputArchive archive;
    archive.load_from(in);
    n.impl_->net->load(archive);
  } catch (const c10::Error& e) {
    fail("SceneNet::load: '", weights_path,
         "' does not fit this network: ", std::string(e.what_without_backtrace()).substr(0, 300));
  }
  n.impl_->net->eval();
  return n;
}

void SceneNet::check_scene(const Scene& scene, const char* fn) const {
  check_network_scene(scene, impl_->meta.m_per_px, fn);
}

SceneMaps SceneNet::maps(const Scene& scene) const {
  check_scene(scene, "SceneNet::maps");
  if (needs_network_padding(scene)) {
    const auto t0 = std::chrono::steady_clock::now();
    SceneMaps m = crop_maps(maps(network_padded(scene)), scene.rows(), scene.cols());
    m.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    return m;
  }
  nets::adapt_threads();
  const auto t0 = std::chrono::steady_clock::now();
  const auto f = impl_->fused_net();
  torch::InferenceMode inference;
  const int rows = scene.rows(), cols = scene.cols(), hr = rows / 2, hc = cols / 2;
  std::vector<float> ch = scene_net_channels(scene);
  // The 2 x 2 mean of the input (the network's avg_pool2d), computed here in one pass.
  std::vector<float> half_ch(size_t(kSceneNetInputChannels) * hr * hc);
  for (int c = 0; c < kSceneNetInputChannels; ++c)
    for (int y = 0; y < hr; ++y) {
      const float* a = ch.data() + (size_t(c) * rows + 2 * y) * cols;
      const float* b = a + cols;
      float* o = half_ch.data() + (size_t(c) * hr + y) * hc;
      for (int x = 0; x < hc; ++x)
        o[x] = 0.25f * ((a[2 * x] + a[2 * x + 1]) + (b[2 * x] + b[2 * x + 1]));
    }
  // Channels-last throughout: oneDNN's convolutions then skip their layout reorders (5.3 against
  // 7.7 ms for the network on two threads here).
  const auto cl = torch::MemoryFormat::ChannelsLast;
  const auto in =
      torch::from_blob(ch.data(), {1, kSceneNetInputChannels, rows, cols}).contiguous(cl);
  const auto half =
      torch::from_blob(half_ch.data(), {1, kSceneNetInputChannels, hr, hc}).contiguous(cl);
  using nets::SceneUNetImpl;
  auto x0 = f->e0(half).relu_();
  auto x1 = f->e1(x0).relu_();
  auto x2 = f->e2(x1).relu_();
  auto x3 = f->e3(x2).relu_();
  auto x4 = f->e4(x3).relu_();
  auto y = f->d3(torch::cat({SceneUNetImpl::up_to(x4, x3), x3}, 1)).relu_();
  y = f->d2(torch::cat({SceneUNetImpl::up_to(y, x2), x2}, 1)).relu_();
  y = f->d1(torch::cat({SceneUNetImpl::up_to(y, x1), x1}, 1)).relu_();
  y = f->d0(torch::cat({SceneUNetImpl::up_to(y, x0), x0}, 1)).relu_();
  y = SceneUNetImpl::up_to(f->reduce(y), in);
  y = f->refine(torch::cat({y, in}, 1)).relu_().contiguous(cl);
  // The last 1 x 1 convolution and the sigmoid, per pixel (its features are contiguous in the
  // channels-last layout), straight into the three maps.
  const int k_in = int(y.size(1));
  const size_t plane = size_t(rows) * cols;
  const float* feat = y.data_ptr<float>();
  SceneMaps maps;
  cv::Mat* outs[3] = {&maps.occupancy, &maps.separation, &maps.prior};
  float* o[3];
  for (int c = 0; c < 3; ++c) {
    *outs[c] = cv::Mat(rows, cols, CV_32F);
    o[c] = outs[c]->ptr<float>();
  }
  const float* w = f->out_weight.data();
  for (size_t p = 0; p < plane; ++p) {
    const float* fp = feat + p * size_t(k_in);
    for (int c = 0; c < 3; ++c) {
      float z = f->out_bias[size_t(c)];
      for (int k = 0; k < k_in; ++k) z += w[size_t(c) * k_in + k] * fp[k];
      o[c][p] = z;
    }
  }
  for (int c = 0; c < 3; ++c)
    for (size_t p = 0; p < plane; ++p) o[c][p] = 1.f / (1.f + std::exp(-o[c][p]));
  maps.ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return maps;
}

SceneMaps SceneNet::maps_unfused(const Scene& scene) const {
  check_scene(scene, "SceneNet::maps_unfused");
  if (needs_network_padding(scene))
    return crop_maps(maps_unfused(network_padded(scene)), scene.rows(), scene.cols());
  const auto t0 = std::chrono::steady_clock::now();
  torch::NoGradGuard no_grad;
  auto out = torch::sigmoid(impl_->net->forward(scene_tensor(scene))).contiguous();
  SceneMaps maps;
  maps.occupancy = plane_of(out, 0);
  maps.separation = plane_of(out, 1);
  maps.prior = plane_of(out, 2);
  maps.ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return maps;
}

// ---- Training ----

namespace {

// A training scene as tensors of one sample (C, H, W).
struct TrainScene {
  torch::Tensor canonical, camera;  // inputs (5, H, W); camera undefined when not used
  torch::Tensor target;             // (3, H, W): occupancy, separation, prior
  torch::Tensor prior_mask;         // (1, H, W): where the prior counts
};

TrainScene make_train_scene(const std::string& dir, const DatasetParams& p, bool camera) {
  TrainScene s;
  Scene scene = load_dataset_scene(dir);  // objects.png and scene.json agree
  s.canonical = scene_tensor(scene)[0];
  if (camera) s.camera = scene_tensor(dataset_camera_view(dir, scene))[0];
  cv::Mat occ, sep;
  scene_net_targets(scene.objects, occ, sep);
  const int rows = scene.rows(), cols = scene.cols();
  const size_t plane = size_t(rows) * cols;
  std::vector<float> t(3 * plane, 0.f), m(plane, 0.f), sum(plane, 0.f), count(plane, 0.f);
  for (int v = 0; v < rows; ++v)
    for (int u = 0; u < cols; ++u) {
      const size_t k = size_t(v) * cols + u;
      t[k] = occ.at<uint8_t>(v, u);
      t[plane + k] = sep.at<uint8_t>(v, u);
    }
  for (const auto& g : p.grippers) {
    const std::string path = (fs::path(dir) / ("labels-" + g.name + ".xgl")).string();
    const LabelFile l = read_labels(path);
    check_scene_labels(p, g, scene, l, path);
    for (size_t k = 0; k < l.points.size(); ++k) {
      const int u = l.points[k].u, v = l.points[k].v;
      if (u < 0 || v < 0 || u >= cols || v >= rows) continue;
      const size_t i = size_t(v) * cols + u;
      sum[i] += l.feasible[k].any() ? 1.f : 0.f;
      count[i] += 1;
    }
  }
  // Far from every object (beyond 30 px), every 4th pixel: nothing to grasp.
  cv::Mat free = scene.objects == 0, dist;
  cv::distanceTransform(free, dist, cv::DIST_L2, 3);
  for (int v = 0; v < rows; v += 4)
    for (int u = 0; u < cols; u += 4)
      if (dist.at<float>(v, u) > 30) m[size_t(v) * cols + u] = 1;
  for (size_t i = 0; i < plane; ++i)
    if (count[i] > 0) {
      t[2 * plane + i] = sum[i] / count[i];
      m[i] = 1;
    }
  s.target = torch::from_blob(t.data(), {3, rows, cols}, torch::kFloat32).clone();
  s.prior_mask = torch::from_blob(m.data(), {1, rows, cols}, torch::kFloat32).clone();
  return s;
}

torch::Tensor batch_loss(const torch::Tensor& logits, const torch::Tensor& target,
                         const torch::Tensor& prior_mask) {
  namespace F = torch::nn::functional;
  auto occ = F::binary_cross_entropy_with_logits(logits.narrow(1, 0, 1), target.narrow(1, 0, 1));
  auto sep = F::binary_cross_entropy_with_logits(
      logits.narrow(1, 1, 1), target.narrow(1, 1, 1),
      F::BinaryCrossEntropyWithLogitsFuncOptions().pos_weight(torch::full({1}, 4.f)));
  auto prior_all = F::binary_cross_entropy_with_logits(
      logits.narrow(1, 2, 1), target.narrow(1, 2, 1),
      F::BinaryCrossEntropyWithLogitsFuncOptions().reduction(torch::kNone));
  auto prior = (prior_all * prior_mask).sum() / prior_mask.sum().clamp_min(1);
  return occ + sep + prior;
}

// SceneNetTrainOptions::colour_dropout and colour_jitter on one input (5, H, W). Draws the same
// number of values from `rng` whatever happens, so the later draws do not depend on them.
torch::Tensor augment_colour(const torch::Tensor& x, const SceneNetTrainOptions& o,
                             std::mt19937_64& rng) {
  if (o.colour_dropout <= 0 && o.colour_jitter <= 0) return x;
  double u[8];
  for (double& v : u) v = double(rng() >> 11) * 0x1.0p-53;
  const torch::Tensor valid = x.narrow(0, 4, 1);
  torch::Tensor rgb;
  if (u[0] < o.colour_dropout) {
    rgb = (valid * (128.0 / 255.0)).expand({3, x.size(1), x.size(2)});
  } else if (o.colour_jitter > 0) {
    const double j = o.colour_jitter;
    const double contrast = 1 + j * (2 * u[1] - 1), brightness = 0.5 * j * (2 * u[2] - 1);
    rgb = x.narrow(0, 0, 3);
    if (u[6] < j) {  // a random permutation of the three channels
      static const int64_t perms[6][3] = {{0, 2, 1}, {1, 0, 2}, {1, 2, 0},
                                          {2, 0, 1}, {2, 1, 0}, {0, 1, 2}};
      const auto& p = perms[std::min(5, int(u[7] * 5))];
      rgb = torch::stack({rgb[p[0]], rgb[p[1]], rgb[p[2]]});
    }
    const torch::Tensor gains =
        torch::tensor({float(1 + j * (2 * u[3] - 1)), float(1 + j * (2 * u[4] - 1)),
                       float(1 + j * (2 * u[5] - 1))})
            .view({3, 1, 1});
    rgb = (((rgb - 0.5) * contrast + 0.5 + brightness) * gains).clamp(0, 1) * valid;
  } else {
    return x;
  }
  return torch::cat({rgb, x.narrow(0, 3, 2)}, 0);
}

std::string losses_csv(const std::vector<SceneNetEpochStats>& all) {
  std::ostringstream out;
  out.precision(17);
  out << "epoch,train,val,iou_canonical,iou_camera,seconds\n";
  for (const auto& e : all)
    out << e.epoch << "," << e.train << "," << e.val << "," << e.iou_canonical << ","
        << e.iou_camera << "," << e.seconds << "\n";
  return out.str();
}

std::vector<SceneNetEpochStats> read_losses_csv(const std::string& path) {
  std::istringstream in(read_file(path, "train_scene_net"));
  std::string line;
  std::getline(in, line);
  std::vector<SceneNetEpochStats> out;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    SceneNetEpochStats e;
    char c;
    std::istringstream f(line);
    f >> e.epoch >> c >> e.train >> c >> e.val >> c >> e.iou_canonical >> c >> e.iou_camera >> c >>
        e.seconds;
    if (!f) fail("train_scene_net: '", path, "' has a bad line: ", line);
    out.push_back(e);
  }
  return out;
}

}  // namespace

std::vector<SceneNetEpochStats> train_scene_net(
    const SceneNetTrainOptions& o, const std::function<void(const SceneNetEpochStats&)>& log) {
  if (o.epochs < 1) fail("train_scene_net: epochs must be >= 1, got ", o.epochs);
  if (o.batch < 1) fail("train_scene_net: batch must be >= 1, got ", o.batch);
  if (o.micro_batch < 0 || o.micro_batch > o.batch ||
      (o.micro_batch > 0 && o.batch % o.micro_batch))
    fail("train_scene_net: micro_batch must divide batch ", o.batch, ", got ", o.micro_batch);
  if (!(o.val_fraction >= 0 && o.val_fraction < 1))
    fail("train_scene_net: val_fraction must be in [0, 1), got ", o.val_fraction);
  if (!(o.learning_rate > 0))
    fail("train_scene_net: learning_rate must be > 0, got ", o.learning_rate);
  if (!(o.camera_views >= 0 && o.camera_views <= 1))
    fail("train_scene_net: camera_views must be in [0, 1], got ", o.camera_views);
  if (!(o.colour_dropout >= 0 && o.colour_dropout <= 1))
    fail("train_scene_net: colour_dropout must be in [0, 1], got ", o.colour_dropout);
  if (!(o.colour_jitter >= 0 && o.colour_jitter <= 1))
    fail("train_scene_net: colour_jitter must be in [0, 1], got ", o.colour_jitter);
  if (o.out_dir.empty()) fail("train_scene_net: no output folder given");
  const DatasetParams p = read_dataset_params(o.data_dir);
  if (o.camera_views > 0 && !p.camera)
    fail("train_scene_net: camera_views = ", o.camera_views, " needs camera views, and '",
         o.data_dir, "' was made without them (xgrasp dataset --no-camera)");
  if (p.rows != p.cols || p.rows % 32 != 0)
    fail("train_scene_net: scenes must be square with a side that is a multiple of 32, '",
         o.data_dir, "' has ", p.cols, " x ", p.rows);

  // Micro-batches: the batch of every step is split into `shards` micro-batches of `micro`
  // scenes. Training scene j belongs to data shard j % shards, each with its own shuffle and
  // draws; rank r works on the shards s with s % world == r. Nothing depends on the world size,
  // so 1 rank and N ranks compute the same steps (docs/cluster.md).
  const int micro = o.micro_batch > 0 ? o.micro_batch : o.batch;
  const int shards = o.batch / micro;
  std::unique_ptr<DataParallel> ranks;
  if (o.ranks && o.ranks->world_size > 1) {
    if (o.ranks->world_size > shards)
      fail("train_scene_net: ", o.ranks->world_size,
           " ranks need at least as many micro-batches "
           "per step, and batch ",
           o.batch, " / micro_batch ", micro, " gives ", shards,
           " (raise --batch or lower --micro-batch)");
    DataParallelOptions dpo;
    dpo.ranks = *o.ranks;
    dpo.timeout_s = o.rank_timeout_s;
    ranks = std::make_unique<DataParallel>(dpo);
  }
  const int rank = ranks ? ranks->rank() : 0, world = ranks ? ranks->world_size() : 1;
  auto mine = [&](size_t position) { return int(position % size_t(shards)) % world == rank; };

  std::vector<TrainScene> train, val;  // by position; scenes of other ranks stay empty
  std::mt19937_64 split_rng(o.seed ^ 0x5851f42d4c957f2dULL);  // the other trainers' split
  const bool use_camera = p.camera && (o.camera_views > 0);
  for (int k = 0, used = 0; k < p.scenes && (o.max_scenes < 0 || used < o.max_scenes); ++k) {
    if (!scene_complete(o.data_dir, k)) continue;
    const std::string d = (fs::path(o.data_dir) / "scenes" / scene_dir_name(k)).string();
    const bool is_val = double(split_rng() >> 11) * 0x1.0p-53 < o.val_fraction;
    std::vector<TrainScene>& into = is_val ? val : train;
    into.push_back(mine(into.size()) ? make_train_scene(d, p, use_camera) : TrainScene{});
    ++used;
  }
  if (train.empty()) fail("train_scene_net: '", o.data_dir, "' has no complete training scene");
  if (train.size() < size_t(shards))
    fail("train_scene_net: ", train.size(), " training scenes cannot fill ", shards,
         " micro-batches per step");

  SceneNetMeta meta;
  meta.m_per_px = p.m_per_px;
  meta.scene_px = p.rows;
  for (const auto& g : p.grippers) meta.training_grippers.push_back(g.name);
  meta.camera_views = o.camera_views;
  meta.colour_dropout = o.colour_dropout;
  meta.colour_jitter = o.colour_jitter;
  meta.seed = o.seed;
  SceneNet model = SceneNet::create(meta);
  const std::string checkpoint = o.out_dir + ".checkpoint";
  // Refused before the first epoch rather than after it (a sandbox allows only its --out).
  gate_write(o.out_dir, "train");
  gate_write(checkpoint, "train");
  std::vector<SceneNetEpochStats> history;
  int start_epoch = 1;
  if (o.resume && fs::exists(fs::path(checkpoint) / "model.json")) {
    model = SceneNet::load(checkpoint);
    history = read_losses_csv((fs::path(checkpoint) / "losses.csv").string());
    start_epoch = int(history.size()) + 1;
  }
  // After the network exists: creating it tunes the process for inference (every core).
  torch::set_num_threads(o.threads > 0 ? o.threads
                                       : int(std::max(1u, std::thread::hardware_concurrency())));
  auto& net = model.impl()->net;
  torch::optim::Adam optimiser(net->parameters(), torch::optim::AdamOptions(o.learning_rate));
  if (start_epoch > 1) model_files::resume_optimiser(checkpoint, optimiser);
  auto set_lr = [&](int epoch) {
    const double lr = epoch > (2 * o.epochs) / 3 ? o.learning_rate / 2 : o.learning_rate;
    for (auto& g : optimiser.param_groups())
      static_cast<torch::optim::AdamOptions&>(g.options()).lr(lr);
  };
  std::vector<torch::Tensor> params = net->parameters(), buffers = net->buffers();
  std::vector<torch::Tensor> float_buffers;
  for (const auto& b : buffers)
    if (b.is_floating_point()) float_buffers.push_back(b);
  if (ranks) {  // every rank starts from rank 0's weights (and resumed state)
    std::vector<torch::Tensor> all = params;
    all.insert(all.end(), float_buffers.begin(), float_buffers.end());
    ranks->broadcast(all);
  }

  // Batch-norm running statistics over several micro-batches: each micro-batch's forward pass
  // runs with momentum 1 (the buffers take that micro-batch's statistics), and the step composes
  // them as the running average would have taken them one after the other,
  //   r = (1 - m)^n r_old + sum_q m (1 - m)^(n - q) stat_q   (q = 1..n, n micro-batches),
  // summed over the ranks. Exact whatever the ranks; one micro-batch per step keeps the module's
  // own update.
  struct Norm {
    torch::nn::BatchNorm2dImpl* module;
    double momentum;
    torch::Tensor old_mean, old_var, mean, var, old_count;
  };
  std::vector<Norm> norms;
  if (shards > 1)
    for (const auto& m : net->modules(false))
      if (auto* bn = m->as<torch::nn::BatchNorm2d>()) {
        if (!bn->options.momentum())
          fail("train_scene_net: a batch norm without momentum cannot be split into micro-batches");
        norms.push_back({bn, *bn->options.momentum(), {}, {}, {}, {}, {}});
        bn->options.momentum(1.0);
      }

  int current_epoch = 0, train_steps = 0;
  // One pass over `scenes` (train or val). `view` 1 is the camera view (training: drawn per scene).
  auto run = [&](std::vector<TrainScene>& scenes, bool training, int view, uint64_t rng_seed,
                 double& loss_out, double* iou) {
    net->train(training);
    torch::AutoGradMode grad(training);
    // Each data shard's positions, shuffled by its own generator (shard 0's seed is the epoch's,
    // so one micro-batch per step is the trainer's original order).
    std::vector<std::vector<size_t>> order(static_cast<size_t>(shards));
    std::vector<std::mt19937_64> rng;
    for (int s = 0; s < shards; ++s)
      rng.emplace_back(rng_seed + uint64_t(s) * 0x9E3779B97F4A7C15ULL);
    for (size_t j = 0; j < scenes.size(); ++j) order[j % size_t(shards)].push_back(j);
    size_t longest = 0;
    for (int s = 0; s < shards; ++s) {
      if (training && mine(size_t(s)))
        std::shuffle(order[size_t(s)].begin(), order[size_t(s)].end(), rng[size_t(s)]);
      longest = std::max(longest, order[size_t(s)].size());
    }
    const int steps = int((longest + size_t(micro) - 1) / size_t(micro));
    if (training) train_steps = steps;
    // [loss sum, micro-batches, intersection, union], summed over ranks at the end.
    std::vector<double> sums(4, 0.0);
    std::uniform_real_distribution<double> unit(0, 1);
    for (int step = 0; step < steps; ++step) {
      std::vector<int> live;  // the shards with scenes left at this step
      for (int s = 0; s < shards; ++s)
        if (size_t(step) * micro < order[size_t(s)].size()) live.push_back(s);
      const int n_live = int(live.size());
      if (training) {
        optimiser.zero_grad();
        for (auto& nm : norms) {
          nm.old_mean = nm.module->running_mean.detach().clone();
          nm.old_var = nm.module->running_var.detach().clone();
          nm.old_count = nm.module->num_batches_tracked.detach().clone();
          nm.mean = torch::zeros_like(nm.old_mean);
          nm.var = torch::zeros_like(nm.old_var);
        }
      }
      for (int q = 0; q < n_live; ++q) {
        const int s = live[size_t(q)];
        if (!mine(size_t(s))) continue;
        const auto& ord = order[size_t(s)];
        std::vector<torch::Tensor> in, tg, pm;
        for (size_t k = size_t(step) * micro; k < std::min(ord.size(), size_t(step + 1) * micro);
             ++k) {
          const TrainScene& sc = scenes[ord[k]];
          bool camera = view == 1;
          if (training) camera = sc.camera.defined() && unit(rng[size_t(s)]) < o.camera_views;
          torch::Tensor x = camera ? sc.camera : sc.canonical;
          if (training) x = augment_colour(x, o, rng[size_t(s)]);
          const int turns = training ? int(rng[size_t(s)]() % 4) : 0;
          in.push_back(torch::rot90(x, turns, {1, 2}));
          tg.push_back(torch::rot90(sc.target, turns, {1, 2}));
          pm.push_back(torch::rot90(sc.prior_mask, turns, {1, 2}));
        }
        auto input = torch::stack(in), target = torch::stack(tg), mask = torch::stack(pm);
        auto logits = net->forward(input);
        auto loss = batch_loss(logits, target, mask);
        if (training) {
          (n_live > 1 ? loss / double(n_live) : loss).backward();
          for (auto& nm : norms) {
            const double w = nm.momentum * std::pow(1 - nm.momentum, n_live - 1 - q);
            // The weighted term rounded on its own, then added: a sum of the same terms on every
            // world size (a fused multiply-add would round differently from rank to rank).
            nm.mean.add_(nm.module->running_mean.detach() * w);
            nm.var.add_(nm.module->running_var.detach() * w);
          }
        } else if (iou) {
          auto pred = logits.narrow(1, 0, 1) > 0, truth = target.narrow(1, 0, 1) > 0.5;
          sums[2] += (pred & truth).sum().item<double>();
          sums[3] += (pred | truth).sum().item<double>();
        }
        sums[0] += loss.item<double>();
        sums[1] += 1;
        if (o.on_step && rank == 0) {
          SceneNetTrainProgress pr;
          pr.epoch = current_epoch;
          pr.epochs = o.epochs;
          pr.step = step + 1;
          pr.steps = steps;
          pr.validation = !training;
          pr.loss = sums[0] / sums[1];
          o.on_step(pr);
        }
        model_files::stop_if_asked("train_scene_net", checkpoint, current_epoch);
      }
      if (!training) continue;
      std::vector<torch::Tensor> reduced;
      for (auto& p : params) {
        if (!p.grad().defined()) p.mutable_grad() = torch::zeros_like(p);
        reduced.push_back(p.grad());
      }
      for (auto& nm : norms) {
        reduced.push_back(nm.mean);
        reduced.push_back(nm.var);
      }
      if (ranks) ranks->all_reduce_sum(reduced);
      {
        torch::NoGradGuard no_grad;
        for (auto& nm : norms) {
          const double keep = std::pow(1 - nm.momentum, n_live);
          nm.module->running_mean.copy_(nm.old_mean * keep + nm.mean);
          nm.module->running_var.copy_(nm.old_var * keep + nm.var);
          nm.module->num_batches_tracked.copy_(nm.old_count + n_live);
        }
      }
      optimiser.step();
    }
    if (ranks) ranks->all_reduce_sum(sums);
    loss_out = sums[0] / std::max(sums[1], 1.0);
    if (iou) *iou = sums[3] > 0 ? sums[2] / sums[3] : 1;
  };

  for (int epoch = start_epoch; epoch <= o.epochs; ++epoch) {
    const auto t0 = std::chrono::steady_clock::now();
    const double reduce0 = ranks ? ranks->all_reduce_seconds() : 0;
    current_epoch = epoch;
    set_lr(epoch);
    const uint64_t rng_seed = o.seed * 1000003ULL + uint64_t(epoch);
    SceneNetEpochStats e;
    e.epoch = epoch;
    run(train, true, 0, rng_seed, e.train, nullptr);
    if (!val.empty()) {
      run(val, false, 0, rng_seed, e.val, &e.iou_canonical);
      if (use_camera) {
        double camera_loss = 0;
        run(val, false, 1, rng_seed, camera_loss, &e.iou_camera);
        e.val = (e.val + camera_loss) / 2;
      }
    }
    net->eval();
    e.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    e.all_reduce_seconds = ranks ? ranks->all_reduce_seconds() - reduce0 : 0;
    e.steps = train_steps;
    e.rank = rank;
    e.world_size = world;
    history.push_back(e);
    if (rank == 0) {  // one writer: rank 0 keeps the checkpoint every rank resumes from
      model.save(checkpoint + ".part");
      model_files::finish_checkpoint(checkpoint, optimiser, losses_csv(history), "train_scene_net");
      if (log) log(e);
    }
  }
  for (auto& nm : norms) nm.module->options.momentum(nm.momentum);
  if (rank == 0) {
    model.save(o.out_dir);
    write_file_atomic((fs::path(o.out_dir) / "losses.csv").string(), losses_csv(history));
  }
  if (ranks) ranks->barrier();  // the others end once rank 0's files are written
  return history;
}

}  // namespace xg
