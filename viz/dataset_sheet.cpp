#include "viz/dataset_sheet.h"

#include <opencv2/imgproc.hpp>

#include <filesystem>

#include "core/common/error.h"
#include "core/dataset/dataset.h"
#include "core/dataset/label_file.h"
#include "core/scene/scene.h"

namespace fs = std::filesystem;

namespace xg::viz {

void draw_action(cv::Mat& image, const Atlas& atlas, int i, int j, int u, int v) {
  const int c = (atlas.size() - 1) / 2;
  const Bitmap& mask = atlas.mask(i, j);
  const Bitmap& path = atlas.path(i, j);
  for (int y = 0; y < atlas.size(); ++y)
    for (int x = 0; x < atlas.size(); ++x) {
      int uu = u + x - c, vv = v + y - c;
      if (uu < 0 || vv < 0 || uu >= image.cols || vv >= image.rows) continue;
      cv::Vec3b& p = image.at<cv::Vec3b>(vv, uu);
      if (mask.get(x, y))
        p = cv::Vec3b(0, 0, 255);
      else if (path.get(x, y))
        p = cv::Vec3b(uchar(p[0] / 2 + 127), uchar(p[1] / 2), uchar(p[2] / 2));
    }
  cv::drawMarker(image, {u, v}, {255, 255, 255}, cv::MARKER_CROSS, 7, 1);
}

cv::Mat dataset_sheet(const std::string& dir, const std::vector<const Atlas*>& atlases,
                      const DatasetSheetOptions& o) {
  DatasetParams p = read_dataset_params(dir);
  if (atlases.size() != p.grippers.size())
    fail("dataset_sheet: ", atlases.size(), " atlases for ", p.grippers.size(), " grippers");
  if (o.scenes < 1 || o.tile_px < 32) fail("dataset_sheet: bad options");
  std::vector<int> rows;
  for (int k = 0; k < p.scenes && int(rows.size()) < o.scenes; ++k)
    if (scene_complete(dir, k)) rows.push_back(k);
  if (rows.empty()) fail("dataset_sheet: '", dir, "' holds no complete scene");
  const int cols = 2 + int(p.grippers.size());
  const int label_h = 18, t = o.tile_px;
  cv::Mat sheet(int(rows.size()) * (t + label_h) + label_h, cols * t, CV_8UC3,
                cv::Scalar(255, 255, 255));
  const auto font = cv::FONT_HERSHEY_SIMPLEX;
  std::vector<std::string> headers = {"scene", "height 0-100 mm"};
  for (const auto& g : p.grippers) headers.push_back(g.name);
  for (int c = 0; c < cols; ++c)
    cv::putText(sheet, headers[size_t(c)], {c * t + 4, 13}, font, 0.4, {0, 0, 0}, 1, cv::LINE_AA);
  for (size_t r = 0; r < rows.size(); ++r) {
    const fs::path d = fs::path(dir) / "scenes" / scene_dir_name(rows[r]);
    Scene s = load_dataset_scene(d.string());
    const int y0 = label_h + int(r) * (t + label_h);
    auto place = [&](const cv::Mat& img, int c) {
      cv::Mat tile;
      cv::resize(img, tile, {t, t}, 0, 0, cv::INTER_NEAREST);
      tile.copyTo(sheet(cv::Rect(c * t, y0, t, t)));
    };
    cv::Mat rgb = s.rgb.clone();
    std::vector<std::vector<cv::Point>> contours;
    cv::findContours(s.objects != 0, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
    cv::drawContours(rgb, contours, -1, {0, 255, 255}, 1);
    place(rgb, 0);
    cv::Mat h8, hc;
    s.height.convertTo(h8, CV_8U, 255.0 / 0.1);
    cv::applyColorMap(h8, hc, cv::COLORMAP_VIRIDIS);
    place(hc, 1);
    std::string caption = s.name;
    for (const auto& info : s.object_info) caption += " " + info.family;
    cv::putText(sheet, caption, {4, y0 + t + 13}, font, 0.4, {0, 0, 0}, 1, cv::LINE_AA);
    for (size_t g = 0; g < p.grippers.size(); ++g) {
      // Checked against the scene before any point indexes an image with it.
      const std::string path = (d / ("labels-" + p.grippers[g].name + ".xgl")).string();
      LabelFile l = read_labels(path);
      check_scene_labels(p, p.grippers[g], s, l, path);
      cv::Mat view = s.rgb / 2 + cv::Scalar(100, 100, 100);
      size_t best = l.points.size();
      int best_n = 0;
      for (size_t k = 0; k < l.points.size(); ++k) {
        int n = l.feasible[k].count();
        cv::Vec3b colour = n == 0   ? cv::Vec3b(170, 170, 170)
                           : n < 20 ? cv::Vec3b(0, 220, 255)
                                    : cv::Vec3b(0, 180, 0);
        view.at<cv::Vec3b>(l.points[k].v, l.points[k].u) = colour;
        if (n > best_n) {
          best_n = n;
          best = k;
        }
      }
      if (best < l.points.size()) {
        // The smallest feasible width at that point, first angle with it.
        for (int j = 0, done = 0; j < kNumWidths && !done; ++j)
          for (int i = 0; i < kNumAngles && !done; ++i)
            if (l.feasible[best].test(i, j)) {
              draw_action(view, *atlases[g], i, j, l.points[best].u, l.points[best].v);
              done = 1;
            }
      }
      place(view, int(2 + g));
    }
  }
  return sheet;
}

}  // namespace xg::viz
