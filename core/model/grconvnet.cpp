// GrConvNet (core/model/grconvnet.h): the network, its files, inference and training.
#include "core/model/grconvnet.h"
#include "core/model/model_files.h"
#include "core/model/networks.h"

#include <torch/torch.h>
#include <unistd.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <numeric>
#include <random>
#include <sstream>
#include <thread>

#include "core/common/error.h"
#include "core/common/hash.h"
#include "core/common/path_gate.h"
#include "core/dataset/dataset.h"
#include "core/dataset/label_file.h"
#include "core/io/atomic_file.h"
#include "core/io/json_int.h"
#include "core/model/model.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace xg {

namespace {

torch::Tensor to_tensor(const std::vector<float>& data, int64_t n, int64_t c, int64_t h,
                        int64_t w) {
  if (int64_t(data.size()) != n * c * h * w)
    fail("GrConvNet: ", data.size(), " values for a ", n, "x", c, "x", h, "x", w, " tensor");
  return torch::from_blob(const_cast<float*>(data.data()), {n, c, h, w}, torch::kFloat32).clone();
}

}  // namespace

namespace nets {

// conv 3x3 + BN + ReLU + conv 3x3 + BN, added to the input (GR-ConvNet's residual block).
struct GrResidualImpl : torch::nn::Module {
  explicit GrResidualImpl(int ch) {
    auto conv = [&](const char* name) {
      return register_module(
          name, torch::nn::Conv2d(torch::nn::Conv2dOptions(ch, ch, 3).padding(1).bias(false)));
    };
    c1 = conv("c1");
    b1 = register_module("b1", torch::nn::BatchNorm2d(ch));
    c2 = conv("c2");
    b2 = register_module("b2", torch::nn::BatchNorm2d(ch));
  }
  torch::Tensor forward(const torch::Tensor& x) { return x + b2(c2(torch::relu(b1(c1(x))))); }
  torch::nn::Conv2d c1{nullptr}, c2{nullptr};
  torch::nn::BatchNorm2d b1{nullptr}, b2{nullptr};
};
TORCH_MODULE(GrResidual);

// The generative residual network: (N, 4, H, W) -> (N, 4, H, W) = quality (sigmoid), cos 2θ,
// sin 2θ, width; H and W multiples of 4.
struct GrNetImpl : torch::nn::Module {
  GrNetImpl() {
    namespace nn = torch::nn;
    stem = register_module("stem", nn::Conv2d(nn::Conv2dOptions(4, 16, 5).padding(2).bias(false)));
    stem_bn = register_module("stem_bn", nn::BatchNorm2d(16));
    down1 = register_module(
        "down1", nn::Conv2d(nn::Conv2dOptions(16, 32, 4).stride(2).padding(1).bias(false)));
    down1_bn = register_module("down1_bn", nn::BatchNorm2d(32));
    down2 = register_module(
        "down2", nn::Conv2d(nn::Conv2dOptions(32, 64, 4).stride(2).padding(1).bias(false)));
    down2_bn = register_module("down2_bn", nn::BatchNorm2d(64));
    for (int k = 0; k < 3; ++k)
      res.push_back(register_module("res" + std::to_string(k + 1), GrResidual(64)));
    up1 = register_module(
        "up1", nn::ConvTranspose2d(
                   nn::ConvTranspose2dOptions(64, 32, 4).stride(2).padding(1).bias(false)));
    up1_bn = register_module("up1_bn", nn::BatchNorm2d(32));
    up2 = register_module(
        "up2", nn::ConvTranspose2d(
                   nn::ConvTranspose2dOptions(32, 16, 4).stride(2).padding(1).bias(false)));
    up2_bn = register_module("up2_bn", nn::BatchNorm2d(16));
    auto head = [&](const char* name) {
      return register_module(name, nn::Conv2d(nn::Conv2dOptions(16, 1, 3).padding(1)));
    };
    quality = head("quality");
    cos2 = head("cos2");
    sin2 = head("sin2");
    width = head("width");
    // Heads start near zero (quality 0.5, angle and width 0): with the default initialisation
    // their outputs start a few units off and the first steps of the angle and width losses
    // throw the shared features about.
    torch::NoGradGuard no_grad;
    for (auto* h : {&quality, &cos2, &sin2, &width}) {
      (*h)->weight.mul_(0.1);
      (*h)->bias.zero_();
    }
  }
  torch::Tensor forward(const torch::Tensor& in) {
    auto x = torch::relu(stem_bn(stem(in)));
    x = torch::relu(down1_bn(down1(x)));
    x = torch::relu(down2_bn(down2(x)));
    for (auto& r : res) x = r(x);
    x = torch::relu(up1_bn(up1(x)));
    x = torch::relu(up2_bn(up2(x)));
    return torch::cat({torch::sigmoid(quality(x)), cos2(x), sin2(x), width(x)}, 1);
  }
  torch::nn::Conv2d stem{nullptr}, down1{nullptr}, down2{nullptr};
  torch::nn::BatchNorm2d stem_bn{nullptr}, down1_bn{nullptr}, down2_bn{nullptr};
  std::vector<GrResidual> res;
  torch::nn::ConvTranspose2d up1{nullptr}, up2{nullptr};
  torch::nn::BatchNorm2d up1_bn{nullptr}, up2_bn{nullptr};
  torch::nn::Conv2d quality{nullptr}, cos2{nullptr}, sin2{nullptr}, width{nullptr};
};
TORCH_MODULE(GrNet);

}  // namespace nets

