#include "core/cloud/reproject.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <set>

#include "core/common/error.h"

namespace xg {

void FrameLabelOptions::validate(const std::string& what) const {
  if (!(min_depth_difference_m > 0 && min_depth_difference_m < 10))
    fail(what, ": min_depth_difference must be in (0, 10000) mm, got ",
         min_depth_difference_m * 1000, " mm");
  if (!(min_colour_difference > 0 && min_colour_difference <= 1))
    fail(what, ": min_colour_difference must be in (0, 1], got ", min_colour_difference);
  if (fill_background_px < 0 || fill_background_px > 256)
    fail(what, ": fill_background_px must be in [0, 256], got ", fill_background_px);
  if (min_object_px < 0) fail(what, ": min_object_px must be >= 0, got ", min_object_px);
}

namespace {

bool measured(float d) {
  return std::isfinite(d) && d > 0;
}

// Depth missing (0 or NaN) filled from measured 8-neighbours (their mean), one pixel deeper per
// pass, `passes` passes.
cv::Mat fill_depth(const cv::Mat& depth, int passes) {
  cv::Mat cur = depth.clone();
  for (int pass = 0; pass < passes; ++pass) {
    cv::Mat next = cur.clone();
    bool changed = false;
    for (int v = 0; v < cur.rows; ++v)
      for (int u = 0; u < cur.cols; ++u) {
        if (measured(cur.at<float>(v, u))) continue;
        double sum = 0;
        int n = 0;
        for (int dv = -1; dv <= 1; ++dv)
          for (int du = -1; du <= 1; ++du) {
            const int nu = u + du, nv = v + dv;
            if (nu < 0 || nv < 0 || nu >= cur.cols || nv >= cur.rows) continue;
            const float d = cur.at<float>(nv, nu);
            if (measured(d)) sum += d, ++n;
          }
        if (n) next.at<float>(v, u) = float(sum / n), changed = true;
      }
    cur = next;
    if (!changed) break;
  }
  return cur;
}

// A binary object image (CV_8U, non-zero = object) cleaned of specks and holes smaller than
// min_px, as instance labels (8-connected components, 1..K by area, largest first).
cv::Mat clean_and_label(const cv::Mat& object, int min_px, const std::string& what) {
  cv::Mat bin = object != 0;
  cv::Mat cc, stats, centroids;
  if (min_px > 0) {
    // Specks: small object regions.
    const int n = cv::connectedComponentsWithStats(bin, cc, stats, centroids, 8, CV_32S);
    for (int v = 0; v < bin.rows; ++v)
      for (int u = 0; u < bin.cols; ++u) {
        const int l = cc.at<int>(v, u);
        if (l > 0 && l < n && stats.at<int>(l, cv::CC_STAT_AREA) < min_px)
          bin.at<uint8_t>(v, u) = 0;
      }
    // Holes: small regions of background (4-connected, the complement of 8-connected objects)
    // that do not touch the image border.
    const cv::Mat free = bin == 0;
    const int m = cv::connectedComponentsWithStats(free, cc, stats, centroids, 4, CV_32S);
    for (int v = 0; v < bin.rows; ++v)
      for (int u = 0; u < bin.cols; ++u) {
        const int l = cc.at<int>(v, u);
        if (l <= 0 || l >= m) continue;
        const int x = stats.at<int>(l, cv::CC_STAT_LEFT), y = stats.at<int>(l, cv::CC_STAT_TOP);
        const int w = stats.at<int>(l, cv::CC_STAT_WIDTH), h = stats.at<int>(l, cv::CC_STAT_HEIGHT);
        const bool border = x == 0 || y == 0 || x + w == bin.cols || y + h == bin.rows;
        if (!border && stats.at<int>(l, cv::CC_STAT_AREA) < min_px) bin.at<uint8_t>(v, u) = 255;
      }
  }
  const int n = cv::connectedComponentsWithStats(bin, cc, stats, centroids, 8, CV_32S);
  if (n - 1 > 65535) fail(what, ": ", n - 1, " instances do not fit 16-bit labels");
  // Largest first; equal areas keep OpenCV's scan order (the first pixel met first).
  std::vector<int> order(size_t(std::max(0, n - 1)));
  std::iota(order.begin(), order.end(), 1);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return stats.at<int>(a, cv::CC_STAT_AREA) > stats.at<int>(b, cv::CC_STAT_AREA);
  });
  std::vector<uint16_t> relabel(size_t(std::max(1, n)), 0);
  for (size_t k = 0; k < order.size(); ++k) relabel[size_t(order[k])] = uint16_t(k + 1);
  cv::Mat out(bin.size(), CV_16U, cv::Scalar(0));
  for (int v = 0; v < bin.rows; ++v)
    for (int u = 0; u < bin.cols; ++u) {
      const int l = cc.at<int>(v, u);
      if (l > 0) out.at<uint16_t>(v, u) = relabel[size_t(l)];
    }
  return out;
}

}  // namespace

