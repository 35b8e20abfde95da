#include "viz/footprint.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

#include "core/common/error.h"

namespace xg::viz {

namespace {

const cv::Scalar kFingerColours[] = {{0, 0, 230},   {0, 150, 255}, {200, 0, 200},
                                     {0, 190, 190}, {90, 60, 200}, {0, 100, 40}};

// `b` (atlas-sized, centred at the grasp) as a CV_8U mask of the output image: scene pixel
// (x0 + X, y0 + Y) of the crop maps to output pixels [X * scale, (X + 1) * scale).
cv::Mat to_output_mask(const Bitmap& b, int u, int v, int x0, int y0, int crop_w, int crop_h,
                       int scale) {
  cv::Mat m(crop_h * scale, crop_w * scale, CV_8U, cv::Scalar(0));
  const int c = (b.width() - 1) / 2;
  for (int y = 0; y < b.height(); ++y)
    for (int x = 0; x < b.width(); ++x) {
      if (!b.get(x, y)) continue;
      const int X = u - c + x - x0, Y = v - c + y - y0;
      if (X < 0 || Y < 0 || X >= crop_w || Y >= crop_h) continue;
      m(cv::Rect(X * scale, Y * scale, scale, scale)).setTo(255);
    }
  return m;
}

void blend(cv::Mat& img, const cv::Mat& mask, const cv::Scalar& colour, double alpha) {
  cv::Mat layer(img.size(), img.type(), colour);
  cv::Mat mixed;
  cv::addWeighted(layer, alpha, img, 1 - alpha, 0, mixed);
  mixed.copyTo(img, mask);
}

}  // namespace

Bitmap finger_tip(const Atlas& atlas, int k, int i, int j) {
  Bitmap tip = atlas.mask(i, j);
  tip &= atlas.finger_path(k, i, j);
  return tip;
}

cv::Point2d bitmap_centroid(const Bitmap& b) {
  double sx = 0, sy = 0;
  int64_t n = 0;
  for (int y = 0; y < b.height(); ++y)
    for (int x = 0; x < b.width(); ++x)
      if (b.get(x, y)) sx += x, sy += y, ++n;
  if (n == 0) return {-1, -1};
  return {sx / double(n), sy / double(n)};
}

cv::Mat grasp_footprints(const Scene& scene, const Atlas& atlas, const OverlayGrasp& g,
                         const FootprintOptions& o) {
  atlas.check_resolution(scene.m_per_px, "grasp_footprints");
  if (o.scale < 1 || o.scale > 8) fail("grasp_footprints: scale must be in [1, 8], got ", o.scale);
  if (o.crop_px < 0) fail("grasp_footprints: crop_px must be >= 0, got ", o.crop_px);
  if (g.angle_index < 0 || g.angle_index >= kNumAngles || g.width_index < 0 ||
      g.width_index >= kNumWidths)
    fail("grasp_footprints: action (", g.angle_index, ", ", g.width_index, ") is outside 72 x 12");
  if (g.u < 0 || g.v < 0 || g.u >= scene.cols() || g.v >= scene.rows())
    fail("grasp_footprints: point (", g.u, ", ", g.v, ") is outside the ", scene.cols(), " x ",
         scene.rows(), " scene");
  int x0 = 0, y0 = 0, w = scene.cols(), h = scene.rows();
  if (o.crop_px > 0) {
    w = h = o.crop_px;
    x0 = g.u - o.crop_px / 2;
    y0 = g.v - o.crop_px / 2;
  }
  // The crop may reach past the scene: those pixels stay grey.
  cv::Mat crop(h, w, CV_8UC3, cv::Scalar(128, 128, 128));
  const cv::Rect inside = cv::Rect(x0, y0, w, h) & cv::Rect(0, 0, scene.cols(), scene.rows());
  scene.rgb(inside).copyTo(
      crop(cv::Rect(inside.x - x0, inside.y - y0, inside.width, inside.height)));
  cv::Mat img;
  cv::resize(crop, img, {}, o.scale, o.scale, cv::INTER_NEAREST);

  const int i = g.angle_index, j = g.width_index, fingers = atlas.finger_count();
  if (o.sweep) {
    cv::Mat sweep = to_output_mask(atlas.path(i, j), g.u, g.v, x0, y0, w, h, o.scale);
    blend(img, sweep, {255, 200, 120}, 0.45);
  }
  const int c = (atlas.size() - 1) / 2;
  auto to_img = [&](cv::Point2d p) {
    return cv::Point(int(std::lround((g.u - c + p.x - x0 + 0.5) * o.scale)),
                     int(std::lround((g.v - c + p.y - y0 + 0.5) * o.scale)));
  };
  for (int k = 0; k < fingers; ++k) {
    const cv::Scalar colour =
        kFingerColours[k % (sizeof kFingerColours / sizeof kFingerColours[0])];
    const Bitmap tip = finger_tip(atlas, k, i, j);
    cv::Mat m = to_output_mask(tip, g.u, g.v, x0, y0, w, h, o.scale);
    blend(img, m, colour, 0.55);
    std::vector<std::vector<cv::Point>> contours;
    cv::findContours(m, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
    cv::drawContours(img, contours, -1, colour, 2, cv::LINE_AA);
    // The closing arrow: fingertip now -> fingertip at the smallest width.
    const cv::Point2d from = bitmap_centroid(tip), to = bitmap_centroid(finger_tip(atlas, k, i, 0));
    if (from.x < 0 || to.x < 0 || cv::norm(from - to) < 1.0) continue;
    cv::arrowedLine(img, to_img(from), to_img(to), cv::Scalar(255, 255, 255), 4, cv::LINE_AA, 0,
                    0.25);
    cv::arrowedLine(img, to_img(from), to_img(to), colour, 2, cv::LINE_AA, 0, 0.25);
  }
  cv::drawMarker(img, to_img({double(c), double(c)}), cv::Scalar(0, 255, 0), cv::MARKER_CROSS,
                 4 * o.scale + 6, 2);
  if (o.caption.empty()) return img;
  cv::Mat out(img.rows + 24, img.cols, CV_8UC3, cv::Scalar(255, 255, 255));
  img.copyTo(out(cv::Rect(0, 0, img.cols, img.rows)));
  cv::putText(out, o.caption, {6, img.rows + 17}, cv::FONT_HERSHEY_SIMPLEX, 0.45,
              cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  return out;
}

}  // namespace xg::viz
