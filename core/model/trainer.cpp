#include "core/model/trainer.h"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <random>
#include <sstream>
#include <thread>

#include <opencv2/imgproc.hpp>
#include "core/common/error.h"
#include "core/common/path_gate.h"
#include "core/dataset/dataset.h"
#include "core/dataset/label_file.h"
#include "core/io/atomic_file.h"

#include "core/label/rule.h"
#include "core/model/model_files.h"
#include "core/model/model_impl.h"

namespace fs = std::filesystem;

namespace xg {

namespace {

struct Sample {
  Scene scene;
  std::vector<LabelFile> labels;  // per dataset gripper
  // The scene rebuilt from the sample's noisy perspective frame (camera view), on the same pixel
  // grid with the true object masks; empty when not used.
  Scene camera_view;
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

// Gripper g's part of a sample turned by k quarter turns counter-clockwise (as seen in the
// image): pixel (u, v) of a side-n scene goes to (v, n - 1 - u) per turn, and action (i, j) to
// (i + 18, j) (see turn_action). Feasibility is exactly invariant under quarter turns (90° is a
// multiple of the 5° angle step), so this is exact data augmentation. The feasible sets stay as
// they are: the GPP needs only whether a point has any, and sampled actions are turned after.
Sample rotate_sample(const Sample& s, size_t g, int k) {
  static const int codes[] = {0, cv::ROTATE_90_COUNTERCLOCKWISE, cv::ROTATE_180,
                              cv::ROTATE_90_CLOCKWISE};
  Sample out;
  out.scene = s.scene;
  if (k != 0)
    for (cv::Mat* m : {&out.scene.rgb, &out.scene.height, &out.scene.valid, &out.scene.objects})
      if (!m->empty()) {
        cv::Mat r;
        cv::rotate(*m, r, codes[k]);
        *m = r;
      }
  out.labels.resize(s.labels.size());
  LabelFile& l = out.labels[g] = s.labels[g];
  const int n = s.scene.cols();
  for (auto& p : l.points)
    for (int t = 0; t < k; ++t) {
      const int16_t u = p.u;
      p.u = p.v;
      p.v = int16_t(n - 1 - u);
    }
  return out;
}

int turn_action(int a, int k) {
  return ((a / kNumWidths + 18 * k) % kNumAngles) * kNumWidths + a % kNumWidths;
}

// Validation points per (scene, gripper) step at which awp_val_hit is measured.
constexpr int kHitPointsPerStep = 2;

struct Triplet {
  int point;
  int anchor, positive, negative;  // actions i * 12 + j
};

// The points a triplet can be formed at: at least 2 feasible actions and 1 infeasible one.
std::vector<int> triplet_points(const LabelFile& l) {
  std::vector<int> candidates;
  for (size_t k = 0; k < l.points.size(); ++k) {
    int n = l.feasible[k].count();
    if (n >= 2 && n < kNumActions) candidates.push_back(int(k));
  }
  return candidates;
}

// One triplet at `point`, whose feasible set f has at least 2 feasible actions and 1 infeasible:
// the anchor at the smallest feasible width, another feasible action, and an infeasible one;
// with `hard`, an infeasible one within 2 angle steps and 2 widths of the anchor when there is
// one (where the boundary between success and failure runs).
Triplet draw_triplet(int point, const ActionSet& f, bool hard, std::mt19937_64& rng) {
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
  int negative = bad[rng() % bad.size()];
  if (hard) {
    std::vector<int> near;
    const int ai = anchor / kNumWidths, aj = anchor % kNumWidths;
    for (int di = -2; di <= 2; ++di)
      for (int dj = -2; dj <= 2; ++dj) {
        const int i = (ai + di + kNumAngles) % kNumAngles, j = aj + dj;
        if (j >= 0 && j < kNumWidths && !f.test(i, j)) near.push_back(i * kNumWidths + j);
      }
    if (!near.empty()) negative = near[rng() % near.size()];
  }
  return {point, anchor, positive, negative};
}

// `count` triplets at random triplet_points; every other negative is a hard one.
std::vector<Triplet> sample_triplets(const LabelFile& l, int count, std::mt19937_64& rng) {
  const std::vector<int> candidates = triplet_points(l);
  std::vector<Triplet> out;
  if (candidates.empty()) return out;
  for (int t = 0; t < count; ++t) {
    const int p = candidates[rng() % candidates.size()];
    out.push_back(draw_triplet(p, l.feasible[size_t(p)], t % 2 == 1, rng));
  }
  return out;
}

// Up to `count` distinct triplet_points, in random order.
std::vector<int> sample_points(const LabelFile& l, int count, std::mt19937_64& rng) {
  std::vector<int> candidates = triplet_points(l);
  std::shuffle(candidates.begin(), candidates.end(), rng);
  if (int(candidates.size()) > count) candidates.resize(size_t(count));
  return candidates;
}

// The triplet loss over every action at one point ("batch all" mining), e: (864, 128) in the
// frame the labels `feasible` (864) are in, `anchor` the quality-aware anchor (a feasible action
// at the smallest feasible width), `best` (864) every action at that width that is feasible, c
// the prototype. Terms:
//   max(0, |a - p|^2 - |a - n|^2 + margin) for every feasible p != a and infeasible n;
//   max(0, |b - c|^2 - |n - c|^2 + margin) for every best-width b and infeasible n,
// each averaged over the terms still violated, so the few hard cases near the success boundary
// (a nearly feasible failure, what inference picks by mistake) carry the gradient rather than
// being averaged away by the many easy ones.
torch::Tensor dense_triplet_loss(const torch::Tensor& e, const torch::Tensor& feasible,
                                 int64_t anchor, const torch::Tensor& best, const torch::Tensor& c,
                                 double margin) {
  auto positive = feasible.clone();
  positive[anchor] = false;
  auto pos = positive.nonzero().squeeze(1), neg = feasible.logical_not().nonzero().squeeze(1),
       top = best.nonzero().squeeze(1);
  auto d_a = (e - e[anchor].unsqueeze(0)).pow(2).sum(1);
  auto d_c = (e - c.unsqueeze(0)).pow(2).sum(1);
  auto mean_violated = [](const torch::Tensor& t) {
    return t.sum() / (t > 0).sum().clamp_min(1).to(torch::kFloat32);
  };
  auto d_neg_a = d_a.index_select(0, neg).unsqueeze(0);
  auto trip = torch::relu(d_a.index_select(0, pos).unsqueeze(1) - d_neg_a + margin);
  auto d_neg_c = d_c.index_select(0, neg).unsqueeze(0);
  auto proto = torch::relu(d_c.index_select(0, top).unsqueeze(1) - d_neg_c + margin);
  return mean_violated(trip) + mean_violated(proto);
}

std::string csv(const std::vector<EpochStats>& all) {
  std::ostringstream out;
  out.precision(17);  // exact round trip, so a resumed history equals the original
  out << "epoch,gpp_train,gpp_val,awp_train,awp_val,seconds,awp_val_hit\n";
  for (const auto& e : all)
    out << e.epoch << "," << e.gpp_train << "," << e.gpp_val << "," << e.awp_train << ","
        << e.awp_val << "," << e.seconds << "," << e.awp_val_hit << "\n";
  return out.str();
}

}  // namespace

void reduce_to_base_annotation(LabelFile& l) {
  for (ActionSet& f : l.feasible) {
    if (!f.any()) continue;
    int best_j = kNumWidths;
    for (int a = 0; a < kNumActions; ++a)
      if (f.test(a / kNumWidths, a % kNumWidths)) best_j = std::min(best_j, a % kNumWidths);
    int best_len = 0, best_i = 0;
    for (int start = 0; start < kNumAngles; ++start) {
      if (!f.test(start, best_j)) continue;
      if (f.test((start + kNumAngles - 1) % kNumAngles, best_j) && best_len > 0) continue;
      int len = 0;
      while (len < kNumAngles && f.test((start + len) % kNumAngles, best_j)) ++len;
      if (len > best_len) best_len = len, best_i = (start + (len - 1) / 2) % kNumAngles;
    }
    ActionSet base;
    std::vector<int> angles{best_i};
    if (l.finger_count == 2) angles.push_back((best_i + kNumAngles / 2) % kNumAngles);
    for (int i : angles)
      for (int j = best_j; j < kNumWidths; ++j)
        if (f.test(i, j)) base.set(i, j);
    f = base;
  }
}

std::vector<EpochStats> train_model(const TrainOptions& o,
                                    const std::map<std::string, const Atlas*>& atlases,
                                    const std::function<void(const EpochStats&)>& log) {
  if (o.epochs < 1) fail("train_model: epochs must be >= 1, got ", o.epochs);
  if (!(o.val_fraction >= 0 && o.val_fraction < 1))
    fail("train_model: val_fraction must be in [0, 1)");
  if (o.labels != "relabelled" && o.labels != "base")
    fail("train_model: labels must be relabelled or base, got '", o.labels, "'");
  if (o.awp_loss != "triplet" && o.awp_loss != "triplet-all" && o.awp_loss != "contrastive" &&
      o.awp_loss != "regression" && o.awp_loss != "listwise")
    fail(
        "train_model: awp_loss must be triplet, triplet-all, contrastive, regression or listwise, "
        "got '",
        o.awp_loss, "'");
  if (o.awp_aligned ? o.awp_loss == "triplet-all" : o.awp_loss == "listwise")
    fail("train_model: awp_loss '", o.awp_loss, "' with ",
         o.awp_aligned ? "the aligned AWP, which embeds every action at each point anyway: "
                         "listwise, triplet, contrastive or regression"
                       : "the AWP on crops; listwise trains the aligned AWP (awp_aligned)");
  if (!(o.listwise_temperature > 0))
    fail("train_model: listwise_temperature must be > 0, got ", o.listwise_temperature);
  {
    std::vector<float> probe(2);
    select_gripper_channels(probe, 1, 1, o.gripper_channels);  // throws naming a bad value
  }
  if (!(o.camera_views >= 0 && o.camera_views <= 1))
    fail("train_model: camera_views must be in [0, 1], got ", o.camera_views);
  DatasetParams p = read_dataset_params(o.data_dir);
  if (o.camera_views > 0 && !p.camera)
    fail("train_model: camera_views = ", o.camera_views, " needs camera views, and '", o.data_dir,
         "' was made without them (xgrasp dataset --no-camera)");
  for (const auto& want : o.grippers) {
    bool found = false;
    for (const auto& g : p.grippers) found = found || g.name == want;
    if (!found) fail("train_model: '", o.data_dir, "' has no labels for gripper '", want, "'");
  }
  std::vector<const Atlas*> atlas_of;
  std::vector<std::string> names;
  for (const auto& g : p.grippers) {
    if (!o.grippers.empty() &&
        std::find(o.grippers.begin(), o.grippers.end(), g.name) == o.grippers.end())
      continue;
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
    Sample s{load_dataset_scene(d.string()), {}, {}};
    for (const auto& n : names) {
      const std::string path = (d / ("labels-" + n + ".xgl")).string();
      s.labels.push_back(read_labels(path));
      for (const auto& g : p.grippers)
        if (g.name == n) check_scene_labels(p, g, s.scene, s.labels.back(), path);
      if (o.labels == "base") reduce_to_base_annotation(s.labels.back());
    }
    const bool is_val = double(split_rng() >> 11) * 0x1.0p-53 < o.val_fraction;
    if (!is_val && o.camera_views > 0) s.camera_view = dataset_camera_view(d.string(), s.scene);
    (is_val ? val : train).push_back(std::move(s));
    ++used;
  }
  if (train.empty()) fail("train_model: '", o.data_dir, "' has no complete training scene");

  const std::string checkpoint = o.out_dir + ".checkpoint";
  // Refused before the first epoch rather than after it (a sandbox allows only its --out).
  gate_write(o.out_dir, "train");
  gate_write(checkpoint, "train");
  ModelMeta meta;
  meta.m_per_px = p.m_per_px;
  meta.scene_px = p.rows;
  meta.seed = o.seed;
  meta.training_grippers = names;
  meta.gripper_channels = o.gripper_channels;
  meta.awp_overlap = o.awp_overlap && !o.awp_aligned;
  meta.awp_aligned = o.awp_aligned;
  const std::string fusion = awp_fusion_name(meta);
  {
    std::ostringstream notes;
    notes << "labels " << o.labels << ", gripper channels " << o.gripper_channels << ", AWP loss "
          << o.awp_loss << ", camera views " << o.camera_views << ", AWP fusion " << fusion;
    meta.notes = notes.str();
  }
  GraspModel model = GraspModel::create(meta);
  torch::set_num_threads(o.threads > 0 ? o.threads
                                       : int(std::max(1u, std::thread::hardware_concurrency())));
  std::vector<EpochStats> history;
  int start_epoch = 1;
  if (o.resume && fs::exists(fs::path(checkpoint) / "model.json")) {
    model = GraspModel::load(checkpoint);
    const std::string had_fusion = awp_fusion_name(model.meta());
    if (had_fusion != fusion)
      fail("train_model: the checkpoint '", checkpoint, "' has AWP fusion ", had_fusion,
           ", this run asks for ", fusion, "; resume with --awp-fusion ", had_fusion,
           " or start anew");
    std::istringstream in(read_file((fs::path(checkpoint) / "losses.csv").string(), "train_model"));
    std::string line;
    std::getline(in, line);
    while (std::getline(in, line)) {
      EpochStats e;
      char c;
      std::istringstream f(line);
      f >> e.epoch >> c >> e.gpp_train >> c >> e.gpp_val >> c >> e.awp_train >> c >> e.awp_val >>
          c >> e.seconds >> c >> e.awp_val_hit;
      history.push_back(e);
    }
    start_epoch = int(history.size()) + 1;
  }
  auto& impl = *model.impl();
  std::vector<torch::Tensor> params = impl.gpp->parameters();
  for (const auto& t : impl.awp_module().parameters()) params.push_back(t);
  torch::optim::Adam optimiser(params, torch::optim::AdamOptions(o.learning_rate));
  if (start_epoch > 1) model_files::resume_optimiser(checkpoint, optimiser);

  std::vector<torch::Tensor> canvases;
  for (const Atlas* a : atlas_of) {
    auto canvas = gripper_canvas(*a, p.rows, p.cols);
    select_gripper_channels(canvas, 1, size_t(p.rows) * p.cols, o.gripper_channels);
    canvases.push_back(to_tensor(canvas, 1, 2, p.rows, p.cols));
  }
  // The axis-aligned AWP patches (N, 4, P, P) around the listed label points.
  auto point_patches = [&](const Scene& scene, const LabelFile& labels,
                           const std::vector<int>& points) {
    const int P = kAwpPatchPx;
    const int64_t N = int64_t(points.size());
    std::vector<float> patches;
    patches.reserve(size_t(N) * 4 * P * P);
    for (int k : points) {
      const auto& pt = labels.points[size_t(k)];
      auto patch = awp_scene_patch(scene, pt.u, pt.v, P, kAwpPatchDownsample);
      patches.insert(patches.end(), patch.begin(), patch.end());
    }
    return to_tensor(patches, N, 4, P, P);
  };
  // Embeddings (T, 3, 128) of each triplet's anchor, positive and negative at its point.
  auto embed_triplets = [&](const Scene& scene, const LabelFile& labels,
                            const std::vector<Triplet>& triplets, const nets::AwpFeatures& gf) {
    // All triplets in one batch: one patch per triplet, turned for the anchor's, the positive's
    // and the negative's angles, the 3 T crops through the scene encoder together.
    const int64_t T = int64_t(triplets.size());
    std::vector<int> points;
    std::vector<int64_t> patch_index, angles, widths;
    for (size_t k = 0; k < triplets.size(); ++k) {
      const Triplet& t = triplets[k];
      points.push_back(t.point);
      for (int a : {t.anchor, t.positive, t.negative}) {
        patch_index.push_back(int64_t(k));
        angles.push_back(a / kNumWidths);
        widths.push_back(a % kNumWidths);
      }
    }
    auto crops = nets::turn_crops(point_patches(scene, labels, points),
                                  impl.angle_grid.index_select(0, torch::tensor(angles)),
                                  torch::tensor(patch_index, torch::kLong));
    auto sf = impl.awp->scene_features(crops);
    auto e =
        impl.awp
            ->pair(sf, gf, torch::arange(3 * T, torch::kLong), torch::tensor(widths, torch::kLong))
            .reshape({T, 3, kEmbeddingDim});
    return e;
  };
  // All 864 embeddings (N, 864, 128) at each patch's point, row i * 12 + j: the point's 72 turned
  // crops through the scene encoder, each paired with the 12 gripper images, as predict does.
  auto embed_all = [&](const torch::Tensor& patches, const nets::AwpFeatures& gf) {
    const int64_t N = patches.size(0);
    auto index = torch::arange(N, torch::kLong).repeat_interleave(kNumAngles);
    auto crops = nets::turn_crops(patches, impl.angle_grid.repeat({N, 1, 1, 1}), index);
    // Row (n * 72 + i) * 12 + j of all_pairs is row i * 12 + j of point n.
    return impl.awp->all_pairs(impl.awp->scene_features(crops), gf)
        .reshape({N, kNumActions, kEmbeddingDim});
  };
  // The AWP gripper images G(0, j) per gripper: fixed inputs, prepared once.
  std::vector<torch::Tensor> gripper_image_tensors;
  std::vector<aligned::GripperIndex> gripper_indices;  // the aligned AWP's, per gripper
  for (const Atlas* a : atlas_of) {
    if (o.awp_aligned) {
      gripper_indices.push_back(aligned::gripper_index(*a));
      continue;
    }
    const int c = impl.meta.crop_px;
    auto images = awp_gripper_images(*a, c, impl.meta.downsample);
    select_gripper_channels(images, kNumWidths, size_t(c) * c, o.gripper_channels);
    gripper_image_tensors.push_back(to_tensor(images, kNumWidths, 2, c, c));
  }
  auto gripper_images = [&](size_t g) { return gripper_image_tensors[g]; };
  // The aligned AWP: the scene's maps, and all 864 embeddings at label point k from them.
  auto aligned_maps = [&](const Scene& scene) {
    return impl.aligned->scene_maps(to_tensor(aligned::scene_channels(scene), 1,
                                              aligned::kSceneChannels, scene.rows(), scene.cols()));
  };
  auto aligned_embed = [&](const torch::Tensor& maps, const LabelFile& l, int k, size_t g) {
    const auto& pt = l.points[size_t(k)];
    return impl.aligned->embed(maps, pt.u, pt.v, gripper_indices[g], o.gripper_channels);
  };
  // Label feasibility of the actions in a frame turned by `turns` quarter turns (action a there
  // is turn_action(a, -turns) in the label's frame), with the quality of each.
  auto turned_labels = [&](const ActionSet& f, int turns) {
    const std::vector<float> q = action_qualities(f);
    std::vector<float> turned(kNumActions, 0.f), feasible(kNumActions, 0.f);
    for (int a = 0; a < kNumActions; ++a) {
      const int u = turn_action(a, (4 - turns) % 4);
      feasible[size_t(a)] = f.test(u / kNumWidths, u % kNumWidths) ? 1.f : 0.f;
      turned[size_t(a)] = q[size_t(u)];
    }
    return std::make_pair(torch::tensor(feasible), torch::tensor(turned));
  };
  // The prototype as predict sees it: the mean anchor embedding with the weights as they are
  // after the epoch and batch norm on its running statistics (training mode would use batch
  // statistics), over up to 200 training scenes, 4 anchors per scene and gripper.
  auto compute_prototype = [&](uint64_t salt) {
    impl.gpp->eval();
    impl.awp_module().eval();
    torch::NoGradGuard no_grad;
    std::mt19937_64 rng(o.seed * 7919ULL + salt);
    torch::Tensor sum = torch::zeros({kEmbeddingDim});
    int64_t n = 0;
    if (o.awp_aligned) {
      // The mean anchor embedding: every best-width feasible action at 2 points per scene and
      // gripper, each point weighing the same.
      const size_t stride = std::max<size_t>(1, train.size() / 200);
      for (size_t k = 0; k < train.size(); k += stride) {
        auto maps = aligned_maps(train[k].scene);
        for (size_t g = 0; g < names.size(); ++g)
          for (int p : sample_points(train[k].labels[g], 2, rng)) {
            auto e = aligned_embed(maps, train[k].labels[g], p, g);
            auto [feasible, quality] = turned_labels(train[k].labels[g].feasible[size_t(p)], 0);
            auto m = feasible * (quality == 1).to(torch::kFloat32);  // the best-width ones
            sum += (e * m.unsqueeze(1)).sum(0) / m.sum();
            ++n;
          }
      }
      if (n > 0) {
        auto mean = (sum / double(n)).contiguous();
        impl.meta.prototype.assign(mean.data_ptr<float>(), mean.data_ptr<float>() + kEmbeddingDim);
      }
      return;
    }
    std::vector<nets::AwpFeatures> gfs;
    for (size_t g = 0; g < names.size(); ++g)
      gfs.push_back(impl.awp->gripper_features(gripper_images(g)));
    const size_t stride = std::max<size_t>(1, train.size() / 200);
    for (size_t k = 0; k < train.size(); k += stride)
      for (size_t g = 0; g < names.size(); ++g) {
        auto triplets = sample_triplets(train[k].labels[g], 4, rng);
        if (triplets.empty()) continue;
        auto e = embed_triplets(train[k].scene, train[k].labels[g], triplets, gfs[g]);
        sum += e.select(1, 0).sum(0);
        n += e.size(0);
      }
    if (n > 0) {
      auto mean = (sum / double(n)).contiguous();
      impl.meta.prototype.assign(mean.data_ptr<float>(), mean.data_ptr<float>() + kEmbeddingDim);
    }
  };
  // The aligned AWP's loss at one point from all 864 embeddings e (864, 128) in the step's frame
  // (the labels turned by `turns`: feasible 0/1, quality q) and the prototype c.
  //   listwise: softmax over -|e - c|^2 / T; minus the log of its mass on the feasible actions,
  //     plus half the cross-entropy with the feasible actions weighted by q + 1/4 (the best
  //     width first, every feasible action some);
  //   triplet, contrastive, regression: the sampled losses of the AWP on crops (Table 6), with 8
  //     triplets drawn from the 864 at the point (anchor at the best width, every other negative
  //     a hard one within 2 angle steps and 2 widths).
  auto aligned_loss = [&](const torch::Tensor& e, const ActionSet& labels, int turns,
                          const torch::Tensor& feasible, const torch::Tensor& quality,
                          const torch::Tensor& c, std::mt19937_64& rng) -> torch::Tensor {
    auto to_c = (e - c.unsqueeze(0)).pow(2).sum(1);
    if (o.awp_loss == "listwise") {
      auto logp = torch::log_softmax(-to_c / o.listwise_temperature, 0);
      auto on_feasible = torch::logsumexp(logp.masked_fill(feasible == 0, -1e9), 0);
      auto weights = feasible * (quality + 0.25);
      return -on_feasible + 0.5 * (-(logp * weights).sum() / weights.sum());
    }
    if (o.awp_loss == "regression") return torch::mse_loss(1 - to_c / 4, quality);
    std::vector<int64_t> anchor, positive, negative;
    for (int t = 0; t < 8; ++t) {
      // Drawn in the label's frame, then turned to the step's, as for the AWP on crops.
      const Triplet d = draw_triplet(0, labels, t % 2 == 1, rng);
      anchor.push_back(turn_action(d.anchor, turns));
      positive.push_back(turn_action(d.positive, turns));
      negative.push_back(turn_action(d.negative, turns));
    }
    auto A = e.index_select(0, torch::tensor(anchor)),
         P = e.index_select(0, torch::tensor(positive)),
         N = e.index_select(0, torch::tensor(negative));
    auto d = [](const torch::Tensor& x, const torch::Tensor& y) { return (x - y).pow(2).sum(1); };
    auto cc = c.unsqueeze(0);
    if (o.awp_loss == "triplet")
      return (torch::relu(d(A, P) - d(A, N) + o.margin) +
              torch::relu(d(A, cc) - d(N, cc) + o.margin))
          .mean();
    auto push = [&](const torch::Tensor& x, const torch::Tensor& y) {
      return torch::relu(o.margin - (d(x, y) + 1e-9).sqrt()).pow(2);
    };
    return (d(A, P) + push(A, N) + d(A, cc) + push(N, cc)).mean();  // contrastive
  };
  int current_epoch = 0;
  // The prototype the loss pulls towards: at the start of every epoch the one computed after the
  // last (from the checkpoint when resuming), then a running mean of the anchors.
  torch::Tensor prototype;
  auto run_epoch = [&](std::vector<Sample>& samples, bool training, std::mt19937_64& rng,
                       double& gpp_loss, double& awp_loss, int64_t* triplets_seen,
                       double* hit_rate) {
    int64_t hits = 0, judged = 0;
    impl.gpp->train(training);
    impl.awp_module().train(training);
    torch::AutoGradMode grad(training);
    double gl = 0, al = 0;
    int gn = 0, an = 0, step = 0;
    const int steps = int(samples.size() * names.size());
    for (auto& original : samples) {
      for (size_t g = 0; g < names.size(); ++g) {
        // Training steps see the scene in a random quarter turn; validation as it is.
        const int turns = training && p.rows == p.cols ? int(rng() % 4) : 0;
        // ... and, a share camera_views of them, as the camera saw it (noise, perspective gaps).
        const bool camera = training && !original.camera_view.rgb.empty() &&
                            double(rng() >> 11) * 0x1.0p-53 < o.camera_views;
        Sample viewed;
        if (camera) {
          viewed.scene = original.camera_view;
          viewed.labels = original.labels;
        }
        const Sample& source = camera ? viewed : original;
        const Sample turned = turns ? rotate_sample(source, g, turns) : Sample{};
        const Sample& s = turns ? turned : source;
        impl.gripper_cache.clear();  // the gripper encoder changes while training
        auto scene_t = to_tensor(scene_channels(s.scene), 1, 4, s.scene.rows(), s.scene.cols());
        auto grip_t = canvases[g];
        torch::Tensor target, mask;
        gpp_targets(s, g, target, mask);
        auto logits = impl.gpp->forward(scene_t, grip_t);
        auto bce =
            torch::binary_cross_entropy_with_logits(logits, target, {}, {}, torch::Reduction::None);
        auto loss_gpp = (bce * mask).sum() / mask.sum().clamp_min(1);
        torch::Tensor loss = loss_gpp;
        gl += loss_gpp.item<double>();
        ++gn;
        if (o.awp_aligned) {
          const LabelFile& l = s.labels[g];
          auto maps = aligned_maps(s.scene);
          // The scene maps' own supervision: which pixels are objects (the whole scene), and
          // which are the object under the point (each point's crop, object pixels only).
          cv::Mat objects_f;
          cv::Mat on_any = s.scene.objects != 0;
          on_any.convertTo(objects_f, CV_32F, 1.0 / 255);
          auto objects = torch::from_blob(objects_f.data, {1, 1, objects_f.rows, objects_f.cols},
                                          torch::kFloat32)
                             .clone();
          auto loss_maps = torch::binary_cross_entropy_with_logits(maps.slice(1, 0, 1), objects);
          const int n = gripper_indices[g].size, r = (n - 1) / 2;
          std::vector<torch::Tensor> losses, anchors;
          auto points = sample_points(l, o.points_per_scene, rng);
          if (hit_rate) {
            std::mt19937_64 point_rng(o.seed * 104729ULL + uint64_t(gn));
            points = sample_points(l, kHitPointsPerStep, point_rng);
          }
          for (int k : points) {
            const auto& pt = l.points[size_t(k)];
            auto [occ, tgt] = impl.aligned->around(maps, pt.u, pt.v, n);
            auto e = impl.aligned->head(
                aligned::action_features(aligned::action_sums(occ, tgt, gripper_indices[g]),
                                         gripper_indices[g].fingers, o.gripper_channels));
            // Where the crop is an object: is it the target?
            std::vector<float> is_target(size_t(n) * n, 0.f), on_object(size_t(n) * n, 0.f);
            for (int y = 0; y < n; ++y)
              for (int x = 0; x < n; ++x) {
                const int su = pt.u - r + x, sv = pt.v - r + y;
                if (su < 0 || sv < 0 || su >= s.scene.cols() || sv >= s.scene.rows()) continue;
                const uint16_t label = s.scene.objects.at<uint16_t>(sv, su);
                on_object[size_t(y) * n + x] = label ? 1.f : 0.f;
                is_target[size_t(y) * n + x] = label && label == pt.target ? 1.f : 0.f;
              }
            auto on = torch::tensor(on_object).reshape({n, n});
            auto want = torch::tensor(is_target).reshape({n, n});
            auto bce = torch::binary_cross_entropy(tgt.clamp(1e-6, 1 - 1e-6), want, {},
                                                   torch::Reduction::None);
            loss_maps = loss_maps + (bce * on).sum() / on.sum().clamp_min(1) /
                                        double(std::max<size_t>(points.size(), 1));
            auto [feasible, quality] = turned_labels(l.feasible[size_t(k)], turns);
            if (!prototype.defined()) prototype = e.detach().mean(0);
            losses.push_back(
                aligned_loss(e, l.feasible[size_t(k)], turns, feasible, quality, prototype, rng));
            auto m = (feasible * (quality == 1).to(torch::kFloat32));
            anchors.push_back(((e * m.unsqueeze(1)).sum(0) / m.sum().clamp_min(1)).detach());
            if (hit_rate) {
              const int a =
                  int(((e - prototype.unsqueeze(0)).pow(2).sum(1)).argmin().item<int64_t>());
              hits += feasible[a].item<float>() > 0;
              ++judged;
            }
          }
          torch::Tensor loss_awp = loss_maps;
          if (!losses.empty()) loss_awp = loss_awp + torch::stack(losses).mean();
          if (training && !anchors.empty())
            prototype = 0.99 * prototype + 0.01 * torch::stack(anchors).mean(0);
          loss = loss + loss_awp;
          al += loss_awp.item<double>();
          ++an;
          if (triplets_seen) *triplets_seen += int64_t(anchors.size());
        } else if (o.awp_loss == "triplet-all") {
          const LabelFile& l = s.labels[g];
          auto points = sample_points(l, o.points_per_scene, rng);
          if (!points.empty()) {
            auto patches = point_patches(s.scene, l, points);
            auto e = embed_all(patches, impl.awp->gripper_features(gripper_images(g)));
            std::vector<torch::Tensor> losses, anchors;
            for (size_t k = 0; k < points.size(); ++k) {
              // Labels in the turned frame: turned action a is the label's turn_action(a, -turns).
              const ActionSet& f = l.feasible[size_t(points[k])];
              auto feasible = torch::zeros({kNumActions}, torch::kBool);
              int best_j = kNumWidths;
              std::vector<int> on;
              for (int a = 0; a < kNumActions; ++a) {
                const int u = turn_action(a, (4 - turns) % 4);
                if (!f.test(u / kNumWidths, u % kNumWidths)) continue;
                on.push_back(a);
                best_j = std::min(best_j, a % kNumWidths);
              }
              auto best = torch::zeros({kNumActions}, torch::kBool);
              std::vector<int> best_actions;
              for (int a : on) {
                feasible[a] = true;
                if (a % kNumWidths == best_j) best[a] = true, best_actions.push_back(a);
              }
              const int anchor = best_actions[rng() % best_actions.size()];
              auto ek = e[int64_t(k)];
              if (!prototype.defined()) prototype = ek[anchor].detach().clone();
              losses.push_back(dense_triplet_loss(ek, feasible, anchor, best, prototype, o.margin));
              anchors.push_back(ek[anchor]);
            }
            auto loss_awp = torch::stack(losses).mean();
            auto A = torch::stack(anchors).detach();
            if (training) prototype = 0.99 * prototype + 0.01 * A.mean(0);
            loss = loss + loss_awp;
            al += loss_awp.item<double>();
            ++an;
            if (triplets_seen) *triplets_seen += A.size(0);
          }
        }
        if (hit_rate && prototype.defined() && !o.awp_aligned) {
          // Does the action nearest the prototype pass at each validation point? Two points per
          // step (all 864 actions each) keep validation cheap next to the training pass.
          std::mt19937_64 point_rng(o.seed * 104729ULL + uint64_t(gn));
          const LabelFile& l = s.labels[g];
          auto points = sample_points(l, kHitPointsPerStep, point_rng);
          if (!points.empty()) {
            auto patches = point_patches(s.scene, l, points);
            auto e = embed_all(patches, impl.awp->gripper_features(gripper_images(g)));
            auto nearest = (e - prototype.reshape({1, 1, kEmbeddingDim})).pow(2).sum(2).argmin(1);
            for (size_t k = 0; k < points.size(); ++k) {
              const ActionSet& f = l.feasible[size_t(points[k])];
              const int a = int(nearest[int64_t(k)].item<int64_t>());
              hits += f.test(a / kNumWidths, a % kNumWidths);
              ++judged;
            }
          }
        }
        auto triplets = o.awp_loss == "triplet-all" || o.awp_aligned
                            ? std::vector<Triplet>{}
                            : sample_triplets(s.labels[g], o.points_per_scene, rng);
        for (Triplet& t : triplets)
          for (int* a : {&t.anchor, &t.positive, &t.negative}) *a = turn_action(*a, turns);
        if (!triplets.empty()) {
          auto gf = impl.awp->gripper_features(gripper_images(g));
          auto e = embed_triplets(s.scene, s.labels[g], triplets, gf);
          auto A = e.select(1, 0), P_ = e.select(1, 1), N = e.select(1, 2);
          if (!prototype.defined()) prototype = A.detach().mean(0);
          auto c = prototype.unsqueeze(0);
          torch::Tensor loss_awp;
          if (o.awp_loss == "triplet") {
            loss_awp =
                torch::relu((A - P_).pow(2).sum(1) - (A - N).pow(2).sum(1) + o.margin).mean();
            // The same margin around the prototype: anchors nearer to it than failures.
            // Inference picks the action nearest the prototype, so this is the rule training
            // optimises.
            loss_awp = loss_awp +
                       torch::relu((A - c).pow(2).sum(1) - (N - c).pow(2).sum(1) + o.margin).mean();
          } else if (o.awp_loss == "contrastive") {
            // Pairs, not triplets: (anchor, positive) pulled together, (anchor, negative) pushed
            // apart beyond the margin in distance; the same two pairs with the prototype.
            auto pull = [](const torch::Tensor& x, const torch::Tensor& y) {
              return (x - y).pow(2).sum(1);
            };
            auto push = [&](const torch::Tensor& x, const torch::Tensor& y) {
              return torch::relu(o.margin - ((x - y).pow(2).sum(1) + 1e-9).sqrt()).pow(2);
            };
            loss_awp = (pull(A, P_) + push(A, N) + pull(A, c) + push(N, c)).mean();
          } else {
            // Regression of the quality: q = 1 - |e - c|^2 / 4 (4 is the largest squared
            // distance of unit vectors), so the highest predicted q is the action nearest c.
            std::vector<float> q;
            for (const Triplet& t : triplets) {
              const ActionSet& f = s.labels[g].feasible[size_t(t.point)];
              for (int a : {t.anchor, t.positive, t.negative}) {
                const int u = turn_action(a, (4 - turns) % 4);  // back to the label's frame
                q.push_back(float(action_quality(f, u / kNumWidths, u % kNumWidths)));
              }
            }
            auto target = torch::tensor(q).reshape({int64_t(triplets.size()), 3});
            auto predicted = 1 - (e - c.unsqueeze(0)).pow(2).sum(2) / 4;
            loss_awp = torch::mse_loss(predicted, target);
          }
          if (training) prototype = 0.99 * prototype + 0.01 * A.detach().mean(0);
          loss = loss + loss_awp;
          al += loss_awp.item<double>();
          ++an;
          if (triplets_seen) *triplets_seen += A.size(0);
        }
        if (training) {
          optimiser.zero_grad();
          loss.backward();
          optimiser.step();
        }
        if (o.on_step) {
          TrainProgress pr;
          pr.epoch = current_epoch;
          pr.epochs = o.epochs;
          pr.step = ++step;
          pr.steps = steps;
          pr.validation = !training;
          pr.gpp_loss = gl / std::max(gn, 1);
          pr.awp_loss = al / std::max(an, 1);
          o.on_step(pr);
        }
        model_files::stop_if_asked("train_model", checkpoint, current_epoch);
      }
    }
    gpp_loss = gn ? gl / gn : 0;
    awp_loss = an ? al / an : 0;
    if (hit_rate) *hit_rate = judged ? double(hits) / double(judged) : -1;
  };

  for (int epoch = start_epoch; epoch <= o.epochs; ++epoch) {
    const auto t0 = std::chrono::steady_clock::now();
    current_epoch = epoch;
    prototype = impl.meta.prototype.empty() ? torch::Tensor()
                                            : torch::tensor(impl.meta.prototype, torch::kFloat32);
    std::mt19937_64 rng(o.seed * 1000003ULL + uint64_t(epoch));
    std::shuffle(train.begin(), train.end(), rng);
    EpochStats e;
    e.epoch = epoch;
    int64_t triplets_seen = 0;
    run_epoch(train, true, rng, e.gpp_train, e.awp_train, &triplets_seen, nullptr);
    if (!val.empty()) run_epoch(val, false, rng, e.gpp_val, e.awp_val, nullptr, &e.awp_val_hit);
    impl.gpp->eval();
    impl.awp_module().eval();
    impl.gripper_cache.clear();
    if (triplets_seen > 0) compute_prototype(uint64_t(epoch));
    e.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    history.push_back(e);
    // Checkpoint: model, optimiser and losses together (folder written, then renamed).
    model.save(checkpoint + ".part");
    model_files::finish_checkpoint(checkpoint, optimiser, csv(history), "train_model");
    if (log) log(e);
  }
  model.save(o.out_dir);
  write_file_atomic((fs::path(o.out_dir) / "losses.csv").string(), csv(history));
  return history;
}

}  // namespace xg
