#include "core/model/model.h"

#include <unistd.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <numeric>
#include <sstream>

#include "core/common/error.h"
#include "core/common/hash.h"
#include "core/io/atomic_file.h"
#include "core/io/json_int.h"
#include "core/model/model_files.h"
#include "core/model/model_impl.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace xg {

torch::Tensor to_tensor(const std::vector<float>& data, int64_t n, int64_t c, int64_t h,
                        int64_t w) {
  if (int64_t(data.size()) != n * c * h * w)
    fail("to_tensor: ", data.size(), " values for a ", n, "x", c, "x", h, "x", w, " tensor");
  return torch::from_blob(const_cast<float*>(data.data()), {n, c, h, w}, torch::kFloat32).clone();
}

void GraspModel::Impl::check(const Scene& scene, const Atlas& atlas, const char* what) const {
  if (std::abs(scene.m_per_px - meta.m_per_px) > 1e-12)
    fail(what, ": scene resolution ", scene.m_per_px * 1000, " mm/px does not match the model's ",
         meta.m_per_px * 1000, " mm/px");
  atlas.check_resolution(meta.m_per_px, what);
  if (scene.rows() != meta.scene_px || scene.cols() != meta.scene_px)
    fail(what, ": scene is ", scene.cols(), " x ", scene.rows(), " px, the model takes ",
         meta.scene_px, " x ", meta.scene_px);
}

torch::nn::Module& GraspModel::Impl::awp_module() const {
  if (meta.awp_aligned) return const_cast<aligned::AlignedAwpImpl&>(*aligned);
  return const_cast<nets::AwpImpl&>(*awp);
}

GraspModel::Impl::GripperFeatures GraspModel::Impl::gripper_features(const Atlas& atlas) const {
  const std::pair<uint64_t, int64_t> key{atlas.gripper_hash(),
                                         std::llround(atlas.m_per_px() * 1e9)};
  {
    std::lock_guard<std::mutex> lock(cache_mutex);
    auto it = gripper_cache.find(key);
    if (it != gripper_cache.end()) return it->second;
  }
  auto canvas_data = gripper_canvas(atlas, meta.scene_px, meta.scene_px);
  select_gripper_channels(canvas_data, 1, size_t(meta.scene_px) * meta.scene_px,
                          meta.gripper_channels);
  auto canvas = to_tensor(canvas_data, 1, 2, meta.scene_px, meta.scene_px);
  GripperFeatures feats;
  {
    torch::NoGradGuard no_grad;
    if (meta.awp_aligned) {
      feats.index = std::make_shared<const aligned::GripperIndex>(aligned::gripper_index(atlas));
    } else {
      auto image_data = awp_gripper_images(atlas, meta.crop_px, meta.downsample);
      select_gripper_channels(image_data, kNumWidths, size_t(meta.crop_px) * meta.crop_px,
                              meta.gripper_channels);
      auto images = to_tensor(image_data, kNumWidths, 2, meta.crop_px, meta.crop_px);
      feats.awp = const_cast<nets::AwpImpl&>(*awp).gripper_features(images);
    }
    feats.gpp = const_cast<nets::GppImpl&>(*gpp).gripper_features(canvas);
  }
  std::lock_guard<std::mutex> lock(cache_mutex);
  gripper_cache[key] = feats;
  return feats;
}

torch::Tensor GraspModel::Impl::gpp_logits(const Scene& scene, const Atlas& atlas) const {
  auto s = to_tensor(scene_channels(scene), 1, 4, scene.rows(), scene.cols());
  return const_cast<nets::GppImpl&>(*gpp).forward(s, gripper_features(atlas).gpp);
}

nets::AwpFeatures GraspModel::Impl::scene_features(const Scene& scene, int u, int v,
                                                   const std::vector<int64_t>& angles) const {
  const int p = kAwpPatchPx;
  auto patch = to_tensor(awp_scene_patch(scene, u, v, p, kAwpPatchDownsample), 1, 4, p, p);
  auto index = torch::tensor(angles, torch::kLong);
  auto crops = nets::turn_crops(patch, angle_grid.index_select(0, index),
                                torch::zeros({int64_t(angles.size())}, torch::kLong));
  return const_cast<nets::AwpImpl&>(*awp).scene_features(crops);
}