struct GrConvNet::Impl {
  GrConvMeta meta;
  nets::GrNet net{nullptr};
};

// ---- The encoding ----

std::array<double, 2> grconv_encode_angle(double theta_rad) {
  return {std::cos(2 * theta_rad), std::sin(2 * theta_rad)};
}

double grconv_decode_angle(double cos2, double sin2) {
  return std::atan2(sin2, cos2) / 2;
}

int grconv_angle_index(double theta_rad) {
  const long i = std::lround(theta_rad * 180 / M_PI / kAngleStepDeg);
  return int(((i % kNumAngles) + kNumAngles) % kNumAngles);
}

GrConvTarget grconv_point_target(const ActionSet& f, double w_min_mm, double w_max_mm) {
  GrConvTarget t;
  int best = -1;
  for (int j = 0; j < kNumWidths && best < 0; ++j)
    for (int i = 0; i < kNumAngles; ++i)
      if (f.test(i, j)) {
        best = j;
        break;
      }
  if (best < 0) return t;
  t.positive = true;
  t.best_width_index = best;
  const int half = kNumAngles / 2;  // 36: θ and θ + 180° are one 2-finger grasp
  bool on[kNumAngles / 2];
  bool all = true;
  for (int b = 0; b < half; ++b) {
    on[b] = f.test(b, best) || f.test(b + half, best);
    all = all && on[b];
  }
  double theta_deg = 0;
  if (!all) {
    int best_len = 0;
    double best_mid = 0;
    for (int s = 0; s < half; ++s) {
      if (!on[s] || on[(s + half - 1) % half]) continue;  // s starts a run
      int len = 0;
      while (len < half && on[(s + len) % half]) ++len;
      if (len > best_len) {
        best_len = len;
        best_mid = s + (len - 1) / 2.0;
      }
    }
    theta_deg = best_mid * kAngleStepDeg;
  }
  const auto cs = grconv_encode_angle(theta_deg * M_PI / 180);
  t.cos2 = float(cs[0]);
  t.sin2 = float(cs[1]);
  const double w_mm = w_min_mm + best / double(kNumWidths - 1) * (w_max_mm - w_min_mm);
  t.width = w_max_mm > 0 ? float(w_mm / w_max_mm) : 0.f;
  return t;
}

// ---- Model ----

GrConvNet GrConvNet::create(const GrConvMeta& meta) {
  nets::tune_process();
  if (meta.scene_px < 8 || meta.scene_px % 4 != 0)
    fail("GrConvNet::create: scene_px must be a multiple of 4 and >= 8, got ", meta.scene_px);
  if (!(meta.m_per_px > 0)) fail("GrConvNet::create: m_per_px must be > 0, got ", meta.m_per_px);
  if (!(meta.w_max_mm > 0)) fail("GrConvNet::create: w_max_mm must be > 0, got ", meta.w_max_mm);
  torch::manual_seed(meta.seed);
  GrConvNet n;
  n.impl_ = std::make_shared<Impl>();
  n.impl_->meta = meta;
  n.impl_->net = nets::GrNet();
  n.impl_->net->eval();
  return n;
}

const GrConvMeta& GrConvNet::meta() const {
  return impl_->meta;
}
GrConvMeta& GrConvNet::meta() {
  return impl_->meta;
}

