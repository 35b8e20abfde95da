// Tilted and distant views are first-class: the same boxes seen from 0, 30, 45 and 60 degrees
// off vertical and from 0.4, 0.8 and 1.2 m, with a depth camera's noise, are levelled on their
// pose into height maps that agree with the true heights within that noise, and the search on
// each finds a grasp that passes the rule against the true objects (core/scene/from_camera.h,
// core/model/predictor.h).
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "core/gripper/spec_gripper.h"
#include "core/label/rule.h"
#include "core/model/predictor.h"
#include "core/scene/from_camera.h"
#include "tests/core/cloud/synthetic_scene.h"
#include "tests/core/gripper/grippers.h"
#include "tests/core/model/predictor_fixtures.h"

namespace xg {

namespace {

constexpr double kDeg = M_PI / 180;

// Depth noise of a structured-light camera as the renderer models it (core/render DepthNoise's
// defaults): sigma = 1 mm + 1.9 mm/m^2 (z - 0.4 m)^2.
double sigma_at(double z) {
  return 0.001 + 0.0019 * (z - 0.4) * (z - 0.4);
}

void add_noise(RgbdFrame& f, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> unit(0, 1);
  for (int v = 0; v < f.depth.rows; ++v)
    for (int u = 0; u < f.depth.cols; ++u) {
      float& z = f.depth.at<float>(v, u);
      if (z > 0) z = float(z + sigma_at(z) * unit(rng));
    }
}

// Three boxes of 30-60 mm on the table around the canvas centre.
test::SynthScene boxes() {
  test::SynthScene s;
  s.boxes.push_back({{0.04, -0.02}, {0.07, 0.045}, 0.03, 20 * kDeg, {40, 40, 200}});
  s.boxes.push_back({{-0.06, 0.05}, {0.045, 0.045}, 0.05, 0, {200, 60, 40}});
  s.boxes.push_back({{-0.04, -0.07}, {0.08, 0.035}, 0.06, -35 * kDeg, {60, 180, 60}});
  return s;
}

// The true scene: heights and labels of the boxes on the canonical grid.
void truth(const test::SynthScene& synth, const Scene& like, cv::Mat& height, cv::Mat& labels) {
  height = cv::Mat(like.rows(), like.cols(), CV_32F, cv::Scalar(0));
  labels = cv::Mat(like.rows(), like.cols(), CV_16U, cv::Scalar(0));
  for (int v = 0; v < like.rows(); ++v)
    for (int u = 0; u < like.cols(); ++u) {
      const Eigen::Vector2d xy = like.pixel_to_world(u, v);
      for (size_t k = 0; k < synth.boxes.size(); ++k)
        if (synth.boxes[k].contains_xy(xy.x(), xy.y())) {
          height.at<float>(v, u) = float(synth.boxes[k].height);
          labels.at<uint16_t>(v, u) = uint16_t(k + 1);
        }
    }
}

using test::jaw_atlas;
using test::search_predictor;

}  // namespace

TEST(PredictorViews, TiltedAndDistantViewsAgreeWithinTheSensorNoise) {
  test::SynthScene synth = boxes();
  // A 640 x 480 camera with a 60 degree horizontal field of view, as common RGB-D sensors have.
  synth.k = CameraIntrinsics{554, 554, 319.5, 239.5, 640, 480};
  const auto rule = cached_rule_atlas(jaw_atlas());
  int k = 0;
  for (const double tilt_deg : {0.0, 30.0, 45.0, 60.0})
    for (const double range : {0.4, 0.8, 1.2}) {
      const std::string view =
          "tilt " + std::to_string(int(tilt_deg)) + " deg, range " + std::to_string(range) + " m";
      const double t = tilt_deg * kDeg;
      // Round the table to the camera's side, looking at the canvas centre.
      synth.world_from_camera = test::look_at(
          {0.3 * range * std::sin(t), -range * std::sin(t), range * std::cos(t)}, {0, 0, 0});
      RgbdFrame frame = test::render(synth);
      add_noise(frame, uint64_t(100 + k++));
      frame.has_pose = true;
      frame.world_from_camera = synth.world_from_camera;
      const Scene s = scene_from_rgbd(frame, SceneFromCloudOptions{});
      cv::Mat true_height, labels;
      truth(synth, s, true_height, labels);
      // Heights: on the measured pixels away from the boxes' edges (a pixel there may hold the
      // side of a box or the table beside it), the error stays within the noise at that range
      // (along the ray: at most the depth sigma).
      cv::Mat edge;
      cv::morphologyEx(labels > 0, edge, cv::MORPH_GRADIENT, cv::Mat::ones(5, 5, CV_8U));
      std::vector<double> err;
      for (int v = 0; v < s.rows(); ++v)
        for (int u = 0; u < s.cols(); ++u)
          if (s.valid.at<uint8_t>(v, u) && !edge.at<uint8_t>(v, u))
            err.push_back(std::abs(s.height.at<float>(v, u) - true_height.at<float>(v, u)));
      ASSERT_GT(err.size(), 4000u) << view << ": too few measured pixels";
      std::sort(err.begin(), err.end());
      const double sigma = sigma_at(range + 0.1);  // the farthest of the canvas, roughly
      EXPECT_LT(err[err.size() / 2], 1.5 * sigma) << view;
      EXPECT_LT(err[size_t(0.95 * double(err.size()))], 4 * sigma + 0.002) << view;
      // Every box top is seen from every view, nine in ten of its pixels at least (at 1.2 m and
      // 60 degrees a camera pixel covers 2.2 x 4.3 mm, about four 1.5 mm scene pixels: the
      // surfaces between neighbouring camera pixels close the gaps), its median height within
      // the noise.
      cv::Mat inner;
      cv::erode(labels, inner, cv::Mat::ones(5, 5, CV_8U));
      for (size_t b = 0; b < synth.boxes.size(); ++b) {
        std::vector<float> top;
        const int n = cv::countNonZero(inner == int(b + 1));
        for (int v = 0; v < s.rows(); ++v)
          for (int u = 0; u < s.cols(); ++u)
            if (inner.at<uint16_t>(v, u) == b + 1 && s.valid.at<uint8_t>(v, u))
              top.push_back(s.height.at<float>(v, u));
        EXPECT_GT(10 * top.size(), size_t(9 * n)) << view << ", box " << b;
        ASSERT_FALSE(top.empty()) << view << ", box " << b;
        std::nth_element(top.begin(), top.begin() + long(top.size() / 2), top.end());
        EXPECT_NEAR(top[top.size() / 2], synth.boxes[b].height, 1.5 * sigma)
            << view << ", box " << b;
      }
      // The grasps: on the height segmentation, the best passes the rule on the true boxes.
      PredictorOptions o;
      o.min_agreement = 1;
      const PredictorResult r =
          search_predictor()->predict(s, *search_predictor()->analyse(s), jaw_atlas(), o);
      ASSERT_TRUE(r.feasible) << view;
      const PredictedGrasp& g = r.grasps.front();
      const uint16_t target = labels.at<uint16_t>(g.v, g.u);
      ASSERT_NE(target, 0) << view << ": grasp centre off the boxes at " << g.u << "," << g.v;
      const ObjectPlanes planes(labels.ptr<uint16_t>(), labels.rows, labels.cols,
                                rule->radius() + 1);
      EXPECT_TRUE(rule->evaluate(planes, g.u, g.v, target).test(g.angle_index, g.width_index))
          << view << ": the grasp at " << g.u << "," << g.v << " fails the rule";
    }
}

}  // namespace xg