GraspModel GraspModel::create(const ModelMeta& meta) {
  nets::tune_process();
  if (meta.awp_aligned && meta.awp_overlap)
    fail("GraspModel::create: awp_aligned and awp_overlap are two kinds of AWP; set one");
  if (meta.crop_px != kAwpCropPx || meta.downsample != kAwpDownsample ||
      meta.embedding != kEmbeddingDim || meta.angles != kNumAngles || meta.widths != kNumWidths)
    fail("GraspModel::create: this build supports crop ", kAwpCropPx, ", downsample ",
         kAwpDownsample, ", embedding ", kEmbeddingDim, ", 72 x 12 actions");
  torch::manual_seed(meta.seed);
  // Every model so far, the shipped one included, drew its weights after two discarded draws
  // (a GPP and an additive AWP, once default members of Impl). Keep them: without them the same
  // seed gives other weights, and TRAINING.md's command would no longer rebuild the model.
  nets::Gpp();
  nets::Awp(false);
  GraspModel m;
  m.impl_ = std::make_shared<Impl>();
  m.impl_->meta = meta;
  m.impl_->gpp = nets::Gpp();
  if (meta.awp_aligned)
    m.impl_->aligned = aligned::AlignedAwp();
  else
    m.impl_->awp = nets::Awp(meta.awp_overlap);
  m.impl_->gpp->eval();
  m.impl_->awp_module().eval();
  // grid_sample coordinates (align_corners = false): patch pixel x -> (2 x + 1) / P - 1.
  std::vector<float> grid;
  for (int i = 0; i < kNumAngles; ++i)
    for (int gy = 0; gy < kAwpGrid; ++gy)
      for (int gx = 0; gx < kAwpGrid; ++gx) {
        auto pt = awp_grid_point(i, gx, gy, kAwpGrid, kAwpCellPx, kAwpPatchPx);
        grid.push_back(float((2 * pt[0] + 1) / kAwpPatchPx - 1));
        grid.push_back(float((2 * pt[1] + 1) / kAwpPatchPx - 1));
      }
  m.impl_->angle_grid =
      torch::from_blob(grid.data(), {kNumAngles, kAwpGrid, kAwpGrid, 2}, torch::kFloat32).clone();
  return m;
}

const ModelMeta& GraspModel::meta() const {
  return impl_->meta;
}
ModelMeta& GraspModel::meta() {
  return impl_->meta;
}

std::pair<int64_t, int64_t> GraspModel::parameter_counts() const {
  auto count = [](const torch::nn::Module& m) {
    int64_t n = 0;
    for (const auto& p : m.parameters()) n += p.numel();
    return n;
  };
  return {count(*impl_->gpp), count(impl_->awp_module())};
}

namespace {

json meta_json(const ModelMeta& m) {
  return {{"format", "xgrasp-model"},
          {"version", m.awp_aligned   ? 3
                      : m.awp_overlap ? 2
                                      : 1},
          {"mm_per_px", m.m_per_px * 1000},
          {"scene_px", m.scene_px},
          {"awp_crop_px", m.crop_px},
          {"awp_downsample", m.downsample},
          {"angles", m.angles},
          {"widths", m.widths},
          {"embedding", m.embedding},
          {"training_grippers", m.training_grippers},
          {"prototype", m.prototype},
          {"seed", m.seed},
          {"gripper_channels", m.gripper_channels},
          {"awp_overlap", m.awp_overlap},
          {"awp_fusion", awp_fusion_name(m)},
          {"notes", m.notes}};
}

}  // namespace

void GraspModel::save(const std::string& dir) const {
  torch::serialize::OutputArchive gpp_archive, awp_archive, archive;
  impl_->gpp->save(gpp_archive);
  impl_->awp_module().save(awp_archive);
  archive.write("gpp", gpp_archive);
  archive.write("awp", awp_archive);
  std::ostringstream buf;
  archive.save_to(buf);
  model_files::write(dir, buf.str(), meta_json(impl_->meta), "GraspModel::save");
}

