// The predictors that need LibTorch (core/model/predictor.h).
#include "core/model/predictor.h"

#include <chrono>
#include <utility>

namespace xg {

namespace {

class AwpPredictor : public Predictor {
 public:
  explicit AwpPredictor(GraspModel model) : model_(std::move(model)) {}
  const std::string& method() const override { return name_; }
  double m_per_px() const override { return model_.meta().m_per_px; }
  std::shared_ptr<const SceneAnalysis> analyse(const Scene&) const override {
    return std::make_shared<SceneAnalysis>();  // the GPP depends on the gripper
  }
  PredictorResult predict(const Scene& scene, const SceneAnalysis&, const Atlas& atlas,
                          const PredictorOptions& o) const override {
    PredictOptions po = o.awp;
    po.top_k = o.top_k;
    const Prediction p = model_.predict(scene, atlas, po);
    PredictorResult r;
    r.method = name_;
    r.feasible = !p.candidates.empty();
    for (const auto& c : p.candidates) {
      PredictedGrasp g;
      g.u = c.u;
      g.v = c.v;
      g.angle_index = c.angle_index;
      g.width_index = c.width_index;
      g.score = c.score;
      r.grasps.push_back(g);
    }
    r.heatmap = p.heatmap;
    r.gripper_ms = p.total_ms;
    r.total_ms = p.total_ms;
    return r;
  }

 private:
  GraspModel model_;
  std::string name_ = "awp";
};

}  // namespace

std::shared_ptr<Predictor> make_search_predictor(SceneNet net) {
  const double m_per_px = net.meta().m_per_px;
  return make_search_predictor([net = std::move(net)](const Scene& s) { return net.maps(s); },
                               m_per_px);
}

std::shared_ptr<Predictor> make_awp_predictor(GraspModel model) {
  return std::make_shared<AwpPredictor>(std::move(model));
}

}  // namespace xg
