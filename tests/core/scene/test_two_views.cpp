// The two views of a synthetic scene agree: the perspective RGB-D camera, reprojected through PCL
// into the canonical frame, matches the direct top-down render.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <opencv2/imgproc.hpp>

#include "core/cloud/reproject.h"
#include "core/cloud/segment.h"
#include "core/scene/synthetic.h"

namespace xg {

namespace {

double iou(const cv::Mat& a, const cv::Mat& b) {
  double inter = cv::countNonZero(a & b), uni = cv::countNonZero(a | b);
  return uni > 0 ? inter / uni : 1.0;
}

struct Agreement {
  double iou = 0;
  double median_height_error_m = 0;
};

Agreement compare(const SyntheticScene& s, bool use_pose) {
  RgbdFrame frame = s.camera;
  frame.has_pose = use_pose;
  SceneFromCloudOptions so;
  so.rows = s.scene.rows();
  so.cols = s.scene.cols();
  so.m_per_px = s.scene.m_per_px;
  Scene re = scene_from_rgbd(frame, so);
  // Object pixels: above 5 mm in the reprojection vs the ground-truth masks. Compare where the
  // camera saw the table or an object (occlusion shadows are unknown, not wrong), and leave out
  // pixels whose true height is within 3 mm (3 sigma of the noise) of the 5 mm threshold: there
  // depth alone cannot tell a thin part from the table.
  // Also leave out the one-pixel ring just outside each object: those pixels are partly covered,
  // so the point bins of the reprojection see the object where the top-down render's pixel
  // centre misses it.
  cv::Mat ambiguous = (s.scene.height > 0.002) & (s.scene.height < 0.008);
  cv::Mat objects = s.scene.objects != 0, grown;
  cv::dilate(objects, grown, cv::Mat());
  cv::Mat seen = (re.valid != 0) & ~ambiguous & ~(grown & ~objects);
  cv::Mat truth = (s.scene.objects != 0) & seen;
  cv::Mat found = (re.height > 0.005) & seen;
  found.convertTo(found, CV_8U);
  Agreement a;
  a.iou = iou(truth, found);
  std::vector<double> errors;
  cv::Mat inner;
  cv::erode(truth, inner, cv::Mat(), {-1, -1}, 2);  // away from edges, where a pixel is mixed
  for (int v = 0; v < re.rows(); ++v)
    for (int u = 0; u < re.cols(); ++u)
      if (inner.at<uint8_t>(v, u) && re.valid.at<uint8_t>(v, u))
        errors.push_back(std::abs(re.height.at<float>(v, u) - s.scene.height.at<float>(v, u)));
  std::sort(errors.begin(), errors.end());
  a.median_height_error_m = errors.empty() ? 1.0 : errors[errors.size() / 2];
  return a;
}

}  // namespace

TEST(TwoViews, ReprojectedCameraAgreesWithTheTopDownRender) {
  for (bool noise : {false, true})
    for (uint64_t seed = 0; seed < 12; ++seed) {
      SyntheticSceneOptions o;
      o.seed = seed;
      o.split = Split::Test;
      o.camera.noise.enabled = noise;
      SyntheticScene s = generate_scene(o);
      for (bool use_pose : {true, false}) {
        Agreement a = compare(s, use_pose);
        std::printf("seed %d noise %d pose %d: IoU %.3f, median height error %.2f mm\n", int(seed),
                    int(noise), int(use_pose), a.iou, a.median_height_error_m * 1000);
        // With the true pose the frames coincide. Without it the fitted plane leaves the yaw
        // free, so only the pose-given case is compared pixel for pixel.
        if (!use_pose) continue;
        EXPECT_GE(a.iou, 0.9) << "seed " << seed << " noise " << noise;
        EXPECT_LE(a.median_height_error_m, noise ? 0.003 : 0.0015) << "seed " << seed;
      }
    }
}

TEST(TwoViews, SegmentationFindsEachPlacedObject) {
  SyntheticSceneOptions o;
  o.seed = 5;
  o.max_objects = 3;
  o.multi_fraction = 1.0;
  SyntheticScene s = generate_scene(o);
  SceneFromCloudOptions so;
  cv::Mat labels = segment_objects(s.camera, so);
  double max_label = 0;
  cv::minMaxLoc(labels, nullptr, &max_label);
  EXPECT_EQ(int(max_label), int(s.objects.size()));
  // Every found cluster overlaps exactly one ground-truth object mostly.
  for (int l = 1; l <= int(max_label); ++l) {
    cv::Mat cluster = labels == l;
    int best = 0;
    for (const auto& info : s.scene.object_info)
      best = std::max(best, cv::countNonZero(cluster & (s.scene.objects == info.label)));
    EXPECT_GE(best, 0.8 * cv::countNonZero(cluster)) << "cluster " << l;
  }
}

}  // namespace xg