GraspModel GraspModel::load(const std::string& dir) {
  const std::string meta_path = (fs::path(dir) / "model.json").string();
  const std::string weights_path = (fs::path(dir) / "weights.pt").string();
  const json j = model_files::read_meta(dir, "GraspModel::load");
  ModelMeta m;
  try {
    if (j.contains("kind") && j.at("kind") != "xgrasp")
      fail("GraspModel::load: '", meta_path, "' holds a ", j.at("kind").dump(),
           " network, not an XGrasp model (GPP + AWP)");
    m.version = json_int<int>(j.at("version"));
    if (m.version < 1 || m.version > kModelFormatVersion)
      fail("GraspModel::load: '", meta_path, "' has model version ", m.version,
           ", this build reads 1 to ", kModelFormatVersion);
    m.m_per_px = j.at("mm_per_px").get<double>() / 1000;
    m.scene_px = json_int<int>(j.at("scene_px"));
    m.crop_px = json_int<int>(j.at("awp_crop_px"));
    m.downsample = json_int<int>(j.at("awp_downsample"));
    m.angles = json_int<int>(j.at("angles"));
    m.widths = json_int<int>(j.at("widths"));
    m.embedding = json_int<int>(j.at("embedding"));
    m.training_grippers = j.at("training_grippers").get<std::vector<std::string>>();
    m.prototype = j.at("prototype").get<std::vector<float>>();
    m.seed = json_int_or(j, "seed", uint64_t(0));
    m.notes = j.value("notes", "");
    m.gripper_channels = j.value("gripper_channels", "both");
    m.awp_overlap = j.value("awp_overlap", false);
    m.awp_aligned = j.value("awp_fusion", "") == "aligned";
    if (m.awp_overlap != (m.version == 2) || m.awp_aligned != (m.version == 3))
      fail("GraspModel::load: '", meta_path, "' has model version ", m.version,
           " with awp_overlap ", m.awp_overlap ? "true" : "false", " and awp_fusion ",
           j.value("awp_fusion", "(none)"),
           "; version 3 is the aligned AWP, 2 the AWP with the overlap term, 1 the additive one");
    if (m.gripper_channels != "both" && m.gripper_channels != "mask" &&
        m.gripper_channels != "path")
      fail("GraspModel::load: '", meta_path, "' has gripper_channels '", m.gripper_channels,
           "', expected both, mask or path");
  } catch (const json::exception& e) {
    fail("GraspModel::load: '", meta_path, "': ", e.what());
  }
  if (m.angles != kNumAngles || m.widths != kNumWidths)
    fail("GraspModel::load: '", meta_path, "' has a ", m.angles, " x ", m.widths,
         " action space, expected 72 x 12");
  if (m.embedding != kEmbeddingDim || m.crop_px != kAwpCropPx || m.downsample != kAwpDownsample)
    fail("GraspModel::load: '", meta_path, "' has embedding ", m.embedding, ", crop ", m.crop_px,
         ", downsample ", m.downsample, "; this build has ", kEmbeddingDim, ", ", kAwpCropPx, ", ",
         kAwpDownsample);
  if (!m.prototype.empty() && m.prototype.size() != size_t(kEmbeddingDim))
    fail("GraspModel::load: '", meta_path, "' has a prototype of ", m.prototype.size(),
         " values, expected ", kEmbeddingDim);
  const std::string weights = model_files::read_weights(dir, j, "GraspModel::load");
  GraspModel model = create(m);
  try {
    std::istringstream in(weights);
    torch::serialize::InputArchive archive, gpp_archive, awp_archive;
    archive.load_from(in);
    archive.read("gpp", gpp_archive);
    archive.read("awp", awp_archive);
    model.impl_->gpp->load(gpp_archive);
    model.impl_->awp_module().load(awp_archive);
    // Module::load ignores weights it has no place for: an AWP with the overlap term read as
    // one without would load and silently drop the term.
    std::vector<std::string> expected;
    const torch::nn::Module& awp = model.impl_->awp_module();
    for (const auto& child : awp.named_children()) expected.push_back(child.key());
    for (const auto& p : awp.named_parameters(false)) expected.push_back(p.key());
    for (const auto& b : awp.named_buffers(false)) expected.push_back(b.key());
    for (const std::string& key : awp_archive.keys())
      if (std::find(expected.begin(), expected.end(), key) == expected.end())
        fail("GraspModel::load: '", weights_path, "' has AWP weights '", key,
             "' that this model (awp_overlap ", m.awp_overlap ? "true" : "false", ", awp_fusion ",
             awp_fusion_name(m), " in model.json) does not have");
  } catch (const c10::Error& e) {
    fail("GraspModel::load: '", weights_path,
         "' does not fit this model: ", std::string(e.what_without_backtrace()).substr(0, 300));
  }
  model.impl_->gpp->eval();
  model.impl_->awp_module().eval();
  return model;
}

cv::Mat GraspModel::heatmap(const Scene& scene, const Atlas& atlas) const {
  impl_->check(scene, atlas, "GraspModel::heatmap");
  torch::NoGradGuard no_grad;
  auto prob = torch::sigmoid(impl_->gpp_logits(scene, atlas)).squeeze().contiguous();
  cv::Mat out(scene.rows(), scene.cols(), CV_32F);
  std::memcpy(out.data, prob.data_ptr<float>(),
              sizeof(float) * size_t(scene.rows()) * scene.cols());
  return out;
}