int64_t GrConvNet::parameter_count() const {
  int64_t n = 0;
  for (const auto& p : impl_->net->parameters()) n += p.numel();
  return n;
}

void GrConvNet::save(const std::string& dir) const {
  torch::serialize::OutputArchive archive;
  impl_->net->save(archive);
  std::ostringstream buf;
  archive.save_to(buf);
  const GrConvMeta& m = impl_->meta;
  const json j = {{"format", "xgrasp-model"}, {"kind", kGrConvKind},
                  {"version", m.version},     {"mm_per_px", m.m_per_px * 1000},
                  {"scene_px", m.scene_px},   {"training_gripper", m.training_gripper},
                  {"w_min_mm", m.w_min_mm},   {"w_max_mm", m.w_max_mm},
                  {"seed", m.seed},           {"notes", m.notes}};
  model_files::write(dir, buf.str(), j, "GrConvNet::save");
}

GrConvNet GrConvNet::load(const std::string& dir) {
  const std::string meta_path = (fs::path(dir) / "model.json").string();
  const std::string weights_path = (fs::path(dir) / "weights.pt").string();
  const json j = model_files::read_meta(dir, "GrConvNet::load");
  GrConvMeta m;
  try {
    const std::string kind = j.value("kind", "xgrasp");
    if (kind != kGrConvKind)
      fail("GrConvNet::load: '", meta_path, "' has kind '", kind, "', expected '", kGrConvKind,
           "'");
    m.version = json_int<int>(j.at("version"));
    if (m.version != kGrConvFormatVersion)
      fail("GrConvNet::load: '", meta_path, "' has version ", m.version, ", this build reads ",
           kGrConvFormatVersion);
    m.m_per_px = j.at("mm_per_px").get<double>() / 1000;
    m.scene_px = json_int<int>(j.at("scene_px"));
    m.training_gripper = j.at("training_gripper").get<std::string>();
    m.w_min_mm = j.at("w_min_mm").get<double>();
    m.w_max_mm = j.at("w_max_mm").get<double>();
    m.seed = json_int_or(j, "seed", uint64_t(0));
    m.notes = j.value("notes", "");
  } catch (const json::exception& e) {
    fail("GrConvNet::load: '", meta_path, "': ", e.what());
  }
  const std::string weights = model_files::read_weights(dir, j, "GrConvNet::load");
  GrConvNet n;
  try {
    n = create(m);
  } catch (const Error& e) {
    fail("GrConvNet::load: '", meta_path, "': ", e.what());
  }
  try {
    std::istringstream in(weights);
    torch::serialize::InputArchive archive;
    archive.load_from(in);
    n.impl_->net->load(archive);
  } catch (const c10::Error& e) {
    fail("GrConvNet::load: '", weights_path,
         "' does not fit this network: ", std::string(e.what_without_backtrace()).substr(0, 300));
  }
  n.impl_->net->eval();
  return n;
}

GrConvMaps GrConvNet::maps(const Scene& scene) const {
  const GrConvMeta& m = impl_->meta;
  if (std::abs(scene.m_per_px - m.m_per_px) > 1e-12)
    fail("GrConvNet::maps: scene resolution ", scene.m_per_px * 1000,
         " mm/px does not match the model's ", m.m_per_px * 1000, " mm/px");
  if (scene.rows() != m.scene_px || scene.cols() != m.scene_px)
    fail("GrConvNet::maps: scene is ", scene.cols(), " x ", scene.rows(), " px, the model takes ",
         m.scene_px, " x ", m.scene_px);
  torch::NoGradGuard no_grad;
  const int rows = scene.rows(), cols = scene.cols();
  auto out = impl_->net->forward(to_tensor(scene_channels(scene), 1, 4, rows, cols)).contiguous();
  const float* p = out.data_ptr<float>();
  const size_t plane = size_t(rows) * cols;
  GrConvMaps maps;
  cv::Mat* mats[] = {&maps.quality, &maps.cos2, &maps.sin2, &maps.width};
  for (int k = 0; k < 4; ++k) {
    *mats[k] = cv::Mat(rows, cols, CV_32F);
    std::memcpy(mats[k]->data, p + k * plane, sizeof(float) * plane);
  }
  return maps;
}

