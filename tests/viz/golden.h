#pragma once
// Golden-image checks: an image is compared with tests/golden/NAME.png within a tolerance (mean
// absolute difference per channel and the share of strongly different pixels). On a mismatch the
// actual image and the difference are written to golden-failures/ in the working directory (the
// build tree under ctest) and the test says where. XGRASP_UPDATE_GOLDEN=1 rewrites the goldens.
#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "tests/test_util.h"

namespace xg::test {

inline void expect_golden(const cv::Mat& actual, const std::string& name, double max_mean = 1.0,
                          double max_bad_share = 0.002) {
  namespace fs = std::filesystem;
  const fs::path golden = fs::path(source_root()) / "tests" / "golden" / (name + ".png");
  if (const char* u = std::getenv("XGRASP_UPDATE_GOLDEN"); u && std::string(u) == "1") {
    cv::imwrite(golden.string(), actual);
    return;
  }
  const cv::Mat want = cv::imread(golden.string(), cv::IMREAD_COLOR);
  const fs::path out_dir = fs::current_path() / "golden-failures";
  auto write_failure = [&](const cv::Mat& diff) {
    fs::create_directories(out_dir);
    cv::imwrite((out_dir / (name + ".actual.png")).string(), actual);
    if (!diff.empty()) cv::imwrite((out_dir / (name + ".diff.png")).string(), diff);
  };
  if (want.empty()) {
    write_failure({});
    FAIL() << "golden image " << golden << " is missing; the actual image is in " << out_dir
           << " (XGRASP_UPDATE_GOLDEN=1 creates the goldens)";
  }
  if (want.size() != actual.size() || want.type() != actual.type()) {
    write_failure({});
    FAIL() << name << ": size " << actual.cols << " x " << actual.rows << " differs from golden "
           << want.cols << " x " << want.rows << "; actual image in " << out_dir;
  }
  cv::Mat diff;
  cv::absdiff(actual, want, diff);
  const cv::Scalar m = cv::mean(diff);
  const double mean = (m[0] + m[1] + m[2]) / 3;
  cv::Mat grey;
  cv::Mat channels[3];
  cv::split(diff, channels);
  grey = cv::max(cv::max(channels[0], channels[1]), channels[2]);
  const double bad = double(cv::countNonZero(grey > 48)) / double(grey.total());
  if (mean > max_mean || bad > max_bad_share) {
    write_failure(diff * 4);
    ADD_FAILURE() << name << ": differs from " << golden << " (mean difference " << mean
                  << ", share of pixels off by > 48: " << bad << "); actual and difference in "
                  << out_dir;
  }
}

}  // namespace xg::test
