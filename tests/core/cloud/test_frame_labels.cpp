// Ground truth of real frames (core/cloud/reproject.h): labels from a mask or from an empty
// background capture, and labels carried through the same levelling and reprojection as the depth.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "core/cloud/reproject.h"
#include "core/common/error.h"
#include "tests/core/cloud/synthetic_scene.h"

namespace xg {

namespace {

using test::error_of;

// The frame's true instance labels: the box (1-based) each pixel's colour says it shows.
cv::Mat box_labels(const test::SynthScene& synth, const RgbdFrame& frame) {
  cv::Mat out(frame.rgb.size(), CV_16U, cv::Scalar(0));
  for (int v = 0; v < out.rows; ++v)
    for (int u = 0; u < out.cols; ++u)
      for (size_t b = 0; b < synth.boxes.size(); ++b)
        if (frame.rgb.at<cv::Vec3b>(v, u) == synth.boxes[b].bgr) out.at<uint16_t>(v, u) = b + 1;
  return out;
}

int count(const cv::Mat& labels, int label) {
  return cv::countNonZero(labels == label);
}

TEST(CloudFrameLabels, LabelsTravelWithTheDepth) {
  const test::SynthScene synth = test::two_boxes();
  RgbdFrame frame = test::render(synth);
  frame.has_pose = true;
  frame.world_from_camera = synth.world_from_camera;
  const cv::Mat labels = box_labels(synth, frame);
  SceneFromCloudOptions opt;
  const Scene plain = scene_from_rgbd(frame, opt);
  const Scene s = scene_from_rgbd(frame, opt, labels, "box");
  // The same scene, with the masks added.
  EXPECT_EQ(cv::countNonZero(plain.valid != s.valid), 0);
  EXPECT_EQ(cv::norm(plain.height, s.height, cv::NORM_INF), 0);
  ASSERT_EQ(s.objects.type(), CV_16U);
  ASSERT_EQ(s.object_info.size(), 2u);
  EXPECT_EQ(s.object_info[0].label, 1);
  EXPECT_EQ(s.object_info[1].family, "box");
  for (int b = 0; b < 2; ++b) {
    // Each mask is the box's footprint in the scene (its top seen from above), and its pixels
    // show the box (its top, or a wall at the rim), not the table.
    const cv::Mat mask = s.objects == b + 1;
    EXPECT_GE(test::iou(mask, test::analytic_footprint(synth, s, b)), 0.85) << "box " << b;
    int n = 0, raised = 0;
    for (int v = 0; v < s.rows(); ++v)
      for (int u = 0; u < s.cols(); ++u)
        if (mask.at<uint8_t>(v, u)) {
          ASSERT_TRUE(s.valid.at<uint8_t>(v, u));
          ++n;
          raised += s.height.at<float>(v, u) > 0.5 * synth.boxes[size_t(b)].height;
        }
    EXPECT_GE(raised, 0.97 * n) << "box " << b;
  }
  // A label image of another size is an error naming both sizes.
  const std::string e = error_of([&] { scene_from_rgbd(frame, opt, cv::Mat(10, 20, CV_16U), ""); });
  EXPECT_NE(e.find("labels are 20 x 10, the depth image is 640 x 480"), std::string::npos) << e;
  EXPECT_NE(
      error_of([&] { scene_from_rgbd(frame, opt, cv::Mat(480, 640, CV_32F), ""); }).find("16-bit"),
      std::string::npos);
  // Per-point labels of the wrong count.
  PointCloud one;
  one.points.emplace_back(0.f, 0.f, 0.f);
  one.width = one.height = 1;
  EXPECT_NE(error_of([&] {
              scene_from_world_cloud(one, opt, std::vector<uint16_t>{});
            }).find("0 point labels for 1 points"),
            std::string::npos);
}

TEST(CloudFrameLabels, FromBackgroundDepthAndColour) {
  test::SynthScene synth = test::two_boxes();
  // A flat third box, 5 mm thick: too thin for the depth difference, found by its colour.
  synth.boxes.push_back({{0.08, 0.07}, {0.05, 0.03}, 0.005, 0, {30, 200, 30}});
  const RgbdFrame frame = test::render(synth);
  test::SynthScene empty = synth;
  empty.boxes.clear();
  RgbdFrame bg = test::render(empty);
  const cv::Mat truth = box_labels(synth, frame);
  // The background's depth is missing in a patch under box 0: filled from around it.
  const cv::Moments m0 = cv::moments(truth == 1, true);
  const cv::Point c0(int(m0.m10 / m0.m00), int(m0.m01 / m0.m00));
  ASSERT_EQ(truth.at<uint16_t>(c0), 1);
  bg.depth(cv::Rect(c0.x - 3, c0.y - 3, 7, 7)).setTo(0);
  // Specks: a few single pixels 5 cm nearer (sensor noise).
  RgbdFrame noisy = frame;
  for (int k = 0; k < 5; ++k) noisy.depth.at<float>(20 + 30 * k, 15) -= 0.05f;

  FrameLabelOptions o;
  const cv::Mat depth_only = labels_from_background(noisy.depth, cv::Mat(), bg.depth, cv::Mat(), o);
  double k = 0;
  cv::minMaxLoc(depth_only, nullptr, &k);
  EXPECT_EQ(k, 2) << "the two tall boxes; the flat one and the specks are not found by depth";
  const cv::Mat both = labels_from_background(noisy.depth, noisy.rgb, bg.depth, bg.rgb, o);
  cv::minMaxLoc(both, nullptr, &k);
  ASSERT_EQ(k, 3);
  // Largest first, each instance one box (within an edge pixel of its silhouette).
  int last = 1 << 30;
  for (int l = 1; l <= 3; ++l) {
    EXPECT_LE(count(both, l), last);
    last = count(both, l);
  }
  for (int b = 1; b <= 3; ++b) {
    const cv::Mat t = truth == b;
    int best = 0;
    for (int l = 1; l <= 3; ++l) best = std::max(best, cv::countNonZero(t & (both == l)));
    EXPECT_GE(best, 0.97 * cv::countNonZero(t)) << "box " << b;
  }
  for (int k2 = 0; k2 < 5; ++k2) EXPECT_EQ(both.at<uint16_t>(20 + 30 * k2, 15), 0);
  // Mismatched sizes are errors naming them.
  const std::string e = error_of(
      [&] { labels_from_background(frame.depth, cv::Mat(), cv::Mat(4, 4, CV_32F), cv::Mat(), o); });
  EXPECT_NE(e.find("(640 x 480), got 4 x 4"), std::string::npos) << e;
  o.min_colour_difference = 0;
  EXPECT_NE(error_of([&] {
              labels_from_background(frame.depth, cv::Mat(), bg.depth, cv::Mat(), o);
            }).find("min_colour_difference"),
            std::string::npos);
}

TEST(CloudFrameLabels, FromMasks) {
  FrameLabelOptions o;
  o.min_object_px = 20;
  cv::Mat mask(60, 80, CV_8U, cv::Scalar(0));
  cv::rectangle(mask, cv::Rect(5, 5, 10, 10), 255, cv::FILLED);    // 100 px
  cv::rectangle(mask, cv::Rect(40, 20, 20, 15), 255, cv::FILLED);  // 300 px, with a hole
  mask.at<uint8_t>(27, 50) = 0;
  mask.at<uint8_t>(50, 70) = 255;  // a speck
  const cv::Mat l = labels_from_mask(mask, o);
  ASSERT_EQ(l.type(), CV_16U);
  EXPECT_EQ(count(l, 1), 300) << "the larger first, its hole filled";
  EXPECT_EQ(count(l, 2), 100);
  EXPECT_EQ(count(l, 3), 0);
  EXPECT_EQ(l.at<uint16_t>(50, 70), 0);
  // A colour mask: any channel.
  cv::Mat colour(60, 80, CV_8UC3, cv::Scalar(0, 0, 0));
  colour(cv::Rect(5, 5, 10, 10)).setTo(cv::Scalar(0, 0, 9));
  EXPECT_EQ(count(labels_from_mask(colour, o), 1), 100);
  // An 8-bit label image: two touching objects stay apart, each value one instance, the larger
  // first; a value on fewer than min_object_px pixels (an anti-aliased rim) is dropped.
  cv::Mat grey_ids(60, 80, CV_8U, cv::Scalar(0));
  grey_ids(cv::Rect(0, 0, 10, 10)).setTo(1);
  grey_ids(cv::Rect(10, 0, 20, 10)).setTo(2);
  grey_ids.at<uint8_t>(30, 30) = 200;
  const cv::Mat g8 = labels_from_mask(grey_ids, o);
  EXPECT_EQ(count(g8, 1), 200);
  EXPECT_EQ(count(g8, 2), 100);
  EXPECT_EQ(g8.at<uint16_t>(5, 15), 1);
  EXPECT_EQ(g8.at<uint16_t>(5, 5), 2);
  EXPECT_EQ(g8.at<uint16_t>(30, 30), 0);
  // A colour label image: one colour per instance.
  cv::Mat colour_ids(60, 80, CV_8UC3, cv::Scalar(0, 0, 0));
  colour_ids(cv::Rect(0, 0, 10, 10)).setTo(cv::Scalar(255, 0, 0));
  colour_ids(cv::Rect(10, 0, 10, 10)).setTo(cv::Scalar(0, 255, 0));
  const cv::Mat c8 = labels_from_mask(colour_ids, o);
  EXPECT_EQ(count(c8, 1) + count(c8, 2), 200);
  EXPECT_NE(c8.at<uint16_t>(5, 5), c8.at<uint16_t>(5, 15));
  // A binary mask with an anti-aliased rim: one common value, so connected components as before.
  cv::Mat rim = mask.clone();
  rim.at<uint8_t>(4, 5) = 128;
  rim.at<uint8_t>(4, 6) = 64;
  EXPECT_EQ(count(labels_from_mask(rim, o), 1), 300);
  // A 16-bit label image stays as it is; a 16-bit image with one value is a binary mask.
  cv::Mat ids(60, 80, CV_16U, cv::Scalar(0));
  ids(cv::Rect(0, 0, 10, 10)).setTo(7);
  ids(cv::Rect(10, 0, 10, 10)).setTo(3);  // touching: only the label image tells them apart
  EXPECT_EQ(cv::norm(labels_from_mask(ids, o), ids, cv::NORM_INF), 0);
  cv::Mat one(60, 80, CV_16U, cv::Scalar(0));
  one(cv::Rect(0, 0, 10, 10)).setTo(65535);
  one(cv::Rect(30, 30, 10, 10)).setTo(65535);
  cv::Mat lo = labels_from_mask(one, o);
  EXPECT_EQ(count(lo, 1) + count(lo, 2), 200);
  EXPECT_EQ(count(lo, 1), 100);
  EXPECT_NE(error_of([&] { labels_from_mask(cv::Mat(), o); }).find("empty"), std::string::npos);
  EXPECT_NE(error_of([&] { labels_from_mask(cv::Mat(4, 4, CV_32F), o); }).find("8- or 16-bit"),
            std::string::npos);
}

}  // namespace

}  // namespace xg
