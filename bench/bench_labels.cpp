// Micro-benchmark of the decision rule: (point, gripper) evaluations of all 864 actions per second
// on one thread, points sampled on and around three objects as the dataset samples them.
#include <benchmark/benchmark.h>

#include <opencv2/imgproc.hpp>

#include "core/gripper/atlas.h"
#include "core/gripper/spec_gripper.h"
#include "core/label/labeler.h"

namespace {

xg::GripperSpec three_finger() {
  xg::GripperSpec s;
  s.name = "bench-3f";
  s.source = "bench";
  s.w_min_mm = 20;
  s.w_max_mm = 140;
  s.band_mm = 10;
  for (int k = 0; k < 3; ++k) {
    double a = k * 2.0 * M_PI / 3;
    xg::FingerSpec f;
    f.root_mm = {70 * std::cos(a), 70 * std::sin(a)};
    f.pad_polygon_mm = xg::rectangle_pad(18, 12);
    s.fingers.push_back(f);
  }
  return s;
}

void BM_LabelPoints(benchmark::State& state) {
  xg::Atlas atlas = xg::Atlas::compute(xg::SpecGripper(three_finger()));
  xg::RuleAtlas rule(atlas);
  cv::Mat labels(224, 224, CV_16U, cv::Scalar(0));
  cv::rectangle(labels, {60, 70}, {95, 120}, cv::Scalar(1), cv::FILLED);
  cv::circle(labels, {150, 80}, 18, cv::Scalar(2), cv::FILLED);
  cv::rectangle(labels, {120, 150}, {180, 165}, cv::Scalar(3), cv::FILLED);
  auto points = xg::sample_grasp_points(labels, {});
  for (auto _ : state) benchmark::DoNotOptimize(xg::label_points(rule, labels, points, 1));
  state.SetItemsProcessed(int64_t(state.iterations()) * int64_t(points.size()));
  state.SetLabel(std::to_string(points.size()) + " points x 864 actions");
}
BENCHMARK(BM_LabelPoints)->Unit(benchmark::kMillisecond);

}  // namespace
BENCHMARK_MAIN();
