// Micro-benchmark of the predictor's two stages on a synthetic scene (random weights: the cost
// does not depend on them). The user-facing figure with the shipped model is `xgrasp bench
// predict`.
#include <benchmark/benchmark.h>

#include "core/gripper/atlas.h"
#include "core/gripper/spec_gripper.h"
#include "core/model/model.h"
#include "core/scene/synthetic.h"

namespace {

struct Fixture {
  xg::Scene scene;
  xg::Atlas atlas;
  xg::GraspModel model;
  static Fixture& get() {
    static Fixture f = make();
    return f;
  }
  static Fixture make() {
    xg::GripperSpec s;
    s.name = "bench-2f";
    s.source = "bench";
    s.w_min_mm = 0;
    s.w_max_mm = 110;
    s.band_mm = 10;
    for (double side : {-1.0, 1.0}) {
      xg::FingerSpec f;
      f.root_mm = {side * 55, 0};
      f.pad_polygon_mm = xg::rectangle_pad(10, 20);
      s.fingers.push_back(f);
    }
    xg::SyntheticSceneOptions so;
    so.seed = 5;
    xg::ModelMeta meta;
    meta.prototype.assign(xg::kEmbeddingDim, 0.f);
    meta.prototype[0] = 1;
    return {xg::generate_scene(so).scene, xg::Atlas::compute(xg::SpecGripper(s)),
            xg::GraspModel::create(meta)};
  }
};

void BM_Gpp(benchmark::State& state) {
  auto& f = Fixture::get();
  for (auto _ : state) benchmark::DoNotOptimize(f.model.heatmap(f.scene, f.atlas));
}
BENCHMARK(BM_Gpp)->Unit(benchmark::kMillisecond)->MinTime(2);

void BM_Awp(benchmark::State& state) {
  auto& f = Fixture::get();
  for (auto _ : state) benchmark::DoNotOptimize(f.model.awp(f.scene, 112, 112, f.atlas));
}
BENCHMARK(BM_Awp)->Unit(benchmark::kMillisecond)->MinTime(2);

void BM_Predict(benchmark::State& state) {
  auto& f = Fixture::get();
  xg::PredictOptions o;
  for (auto _ : state) benchmark::DoNotOptimize(f.model.predict(f.scene, f.atlas, o));
}
BENCHMARK(BM_Predict)->Unit(benchmark::kMillisecond)->MinTime(2);

}  // namespace