cv::Mat labels_from_background(const cv::Mat& depth, const cv::Mat& bgr,
                               const cv::Mat& background_depth, const cv::Mat& background_bgr,
                               const FrameLabelOptions& o) {
  const std::string what = "labels_from_background";
  o.validate(what);
  if (depth.empty() || depth.type() != CV_32F)
    fail(what, ": the depth must be a non-empty float image (metres)");
  if (background_depth.type() != CV_32F || background_depth.size() != depth.size())
    fail(what, ": the background depth must be a float image of the depth's size (", depth.cols,
         " x ", depth.rows, "), got ", background_depth.cols, " x ", background_depth.rows);
  const bool colour = !bgr.empty() && !background_bgr.empty();
  if (colour) {
    if (bgr.type() != CV_8UC3 || bgr.size() != depth.size())
      fail(what, ": the colour image must be 8-bit BGR of the depth's size (", depth.cols, " x ",
           depth.rows, "), got ", bgr.cols, " x ", bgr.rows);
    if (background_bgr.type() != CV_8UC3 || background_bgr.size() != depth.size())
      fail(what, ": the background colour must be 8-bit BGR of the depth's size (", depth.cols,
           " x ", depth.rows, "), got ", background_bgr.cols, " x ", background_bgr.rows);
  }
  const cv::Mat bg = fill_depth(background_depth, o.fill_background_px);
  const double colour_step = o.min_colour_difference * 255.0;
  cv::Mat object(depth.size(), CV_8U, cv::Scalar(0));
  for (int v = 0; v < depth.rows; ++v)
    for (int u = 0; u < depth.cols; ++u) {
      const float d = depth.at<float>(v, u), b = bg.at<float>(v, u);
      bool is = measured(d) && measured(b) && b - d > o.min_depth_difference_m;
      if (!is && colour) {
        const cv::Vec3b c = bgr.at<cv::Vec3b>(v, u), cb = background_bgr.at<cv::Vec3b>(v, u);
        for (int k = 0; k < 3 && !is; ++k) is = std::abs(int(c[k]) - int(cb[k])) > colour_step;
      }
      if (is) object.at<uint8_t>(v, u) = 255;
    }
  return clean_and_label(object, o.min_object_px, what);
}

namespace {

// An 8-bit label image (grey, or colour with one colour per instance; an alpha channel is not
// read): every value (colour) other than 0 (black) covering at least min_px pixels is an
// instance, the largest first; the pixels of rarer values (a binary mask's anti-aliased rim) are
// dropped. Empty when fewer than two values are that common: a binary mask.
cv::Mat labels_from_values(const cv::Mat& mask, int min_px) {
  const int channels = std::min(3, mask.channels());
  const auto key_at = [&](int v, int u) -> uint32_t {
    const uint8_t* p = mask.ptr<uint8_t>(v) + size_t(u) * size_t(mask.channels());
    uint32_t k = 0;
    for (int c = 0; c < channels; ++c) k = (k << 8) | p[c];
    return k;
  };
  std::map<uint32_t, int64_t> count;
  for (int v = 0; v < mask.rows; ++v)
    for (int u = 0; u < mask.cols; ++u)
      if (const uint32_t k = key_at(v, u)) ++count[k];
  std::vector<std::pair<int64_t, uint32_t>> common;
  for (const auto& [k, n] : count)
    if (n >= std::max(1, min_px)) common.push_back({n, k});
  if (common.size() < 2) return cv::Mat();
  if (common.size() > 65535) return cv::Mat();  // not labels: a photograph, say
  // Largest first; equal areas by value.
  std::stable_sort(common.begin(), common.end(),
                   [](const auto& a, const auto& b) { return a.first > b.first; });
  std::map<uint32_t, uint16_t> label;
  for (size_t k = 0; k < common.size(); ++k) label[common[k].second] = uint16_t(k + 1);
  cv::Mat out(mask.size(), CV_16U, cv::Scalar(0));
  for (int v = 0; v < mask.rows; ++v)
    for (int u = 0; u < mask.cols; ++u) {
      const auto it = label.find(key_at(v, u));
      if (it != label.end()) out.at<uint16_t>(v, u) = it->second;
    }
  return out;
}

}  // namespace

cv::Mat labels_from_mask(const cv::Mat& mask, const FrameLabelOptions& o) {
  const std::string what = "labels_from_mask";
  o.validate(what);
  if (mask.empty()) fail(what, ": the mask is empty");
  if (mask.depth() != CV_8U && mask.depth() != CV_16U)
    fail(what, ": the mask must be an 8- or 16-bit image, got OpenCV depth ", mask.depth());
  if (mask.type() == CV_16U) {
    std::set<uint16_t> values;
    for (int v = 0; v < mask.rows && values.size() < 2; ++v)
      for (int u = 0; u < mask.cols && values.size() < 2; ++u)
        if (mask.at<uint16_t>(v, u)) values.insert(mask.at<uint16_t>(v, u));
    if (values.size() >= 2) return mask.clone();  // a label image: its instances as given
  }
  if (mask.depth() == CV_8U) {
    const cv::Mat ids = labels_from_values(mask, o.min_object_px);
    if (!ids.empty()) return ids;
  }
  // Object where any channel is non-zero (an alpha channel is not a mask).
  std::vector<cv::Mat> channels;
  cv::split(mask, channels);
  cv::Mat object(mask.size(), CV_8U, cv::Scalar(0));
  for (size_t k = 0; k < std::min<size_t>(3, channels.size()); ++k) object |= channels[k] != 0;
  return clean_and_label(object, o.min_object_px, what);
}

}  // namespace xg