namespace {

cv::Mat smoothed(const cv::Mat& m, double sigma) {
  if (!(sigma > 0)) return m;
  cv::Mat out;
  cv::GaussianBlur(m, out, cv::Size(0, 0), sigma, sigma, cv::BORDER_REPLICATE);
  return out;
}

}  // namespace

GrConvGrasp GrConvNet::predict_range(const Scene& scene, double w_min_m, double w_max_m,
                                     const GrConvPredictOptions& o, const char* what) const {
  if (o.width_margin < 0 || o.width_margin >= kNumWidths)
    fail(what, ": width_margin must be in [0, 11], got ", o.width_margin);
  if (o.quality_sigma_px < 0 || o.angle_sigma_px < 0 || o.width_sigma_px < 0)
    fail(what, ": smoothing sigmas must be >= 0, got ", o.quality_sigma_px, ", ", o.angle_sigma_px,
         ", ", o.width_sigma_px);
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  GrConvMaps m = maps(scene);
  const auto t1 = clock::now();
  cv::Mat q = smoothed(m.quality, o.quality_sigma_px);
  cv::Point best;
  double best_q = 0;
  cv::minMaxLoc(q, nullptr, &best_q, nullptr, &best);
  // Angle and width at the point only: smoothing there is a weighted sum over the neighbourhood,
  // so the whole maps need not be filtered.
  auto at = [&](const cv::Mat& map, double sigma) -> double {
    if (!(sigma > 0)) return map.at<float>(best.y, best.x);
    const int r = int(std::ceil(4 * sigma));
    double sum = 0, wsum = 0;
    for (int dy = -r; dy <= r; ++dy)
      for (int dx = -r; dx <= r; ++dx) {
        const int y = std::clamp(best.y + dy, 0, map.rows - 1);
        const int x = std::clamp(best.x + dx, 0, map.cols - 1);
        const double w = std::exp(-(dx * dx + dy * dy) / (2 * sigma * sigma));
        sum += w * map.at<float>(y, x);
        wsum += w;
      }
    return sum / wsum;
  };
  GrConvGrasp g;
  g.u = best.x;
  g.v = best.y;
  g.quality = float(best_q);
  g.angle_rad = grconv_decode_angle(at(m.cos2, o.angle_sigma_px), at(m.sin2, o.angle_sigma_px));
  g.angle_index = grconv_angle_index(g.angle_rad);
  g.width_mm = std::max(0.0, at(m.width, o.width_sigma_px)) * impl_->meta.w_max_mm;
  g.width_index = std::min(
      kNumWidths - 1, nearest_width_index(g.width_mm / 1000, w_min_m, w_max_m) + o.width_margin);
  const auto t2 = clock::now();
  g.net_ms = std::chrono::duration<double, std::milli>(t1 - t0).count();
  g.total_ms = std::chrono::duration<double, std::milli>(t2 - t0).count();
  return g;
}

GrConvGrasp GrConvNet::predict(const Scene& scene, const Atlas& atlas,
                               const GrConvPredictOptions& o) const {
  atlas.check_resolution(impl_->meta.m_per_px, "GrConvNet::predict");
  return predict_range(scene, atlas.w_min_m(), atlas.w_max_m(), o, "GrConvNet::predict");
}

GrConvGrasp GrConvNet::predict(const Scene& scene, const Gripper& gripper,
                               const GrConvPredictOptions& o) const {
  return predict_range(scene, gripper.w_min_m(), gripper.w_max_m(), o, "GrConvNet::predict");
}

// ---- Training ----

