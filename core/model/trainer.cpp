#include "core/model/trainer.h"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <random>
#include <sstream>

#include <opencv2/imgproc.hpp>
#include "core/common/error.h"
#include "core/dataset/dataset.h"
#include "core/dataset/label_file.h"
#include "core/io/atomic_file.h"

#include "core/model/model_impl.h"

namespace fs = std::filesystem;

namespace xg {

namespace {

struct Sample {
  Scene scene;
  std::vector<LabelFile> labels;  // per dataset gripper
};

// GPP target and loss mask at scene size: labelled points, and pixels far from every object.
void gpp_targets(const Sample& s, size_t g, torch::Tensor& target, torch::Tensor& mask) {
  const int rows = s.scene.rows(), cols = s.scene.cols();
  target = torch::zeros({1, 1, rows, cols});
  mask = torch::zeros({1, 1, rows, cols});
  auto t = target.accessor<float, 4>();
  auto m = mask.accessor<float, 4>();
  // Far from objects (beyond 30 px): nothing to grasp; every 4th pixel keeps the classes balanced.
  cv::Mat free = s.scene.objects == 0, dist;
  cv::distanceTransform(free, dist, cv::DIST_L2, 3);
  for (int v = 0; v < rows; v += 4)
    for (int u = 0; u < cols; u += 4)
      if (dist.at<float>(v, u) > 30) m[0][0][v][u] = 1;
  const LabelFile& l = s.labels[g];
  for (size_t k = 0; k < l.points.size(); ++k) {
    m[0][0][l.points[k].v][l.points[k].u] = 1;
    t[0][0][l.points[k].v][l.points[k].u] = l.feasible[k].any() ? 1.f : 0.f;
  }
}

struct Triplet {
  int point;
  int anchor, positive, negative;  // actions i * 12 + j
};

std::vector<Triplet> sample_triplets(const LabelFile& l, int count, std::mt19937_64& rng) {
  std::vector<int> candidates;
  for (size_t k = 0; k < l.points.size(); ++k) {
    int n = l.feasible[k].count();
    if (n >= 2 && n < kNumActions) candidates.push_back(int(k));
  }
  std::vector<Triplet> out;
  if (candidates.empty()) return out;
  for (int t = 0; t < count; ++t) {
    const int p = candidates[rng() % candidates.size()];
    const ActionSet& f = l.feasible[size_t(p)];
    std::vector<int> best, good, bad;
    int best_j = kNumWidths;
    for (int a = 0; a < kNumActions; ++a)
      if (f.test(a / kNumWidths, a % kNumWidths)) best_j = std::min(best_j, a % kNumWidths);
    for (int a = 0; a < kNumActions; ++a) {
      if (!f.test(a / kNumWidths, a % kNumWidths)) {
        bad.push_back(a);
        continue;
      }
      good.push_back(a);
      if (a % kNumWidths == best_j) best.push_back(a);
    }
    int anchor = best[rng() % best.size()];
    int positive = anchor;
    while (positive == anchor) positive = good[rng() % good.size()];
    out.push_back({p, anchor, positive, bad[rng() % bad.size()]});
  }
  return out;
}

std::string csv(const std::vector<EpochStats>& all) {
  std::ostringstream out;
  out.precision(17);  // exact round trip, so a resumed history equals the original
  out << "epoch,gpp_train,gpp_val,awp_train,awp_val,seconds\n";
  for (const auto& e : all)
    out << e.epoch << "," << e.gpp_train << "," << e.gpp_val << "," << e.awp_train << ","
        << e.awp_val << "," << e.seconds << "\n";
  return out.str();
}

}  // namespace

std::vector<EpochStats> train_model(const TrainOptions& o,
                                    const std::map<std::string, const Atlas*>& atlases,
                                    const std::function<void(const EpochStats&)>& log) {
  if (o.epochs < 1) fail("train_model: epochs must be >= 1, got ", o.epochs);
  if (!(o.val_fraction >= 0 && o.val_fraction < 1))
    fail("train_model: val_fraction must be in [0, 1)");
  if (o.threads > 0) torch::set_num_threads(o.threads);
  DatasetParams p = read_dataset_params(o.data_dir);
  std::vector<const Atlas*> atlas_of;
  std::vector<std::string> names;
  for (const auto& g : p.grippers) {
    auto it = atlases.find(g.name);
    if (it == atlases.end()) fail("train_model: no atlas given for dataset gripper '", g.name, "'");
    it->second->check_resolution(p.m_per_px, "train_model");
    atlas_of.push_back(it->second);
    names.push_back(g.name);
  }
  // Load the scenes (small enough to keep in memory for datasets that train on one machine).
  std::vector<Sample> train, val;
  std::mt19937_64 split_rng(o.seed ^ 0x5851f42d4c957f2dULL);
  for (int k = 0, used = 0; k < p.scenes && (o.max_scenes < 0 || used < o.max_scenes); ++k) {
    if (!scene_complete(o.data_dir, k)) continue;
    const fs::path d = fs::path(o.data_dir) / "scenes" / scene_dir_name(k);
    Sample s{load_scene(d.string()), {}};
    for (const auto& n : names)
      s.labels.push_back(read_labels((d / ("labels-" + n + ".xgl")).string()));
    const bool is_val = double(split_rng() >> 11) * 0x1.0p-53 < o.val_fraction;
    (is_val ? val : train).push_back(std::move(s));
    ++used;
  }
  if (train.empty()) fail("train_model: '", o.data_dir, "' has no complete training scene");

  const std::string checkpoint = o.out_dir + ".checkpoint";
  ModelMeta meta;
  meta.m_per_px = p.m_per_px;
  meta.scene_px = p.rows;
  meta.seed = o.seed;
  meta.training_grippers = names;
  GraspModel model = GraspModel::create(meta);
  std::vector<EpochStats> history;
  int start_epoch = 1;
  if (o.resume && fs::exists(fs::path(checkpoint) / "model.json")) {
    model = GraspModel::load(checkpoint);
    std::istringstream in(read_file((fs::path(checkpoint) / "losses.csv").string(), "train_model"));
    std::string line;
    std::getline(in, line);
    while (std::getline(in, line)) {
      EpochStats e;
      char c;
      std::istringstream f(line);
      f >> e.epoch >> c >> e.gpp_train >> c >> e.gpp_val >> c >> e.awp_train >> c >> e.awp_val >>
          c >> e.seconds;
      history.push_back(e);
    }
    start_epoch = int(history.size()) + 1;
  }
  auto& impl = *model.impl();
  std::vector<torch::Tensor> params = impl.gpp->parameters();
  for (const auto& t : impl.awp->parameters()) params.push_back(t);
  torch::optim::Adam optimiser(params, torch::optim::AdamOptions(o.learning_rate));
  if (start_epoch > 1 && fs::exists(fs::path(checkpoint) / "optimiser.pt")) {
    torch::serialize::InputArchive a;
    a.load_from((fs::path(checkpoint) / "optimiser.pt").string());
    optimiser.load(a);
  }

  auto run_epoch = [&](std::vector<Sample>& samples, bool training, std::mt19937_64& rng,
                       double& gpp_loss, double& awp_loss, torch::Tensor* anchor_sum,
                       int64_t* anchors) {
    impl.gpp->train(training);
    impl.awp->train(training);
    torch::AutoGradMode grad(training);
    double gl = 0, al = 0;
    int gn = 0, an = 0;
    for (auto& s : samples) {
      for (size_t g = 0; g < names.size(); ++g) {
        impl.gripper_cache.clear();  // the gripper encoder changes while training
        const Atlas& atlas = *atlas_of[g];
        auto scene_t = to_tensor(scene_channels(s.scene), 1, 4, s.scene.rows(), s.scene.cols());
        auto grip_t = to_tensor(gripper_canvas(atlas, s.scene.rows(), s.scene.cols()), 1, 2,
                                s.scene.rows(), s.scene.cols());
        torch::Tensor target, mask;
        gpp_targets(s, g, target, mask);
        auto logits = impl.gpp->forward(scene_t, grip_t);
        auto bce =
            torch::binary_cross_entropy_with_logits(logits, target, {}, {}, torch::Reduction::None);
        auto loss_gpp = (bce * mask).sum() / mask.sum().clamp_min(1);
        torch::Tensor loss = loss_gpp;
        gl += loss_gpp.item<double>();
        ++gn;
        auto triplets = sample_triplets(s.labels[g], o.points_per_scene, rng);
        if (!triplets.empty()) {
          const int c = impl.meta.crop_px;
          auto gf = impl.awp->gripper_features(
              to_tensor(awp_gripper_images(atlas, c, impl.meta.downsample), kNumWidths, 2, c, c));
          std::vector<torch::Tensor> a_emb, p_emb, n_emb;
          for (const Triplet& t : triplets) {
            const auto& pt = s.labels[g].points[size_t(t.point)];
            // Only the three angles this triplet needs.
            auto sf = impl.scene_features(
                s.scene, pt.u, pt.v,
                {t.anchor / kNumWidths, t.positive / kNumWidths, t.negative / kNumWidths});
            auto si = torch::tensor({0, 1, 2}, torch::kLong);
            auto gi = torch::tensor(
                {t.anchor % kNumWidths, t.positive % kNumWidths, t.negative % kNumWidths},
                torch::kLong);
            auto e = impl.awp->pair(sf, gf, si, gi);
            a_emb.push_back(e[0]);
            p_emb.push_back(e[1]);
            n_emb.push_back(e[2]);
          }
          auto A = torch::stack(a_emb), P = torch::stack(p_emb), N = torch::stack(n_emb);
          auto loss_awp =
              torch::relu((A - P).pow(2).sum(1) - (A - N).pow(2).sum(1) + o.margin).mean();
          loss = loss + loss_awp;
          al += loss_awp.item<double>();
          ++an;
          if (anchor_sum) {
            *anchor_sum += A.detach().sum(0);
            *anchors += A.size(0);
          }
        }
        if (training) {
          optimiser.zero_grad();
          loss.backward();
          optimiser.step();
        }
      }
    }
    gpp_loss = gn ? gl / gn : 0;
    awp_loss = an ? al / an : 0;
  };

  for (int epoch = start_epoch; epoch <= o.epochs; ++epoch) {
    const auto t0 = std::chrono::steady_clock::now();
    std::mt19937_64 rng(o.seed * 1000003ULL + uint64_t(epoch));
    std::shuffle(train.begin(), train.end(), rng);
    EpochStats e;
    e.epoch = epoch;
    torch::Tensor anchor_sum = torch::zeros({kEmbeddingDim});
    int64_t anchors = 0;
    run_epoch(train, true, rng, e.gpp_train, e.awp_train, &anchor_sum, &anchors);
    if (!val.empty()) run_epoch(val, false, rng, e.gpp_val, e.awp_val, nullptr, nullptr);
    impl.gpp->eval();
    impl.awp->eval();
    impl.gripper_cache.clear();
    if (anchors > 0) {
      auto mean = (anchor_sum / double(anchors)).contiguous();
      impl.meta.prototype.assign(mean.data_ptr<float>(), mean.data_ptr<float>() + kEmbeddingDim);
    }
    e.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    history.push_back(e);
    // Checkpoint: model, optimiser and losses together (folder written, then renamed).
    model.save(checkpoint + ".part");
    torch::serialize::OutputArchive a;
    optimiser.save(a);
    std::ostringstream buf;
    a.save_to(buf);
    write_file_atomic((fs::path(checkpoint + ".part") / "optimiser.pt").string(), buf.str());
    write_file_atomic((fs::path(checkpoint + ".part") / "losses.csv").string(), csv(history));
    std::error_code ec;
    fs::remove_all(checkpoint, ec);
    fs::rename(checkpoint + ".part", checkpoint, ec);
    if (ec) fail("train_model: cannot write the checkpoint '", checkpoint, "': ", ec.message());
    if (log) log(e);
  }
  model.save(o.out_dir);
  write_file_atomic((fs::path(o.out_dir) / "losses.csv").string(), csv(history));
  return history;
}

}  // namespace xg
