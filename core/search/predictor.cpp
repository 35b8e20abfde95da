// The predictors behind one interface (core/search/predictor.h).
#include "core/search/predictor.h"

#include <chrono>
#include <cmath>
#include <map>
#include <mutex>
#include <tuple>

#include "core/common/error.h"

namespace xg {

namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

void check_atlas(const Scene& scene, const Atlas& atlas, const char* fn) {
  if (std::abs(scene.m_per_px - atlas.m_per_px()) > 1e-12)
    fail(fn, ": atlas at ", atlas.m_per_px() * 1000, " mm/px does not match the scene's ",
         scene.m_per_px * 1000, " mm/px");
}

// The search on `analysis.instances`, shared by "search" and "truth" (check_geometry: "search").
PredictorResult run_search(const std::string& method, const Scene& scene,
                           const SceneAnalysis& analysis, const Atlas& atlas,
                           const PredictorOptions& o, bool check_geometry) {
  const char* fn = "Predictor::predict";
  check_atlas(scene, atlas, fn);
  if (analysis.instances.size() != cv::Size(scene.cols(), scene.rows()))
    fail(fn, ": the analysis is of a ", analysis.instances.cols, " x ", analysis.instances.rows,
         " scene, this one is ", scene.cols(), " x ", scene.rows());
  if (!(o.min_agreement >= 0 && o.min_agreement <= 1))
    fail(fn, ": min_agreement must be in [0, 1], got ", o.min_agreement);
  if (!(o.geometry_stability_margin_mm <= 4))
    fail(fn,
         ": geometry_stability_margin_mm must be at most 4 (negative: "
         "search.stability_margin_mm), got ",
         o.geometry_stability_margin_mm);
  if (o.geometry_grow_px > 10)
    fail(fn, ": geometry_grow_px must be at most 10 (negative: search.grow_px), got ",
         o.geometry_grow_px);
  const auto t0 = Clock::now();
  auto rule = cached_rule_atlas(atlas);
  SearchOptions so = o.search;
  so.top_k = o.top_k;
  // Unseen space: out of the instances and an obstacle for R1 in every pass; holes: never a
  // grasp centre, kept clear of with the clearance (search_grasps).
  cv::Mat unseen, holes;
  if (!scene.valid.empty()) split_unmeasured(scene.valid, unseen, holes);
  if (o.holes_are_unseen && !holes.empty()) {
    unseen |= holes;
    holes.release();
  }
  cv::Mat instances = analysis.instances, prior = analysis.maps.prior,
          maybe_object = analysis.maps.occupancy;
  double agreement = -1;
  bool fallback = false;
  HeightLevels levels;
  if (check_geometry && o.geometry_check) {
    // The scene's levels, measured once: the check and the fallback then decide at them.
    levels = height_levels(scene.height, scene.valid, o.geometry);
    GeometryOptions at_levels = o.geometry;
    at_levels.segment_height_m = levels.segment_m;
    at_levels.object_height_m = levels.object_m;
    at_levels.support_quantile = 0;
    agreement = geometry_agreement(instances, scene.height, scene.valid, at_levels).agreement;
    if (agreement < o.min_agreement) {
      // The learned objects disagree with what was measured: the geometry wins. Instances from
      // the heights; R1 keeps clear of every measured pixel above the segmentation height (what
      // might be object, as the occupancy above the collision threshold otherwise); candidates
      // deepest inside their object first (the learned prior is no better than its objects).
      fallback = true;
      if (o.geometry_grow_px >= 0) so.grow_px = o.geometry_grow_px;
      if (o.geometry_stability_margin_mm >= 0)
        so.stability_margin_mm = o.geometry_stability_margin_mm;
      instances = instances_from_height(scene.height, scene.valid, at_levels);
      cv::Mat above = scene.height > levels.segment_m;
      if (!scene.valid.empty()) above.setTo(0, scene.valid == 0);
      above.convertTo(maybe_object, CV_32F, 1.0 / 255);
      prior = depth_prior(instances);
    }
  }
  if (!unseen.empty() && cv::countNonZero(unseen) > 0) {  // as the search takes them
    instances = instances.clone();
    instances.setTo(0, unseen);
  }
  // The hold score's inputs (core/search/hold.h): ranked by with search.hold_weight, reported
  // always.
  const HoldGeometry hold_geometry(atlas);
  const cv::Mat hold_height =
      scene.height.type() == CV_32F && scene.height.size() == instances.size() ? scene.height
                                                                               : cv::Mat();
  const HoldScene hold_scene(instances, hold_height);
  const SearchResult s = search_grasps(*rule, instances, prior, so, maybe_object, unseen, holes,
                                       HoldInput{&hold_geometry, &hold_scene});
  PredictorResult r;
  r.method = method;
  r.feasible = s.feasible;
  for (const auto& g : s.grasps) {
    PredictedGrasp p;
    p.u = g.u;
    p.v = g.v;
    p.angle_index = g.angle_index;
    p.width_index = g.width_index;
    p.score = g.score;
    p.target = g.target;
    p.robustness = g.robustness;
    p.quality = g.quality;
    p.prior = g.prior;
    p.point_feasible = g.point_feasible;
    p.hold = g.hold;
    p.lift = g.lift;
    p.hold_features =
        hold_scene.features(hold_geometry, g.u, g.v, g.target, g.angle_index, g.width_index);
    if (fallback) p.score = float(p.score * agreement);  // the confidence says so
    r.grasps.push_back(p);
  }
  r.heatmap = prior;
  r.labels = instances;
  r.agreement = agreement;
  r.geometry_fallback = fallback;
  r.segment_height_m = fallback ? levels.segment_m : 0;
  r.instances = s.instances;
  r.points_checked = s.points_checked;
  r.feasible_points = s.feasible_points;
  r.clearance_dropped = s.clearance_dropped;
  r.scene_ms = analysis.ms;
  r.gripper_ms = ms_since(t0);
  r.total_ms = r.scene_ms + r.gripper_ms;
  return r;
}

class SearchPredictor : public Predictor {
 public:
  SearchPredictor(SceneMapsFn maps, double m_per_px)
      : maps_(std::move(maps)), m_per_px_(m_per_px) {}
  const std::string& method() const override { return name_; }
  double m_per_px() const override { return m_per_px_; }
  std::shared_ptr<const SceneAnalysis> analyse(const Scene& scene) const override {
    const auto t0 = Clock::now();
    auto a = std::make_shared<SceneAnalysis>();
    a->maps = maps_(scene);
    a->instances = instances_from_maps(a->maps.occupancy, a->maps.separation);
    a->ms = ms_since(t0);
    return a;
  }
  PredictorResult predict(const Scene& scene, const SceneAnalysis& analysis, const Atlas& atlas,
                          const PredictorOptions& o) const override {
    return run_search(name_, scene, analysis, atlas, o, true);
  }