namespace {

// One labelled pixel: quality target, and angle and width targets when positive.
struct TargetPixel {
  int16_t u, v;
  bool positive;
  float cos2, sin2, width;
};

struct GrSample {
  Scene scene;  // rgb, height, valid (no object masks: the targets are computed)
  std::vector<TargetPixel> labelled;
  std::vector<std::array<int16_t, 2>> free;  // pixels far from every object: quality 0
};

GrSample make_sample(Scene scene, const LabelFile& l, const DatasetGripper& g,
                     const GrConvTrainOptions& o) {
  GrSample s;
  if (scene.objects.empty()) fail("train_grconvnet: scene '", scene.name, "' has no object masks");
  cv::Mat free = scene.objects == 0, dist;
  cv::distanceTransform(free, dist, cv::DIST_L2, 3);
  for (int v = 0; v < dist.rows; v += o.free_stride_px)
    for (int u = 0; u < dist.cols; u += o.free_stride_px)
      if (dist.at<float>(v, u) > o.free_distance_px) s.free.push_back({int16_t(u), int16_t(v)});
  for (size_t k = 0; k < l.points.size(); ++k) {
    const GrConvTarget t = grconv_point_target(l.feasible[k], g.w_min_mm, g.w_max_mm);
    s.labelled.push_back({l.points[k].u, l.points[k].v, t.positive, t.cos2, t.sin2, t.width});
  }
  scene.objects.release();
  scene.object_info.clear();
  s.scene = std::move(scene);
  return s;
}

// A batch as tensors: input (B, 4, n, n), targets (B, 4, n, n) = quality, cos 2θ, sin 2θ, width,
// masks (B, 2, n, n) = where the quality counts, where angle and width count. Sample k is turned
// by turns[k] quarter turns counter-clockwise as seen: pixel (u, v) -> (v, n - 1 - u) per turn,
// and θ -> θ + 90°, so (cos 2θ, sin 2θ) changes sign per turn.
void make_batch(const std::vector<const GrSample*>& batch, const std::vector<int>& turns,
                torch::Tensor& input, torch::Tensor& target, torch::Tensor& mask) {
  static const int codes[] = {0, cv::ROTATE_90_COUNTERCLOCKWISE, cv::ROTATE_180,
                              cv::ROTATE_90_CLOCKWISE};
  const int64_t B = int64_t(batch.size());
  const int rows = batch[0]->scene.rows(), cols = batch[0]->scene.cols();
  const size_t plane = size_t(rows) * cols;
  std::vector<float> in(size_t(B) * 4 * plane), tg(size_t(B) * 4 * plane, 0.f),
      mk(size_t(B) * 2 * plane, 0.f);
  for (int64_t b = 0; b < B; ++b) {
    const GrSample& s = *batch[size_t(b)];
    const int k = turns[size_t(b)];
    std::vector<float> ch;
    if (k == 0) {
      ch = scene_channels(s.scene);
    } else {
      Scene r = s.scene;
      for (cv::Mat* m : {&r.rgb, &r.height, &r.valid}) {
        cv::Mat t;
        cv::rotate(*m, t, codes[k]);
        *m = t;
      }
      ch = scene_channels(r);
    }
    std::copy(ch.begin(), ch.end(), in.begin() + long(size_t(b) * 4 * plane));
    auto turn = [&](int u, int v) {
      for (int t = 0; t < k; ++t) {
        const int old_u = u;
        u = v;
        v = cols - 1 - old_u;
      }
      return size_t(v) * cols + size_t(u);
    };
    const float sign = (k % 2) ? -1.f : 1.f;
    float* T = tg.data() + size_t(b) * 4 * plane;
    float* M = mk.data() + size_t(b) * 2 * plane;
    for (const auto& f : s.free) M[turn(f[0], f[1])] = 1;
    for (const auto& p : s.labelled) {
      const size_t i = turn(p.u, p.v);
      M[i] = 1;
      T[i] = p.positive ? 1.f : 0.f;
      M[plane + i] = p.positive ? 1.f : 0.f;
      T[plane + i] = p.positive ? sign * p.cos2 : 0.f;
      T[2 * plane + i] = p.positive ? sign * p.sin2 : 0.f;
      T[3 * plane + i] = p.positive ? p.width : 0.f;
    }
  }
  input = to_tensor(in, B, 4, rows, cols);
  target = to_tensor(tg, B, 4, rows, cols);
  mask = to_tensor(mk, B, 2, rows, cols);
}

struct Losses {
  torch::Tensor total, quality, angle, width;
};

Losses batch_losses(const torch::Tensor& pred, const torch::Tensor& target,
                    const torch::Tensor& mask) {
  auto l1 = [](const torch::Tensor& a, const torch::Tensor& b) {
    return torch::smooth_l1_loss(a, b, torch::Reduction::None);
  };
  auto mq = mask.narrow(1, 0, 1), mp = mask.narrow(1, 1, 1);
  auto nq = mq.sum().clamp_min(1), np = mp.sum().clamp_min(1);
  Losses L;
  L.quality = (l1(pred.narrow(1, 0, 1), target.narrow(1, 0, 1)) * mq).sum() / nq;
  L.angle = ((l1(pred.narrow(1, 1, 1), target.narrow(1, 1, 1)) +
              l1(pred.narrow(1, 2, 1), target.narrow(1, 2, 1))) *
             mp)
                .sum() /
            np;
  L.width = (l1(pred.narrow(1, 3, 1), target.narrow(1, 3, 1)) * mp).sum() / np;
  L.total = L.quality + L.angle + L.width;
  return L;
}

std::string losses_csv(const std::vector<GrConvEpochStats>& all) {
  std::ostringstream out;
  out.precision(17);  // exact round trip, so a resumed history equals the original
  out << "epoch,train,val,quality_train,quality_val,angle_train,angle_val,width_train,width_val,"
         "seconds\n";
  for (const auto& e : all)
    out << e.epoch << "," << e.train << "," << e.val << "," << e.quality_train << ","
        << e.quality_val << "," << e.angle_train << "," << e.angle_val << "," << e.width_train
        << "," << e.width_val << "," << e.seconds << "\n";
  return out.str();
}

std::vector<GrConvEpochStats> read_losses_csv(const std::string& path) {
  std::istringstream in(read_file(path, "train_grconvnet"));
  std::string line;
  std::getline(in, line);
  std::vector<GrConvEpochStats> out;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    GrConvEpochStats e;
    char c;
    std::istringstream f(line);
    f >> e.epoch >> c >> e.train >> c >> e.val >> c >> e.quality_train >> c >> e.quality_val >> c >>
        e.angle_train >> c >> e.angle_val >> c >> e.width_train >> c >> e.width_val >> c >>
        e.seconds;
    if (!f) fail("train_grconvnet: '", path, "' has a bad line: ", line);
    out.push_back(e);
  }
  return out;
}

}  // namespace

