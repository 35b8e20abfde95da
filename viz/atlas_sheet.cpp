#include "viz/atlas_sheet.h"

#include <opencv2/imgproc.hpp>

#include <cstdio>

#include "core/common/error.h"

namespace xg::viz {

cv::Mat action_image(const Atlas& atlas, int i, int j) {
  const int n = atlas.size();
  cv::Mat img(n, n, CV_8UC3, cv::Scalar(255, 255, 255));
  const Bitmap& mask = atlas.mask(i, j);
  const Bitmap& path = atlas.path(i, j);
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      bool m = mask.get(x, y), p = path.get(x, y);
      if (m && p)
        img.at<cv::Vec3b>(y, x) = {200, 0, 200};
      else if (m)
        img.at<cv::Vec3b>(y, x) = {0, 0, 230};
      else if (p)
        img.at<cv::Vec3b>(y, x) = {230, 120, 0};
    }
  int c = (n - 1) / 2;
  img.at<cv::Vec3b>(c, c) = {0, 0, 0};
  return img;
}

cv::Mat atlas_sheet(const Atlas& atlas, const AtlasSheetOptions& o) {
  if (o.tile_px < 8 || o.tile_px > 512)
    fail("atlas_sheet: tile_px must be in [8, 512], got ", o.tile_px);
  if (o.angle_stride < 1 || o.angle_stride > 72)
    fail("atlas_sheet: angle_stride must be in [1, 72], got ", o.angle_stride);
  const int rows = (kNumAngles + o.angle_stride - 1) / o.angle_stride;
  const int gap = 2;
  const int left = o.labels ? 48 : 0, top = o.labels ? 40 : 0;
  const int cell = o.tile_px + gap;
  cv::Mat sheet(top + rows * cell + gap, left + kNumWidths * cell + gap, CV_8UC3,
                cv::Scalar(235, 235, 235));
  const auto font = cv::FONT_HERSHEY_SIMPLEX;
  char text[64];
  if (o.labels) {
    std::snprintf(text, sizeof text, "%s  %.2f mm/px  %d px", atlas.gripper_name().c_str(),
                  atlas.m_per_px() * 1000, atlas.size());
    cv::putText(sheet, text, {4, 14}, font, 0.4, {0, 0, 0}, 1, cv::LINE_AA);
    for (int j = 0; j < kNumWidths; ++j) {
      std::snprintf(text, sizeof text, "j%d %.0fmm", j, atlas.width_m(j) * 1000);
      cv::putText(sheet, text, {left + j * cell + 2, top - 6}, font, 0.3, {0, 0, 0}, 1,
                  cv::LINE_AA);
    }
  }
  for (int r = 0; r < rows; ++r) {
    int i = r * o.angle_stride;
    int y0 = top + r * cell + gap;
    if (o.labels) {
      std::snprintf(text, sizeof text, "%3.0f", Atlas::angle_deg(i));
      cv::putText(sheet, text, {4, y0 + o.tile_px / 2 + 4}, font, 0.4, {0, 0, 0}, 1, cv::LINE_AA);
    }
    for (int j = 0; j < kNumWidths; ++j) {
      cv::Mat tile;
      cv::resize(action_image(atlas, i, j), tile, {o.tile_px, o.tile_px}, 0, 0, cv::INTER_AREA);
      tile.copyTo(sheet(cv::Rect(left + j * cell + gap, y0, o.tile_px, o.tile_px)));
    }
  }
  return sheet;
}

}  // namespace xg::viz