torch::Tensor GraspModel::Impl::aligned_maps(const Scene& scene) const {
  auto s = to_tensor(aligned::scene_channels(scene), 1, aligned::kSceneChannels, scene.rows(),
                     scene.cols());
  return const_cast<aligned::AlignedAwpImpl&>(*aligned).scene_maps(s);
}

AwpOutput GraspModel::awp(const Scene& scene, int u, int v, const Atlas& atlas) const {
  impl_->check(scene, atlas, "GraspModel::awp");
  if (u < 0 || v < 0 || u >= scene.cols() || v >= scene.rows())
    fail("GraspModel::awp: grasp point (", u, ", ", v, ") is outside the ", scene.cols(), " x ",
         scene.rows(), " scene");
  torch::NoGradGuard no_grad;
  if (impl_->meta.awp_aligned) return impl_->aligned_at(impl_->aligned_maps(scene), u, v, atlas);
  std::vector<int64_t> angles(kNumAngles);
  std::iota(angles.begin(), angles.end(), 0);
  auto sf = impl_->scene_features(scene, u, v, angles);
  auto gf = impl_->gripper_features(atlas).awp;
  return impl_->ranked(impl_->awp->all_pairs(sf, gf));  // row i * 12 + j
}

AwpOutput GraspModel::Impl::aligned_at(const torch::Tensor& maps, int u, int v,
                                       const Atlas& atlas) const {
  auto index = gripper_features(atlas).index;
  return ranked(const_cast<aligned::AlignedAwpImpl&>(*aligned).embed(maps, u, v, *index,
                                                                     meta.gripper_channels));
}

AwpOutput GraspModel::Impl::ranked(const torch::Tensor& embeddings) const {
  auto emb = embeddings.contiguous();
  AwpOutput out;
  out.embeddings.assign(emb.data_ptr<float>(), emb.data_ptr<float>() + emb.numel());
  if (!meta.prototype.empty()) {
    auto proto = torch::from_blob(const_cast<float*>(meta.prototype.data()), {1, kEmbeddingDim},
                                  torch::kFloat32);
    auto d = (emb - proto).pow(2).sum(1).contiguous();
    out.distance.assign(d.data_ptr<float>(), d.data_ptr<float>() + d.numel());
    out.ranking.resize(kNumActions);
    std::iota(out.ranking.begin(), out.ranking.end(), 0);
    std::stable_sort(out.ranking.begin(), out.ranking.end(), [&](int a, int b) {
      return out.distance[size_t(a)] < out.distance[size_t(b)];
    });
  }
  return out;
}

std::vector<std::array<int, 2>> heatmap_peaks(const cv::Mat& heat, int count, double spacing_px) {
  std::vector<int> order(size_t(heat.rows) * heat.cols);
  std::iota(order.begin(), order.end(), 0);
  const float* h = heat.ptr<float>();
  const size_t keep = std::min(order.size(), size_t(std::max(count, 1)) * 400);
  std::partial_sort(order.begin(), order.begin() + long(keep), order.end(),
                    [&](int a, int b) { return h[a] > h[b] || (h[a] == h[b] && a < b); });
  std::vector<std::array<int, 2>> peaks;
  for (size_t k = 0; k < keep && int(peaks.size()) < count; ++k) {
    const int u = order[k] % heat.cols, v = order[k] / heat.cols;
    bool near = false;
    for (const auto& p : peaks) near = near || std::hypot(p[0] - u, p[1] - v) < spacing_px;
    if (!near) peaks.push_back({u, v});
  }
  return peaks;
}