 private:
  SceneMapsFn maps_;
  double m_per_px_;
  std::string name_ = "search";
};

class TruthPredictor : public Predictor {
 public:
  explicit TruthPredictor(double m_per_px) : m_per_px_(m_per_px) {}
  const std::string& method() const override { return name_; }
  double m_per_px() const override { return m_per_px_; }
  std::shared_ptr<const SceneAnalysis> analyse(const Scene& scene) const override {
    if (!scene.has_ground_truth())
      fail("Predictor::analyse: method truth needs object masks, scene '", scene.name,
           "' has none");
    auto a = std::make_shared<SceneAnalysis>();
    a->instances = scene.objects.clone();
    return a;
  }
  PredictorResult predict(const Scene& scene, const SceneAnalysis& analysis, const Atlas& atlas,
                          const PredictorOptions& o) const override {
    return run_search(name_, scene, analysis, atlas, o, false);
  }

 private:
  double m_per_px_;
  std::string name_ = "truth";
};

}  // namespace

PredictorResult Predictor::predict(const Scene& scene, const Atlas& atlas,
                                   const PredictorOptions& options) const {
  auto a = analyse(scene);
  return predict(scene, *a, atlas, options);
}

std::shared_ptr<Predictor> make_search_predictor(SceneMapsFn maps, double m_per_px) {
  if (!maps) fail("make_search_predictor: no scene network given");
  if (!(m_per_px > 0)) fail("make_search_predictor: m_per_px must be > 0, got ", m_per_px);
  return std::make_shared<SearchPredictor>(std::move(maps), m_per_px);
}
std::shared_ptr<Predictor> make_truth_predictor(double m_per_px) {
  return std::make_shared<TruthPredictor>(m_per_px);
}

std::shared_ptr<const RuleAtlas> cached_rule_atlas(const Atlas& atlas) {
  static std::mutex mutex;
  static std::map<std::tuple<uint64_t, long long, int, std::string>,
                  std::shared_ptr<const RuleAtlas>>
      cache;
  const auto key = std::make_tuple(atlas.gripper_hash(), std::llround(atlas.m_per_px() * 1e9),
                                   atlas.finger_count(), atlas.gripper_name());
  std::lock_guard<std::mutex> lock(mutex);
  auto it = cache.find(key);
  if (it != cache.end()) return it->second;
  auto rule = std::make_shared<const RuleAtlas>(atlas);
  if (cache.size() > 64) cache.clear();  // a long script with many grippers stays bounded
  cache[key] = rule;
  return rule;
}

}  // namespace xg