std::vector<GrConvEpochStats> train_grconvnet(
    const GrConvTrainOptions& o, const std::function<void(const GrConvEpochStats&)>& log) {
  if (o.epochs < 1) fail("train_grconvnet: epochs must be >= 1, got ", o.epochs);
  if (o.batch < 1) fail("train_grconvnet: batch must be >= 1, got ", o.batch);
  if (!(o.val_fraction >= 0 && o.val_fraction < 1))
    fail("train_grconvnet: val_fraction must be in [0, 1), got ", o.val_fraction);
  if (!(o.learning_rate > 0))
    fail("train_grconvnet: learning_rate must be > 0, got ", o.learning_rate);
  if (o.free_stride_px < 1)
    fail("train_grconvnet: free_stride_px must be >= 1, got ", o.free_stride_px);
  if (o.out_dir.empty()) fail("train_grconvnet: no output folder given");
  const DatasetParams p = read_dataset_params(o.data_dir);
  const DatasetGripper* g = nullptr;
  std::string names;
  for (const auto& dg : p.grippers) {
    if (dg.name == o.gripper) g = &dg;
    names += (names.empty() ? "" : ", ") + dg.name;
  }
  if (!g)
    fail("train_grconvnet: dataset '", o.data_dir, "' has no labels for gripper '", o.gripper,
         "' (it has ", names, ")");
  if (p.rows != p.cols)
    fail("train_grconvnet: scenes must be square, '", o.data_dir, "' has ", p.cols, " x ", p.rows);

  // The scenes with their targets (only the chosen gripper's labels are read).
  std::vector<GrSample> train, val;
  std::mt19937_64 split_rng(o.seed ^ 0x5851f42d4c957f2dULL);  // the XGrasp trainer's split
  for (int k = 0, used = 0; k < p.scenes && (o.max_scenes < 0 || used < o.max_scenes); ++k) {
    if (!scene_complete(o.data_dir, k)) continue;
    const fs::path d = fs::path(o.data_dir) / "scenes" / scene_dir_name(k);
    const std::string path = (d / ("labels-" + g->name + ".xgl")).string();
    LabelFile l = read_labels(path);
    Scene scene = load_dataset_scene(d.string());
    check_scene_labels(p, *g, scene, l, path);
    GrSample s = make_sample(std::move(scene), l, *g, o);
    const bool is_val = double(split_rng() >> 11) * 0x1.0p-53 < o.val_fraction;
    (is_val ? val : train).push_back(std::move(s));
    ++used;
  }
  if (train.empty()) fail("train_grconvnet: '", o.data_dir, "' has no complete training scene");

  GrConvMeta meta;
  meta.m_per_px = p.m_per_px;
  meta.scene_px = p.rows;
  meta.training_gripper = g->name;
  meta.w_min_mm = g->w_min_mm;
  meta.w_max_mm = g->w_max_mm;
  meta.seed = o.seed;
  GrConvNet model = GrConvNet::create(meta);
  torch::set_num_threads(o.threads > 0 ? o.threads
                                       : int(std::max(1u, std::thread::hardware_concurrency())));
  const std::string checkpoint = o.out_dir + ".checkpoint";
  // Refused before the first epoch rather than after it (a sandbox allows only its --out).
  gate_write(o.out_dir, "train");
  gate_write(checkpoint, "train");
  std::vector<GrConvEpochStats> history;
  int start_epoch = 1;
  if (o.resume && fs::exists(fs::path(checkpoint) / "model.json")) {
    model = GrConvNet::load(checkpoint);
    if (model.meta().training_gripper != g->name)
      fail("train_grconvnet: checkpoint '", checkpoint, "' learnt '", model.meta().training_gripper,
           "', not '", g->name, "'");
    history = read_losses_csv((fs::path(checkpoint) / "losses.csv").string());
    start_epoch = int(history.size()) + 1;
  }
  auto& net = model.impl()->net;
  torch::optim::Adam optimiser(net->parameters(), torch::optim::AdamOptions(o.learning_rate));
  if (start_epoch > 1) model_files::resume_optimiser(checkpoint, optimiser);

  int current_epoch = 0;
  auto run = [&](std::vector<GrSample>& samples, bool training, std::mt19937_64& rng,
                 GrConvEpochStats& e) {
    net->train(training);
    torch::AutoGradMode grad(training);
    std::vector<size_t> order(samples.size());
    std::iota(order.begin(), order.end(), 0);
    if (training) std::shuffle(order.begin(), order.end(), rng);
    const int steps = int((samples.size() + size_t(o.batch) - 1) / size_t(o.batch));
    double total = 0, quality = 0, angle = 0, width = 0;
    int n = 0;
    for (int step = 0; step < steps; ++step) {
      std::vector<const GrSample*> batch;
      std::vector<int> turns;
      for (size_t k = size_t(step) * o.batch;
           k < std::min(order.size(), size_t(step + 1) * o.batch); ++k) {
        batch.push_back(&samples[order[k]]);
        turns.push_back(training ? int(rng() % 4) : 0);
      }
      torch::Tensor input, target, mask;
      make_batch(batch, turns, input, target, mask);
      Losses L = batch_losses(net->forward(input), target, mask);
      if (training) {
        optimiser.zero_grad();
        L.total.backward();
        optimiser.step();
      }
      total += L.total.item<double>();
      quality += L.quality.item<double>();
      angle += L.angle.item<double>();
      width += L.width.item<double>();
      ++n;
      if (o.on_step) {
        GrConvTrainProgress pr;
        pr.epoch = current_epoch;
        pr.epochs = o.epochs;
        pr.step = step + 1;
        pr.steps = steps;
        pr.validation = !training;
        pr.loss = total / n;
        o.on_step(pr);
      }
      model_files::stop_if_asked("train_grconvnet", checkpoint, current_epoch);
    }
    const double d = std::max(n, 1);
    (training ? e.train : e.val) = total / d;
    (training ? e.quality_train : e.quality_val) = quality / d;
    (training ? e.angle_train : e.angle_val) = angle / d;
    (training ? e.width_train : e.width_val) = width / d;
  };

  for (int epoch = start_epoch; epoch <= o.epochs; ++epoch) {
    const auto t0 = std::chrono::steady_clock::now();
    current_epoch = epoch;
    // A fresh generator per epoch (and the scenes in their loading order before the shuffle), so a
    // resumed run draws what an uninterrupted one would.
    std::mt19937_64 rng(o.seed * 1000003ULL + uint64_t(epoch));
    GrConvEpochStats e;
    e.epoch = epoch;
    run(train, true, rng, e);
    if (!val.empty()) run(val, false, rng, e);
    net->eval();
    e.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    history.push_back(e);
    // Checkpoint: model, optimiser and losses together (folder written, then renamed).
    model.save(checkpoint + ".part");
    model_files::finish_checkpoint(checkpoint, optimiser, losses_csv(history), "train_grconvnet");
    if (log) log(e);
  }
  model.save(o.out_dir);
  write_file_atomic((fs::path(o.out_dir) / "losses.csv").string(), losses_csv(history));
  return history;
}

}  // namespace xg