Prediction GraspModel::predict(const Scene& scene, const Atlas& atlas,
                               const PredictOptions& o) const {
  if (o.points < 1 || o.top_k < 1)
    fail("GraspModel::predict: points and top_k must be >= 1, got ", o.points, " and ", o.top_k);
  if (o.width_margin < 0 || o.width_margin >= kNumWidths)
    fail("GraspModel::predict: width_margin must be in [0, 11], got ", o.width_margin);
  if (o.pick != "window" && o.pick != "nearest")
    fail("GraspModel::predict: pick must be window or nearest, got '", o.pick, "'");
  if (o.angle_window < 0 || o.angle_window > kNumAngles / 2 - 1)
    fail("GraspModel::predict: angle_window must be in [0, ", kNumAngles / 2 - 1, "], got ",
         o.angle_window);
  if (o.heat_blur_px < 0 || o.heat_blur_px > 32)
    fail("GraspModel::predict: heat_blur_px must be in [0, 32], got ", o.heat_blur_px);
  if (o.rank != "distance" && o.rank != "score")
    fail("GraspModel::predict: rank must be distance or score, got '", o.rank, "'");
  if (impl_->meta.prototype.empty())
    fail("GraspModel::predict: the model has no prototype (it was never trained)");
  using clock = std::chrono::steady_clock;
  nets::adapt_threads();
  const auto t0 = clock::now();
  Prediction out;
  out.heatmap = heatmap(scene, atlas);
  const auto t1 = clock::now();
  // The aligned AWP's scene maps serve every point.
  torch::Tensor maps;
  if (impl_->meta.awp_aligned) {
    torch::NoGradGuard no_grad;
    maps = impl_->aligned_maps(scene);
  }
  std::vector<GraspCandidate> all;
  const bool by_distance = o.rank == "distance";
  auto better = [by_distance](const GraspCandidate& a, const GraspCandidate& b) {
    if (by_distance && a.distance != b.distance) return a.distance < b.distance;
    return a.score > b.score;
  };
  // A buffer of its own: blurring into a header of out.heatmap would blur the heatmap itself.
  cv::Mat peak_source = out.heatmap;
  if (o.heat_blur_px > 0) {
    const int side = 2 * o.heat_blur_px + 1;
    peak_source = cv::Mat();
    cv::blur(out.heatmap, peak_source, cv::Size(side, side), cv::Point(-1, -1),
             cv::BORDER_CONSTANT);
  }
  // Unseen space is never a target (docs/design.md "Real cameras"): unmeasured pixels rank below
  // every measured one, and a peak on one is never taken. With no measured pixel at all there
  // is then no candidate.
  const bool masked =
      !scene.valid.empty() && cv::countNonZero(scene.valid) < scene.valid.rows * scene.valid.cols;
  if (masked) {
    if (peak_source.data == out.heatmap.data) peak_source = peak_source.clone();
    peak_source.setTo(-1.f, scene.valid == 0);
  }
  std::vector<std::array<int, 2>> peaks = heatmap_peaks(peak_source, o.points, o.peak_spacing_px);
  if (masked)
    peaks.erase(std::remove_if(peaks.begin(), peaks.end(),
                               [&](const std::array<int, 2>& p) {
                                 return scene.valid.at<uint8_t>(p[1], p[0]) == 0;
                               }),
                peaks.end());
  const int per_point = std::min(o.top_k, kNumActions);
  size_t best = 0;  // the best point's first candidate in `all`
  for (const auto& p : peaks) {
    AwpOutput a;
    if (maps.defined()) {
      torch::NoGradGuard no_grad;
      a = impl_->aligned_at(maps, p[0], p[1], atlas);
    } else {
      a = awp(scene, p[0], p[1], atlas);
    }
    const float heat = out.heatmap.at<float>(p[1], p[0]);
    const size_t first = all.size();  // this point's best candidate
    auto add = [&](int angle, int awp_width, float distance) {
      GraspCandidate c;
      c.u = p[0];
      c.v = p[1];
      c.angle_index = angle;
      c.awp_width_index = awp_width;
      c.width_index = std::min(kNumWidths - 1, awp_width + o.width_margin);
      c.heat = heat;
      c.distance = distance;
      c.score = heat * std::max(0.f, 1 - distance / 4);
      all.push_back(c);
    };
    if (o.pick == "window") {
      for (const WindowPick& w :
           window_ranking(a.distance, o.width_margin, o.angle_window, per_point))
        add(w.angle_index, w.awp_width_index, w.distance);
    } else {
      for (int r = 0; r < per_point; ++r) {
        const int action = a.ranking[size_t(r)];
        add(action / kNumWidths, action % kNumWidths, a.distance[size_t(action)]);
      }
    }
    if (first == 0 || better(all[first], all[best])) {
      best = first;
      out.awp = std::move(a);
    }
  }
  std::stable_sort(all.begin(), all.end(), better);
  all.resize(std::min(all.size(), size_t(o.top_k)));
  out.candidates = std::move(all);
  const auto t2 = clock::now();
  out.gpp_ms = std::chrono::duration<double, std::milli>(t1 - t0).count();
  out.awp_ms = std::chrono::duration<double, std::milli>(t2 - t1).count();
  out.total_ms = std::chrono::duration<double, std::milli>(t2 - t0).count();
  return out;
}

}  // namespace xg
