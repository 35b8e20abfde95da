// Jacquard scenes (core/formats/jacquard.cpp): the _grasps.txt reader, then the whole scene load
// (grasp lines into scene pixels and metres) beside fixed small images, so only the text varies.
#include <opencv2/imgcodecs.hpp>

#include "core/formats/jacquard.h"
#include "fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto& dir = xg::fuzz::clean();
  const std::string prefix = (dir / "0_fuzz").string();
  xg::fuzz::write(prefix + "_grasps.txt", {reinterpret_cast<const char*>(data), size});
  xg::fuzz::expect_error_or_value([&] { (void)xg::read_jacquard_grasps(prefix + "_grasps.txt"); });
  cv::Mat rgb(16, 16, CV_8UC3, cv::Scalar(90, 120, 150)), mask(16, 16, CV_8U, cv::Scalar(0));
  cv::Mat depth(16, 16, CV_32F, cv::Scalar(1.0f));
  mask(cv::Rect(5, 5, 6, 6)) = 255;
  depth(cv::Rect(5, 5, 6, 6)) = 0.95f;
  cv::imwrite(prefix + "_RGB.png", rgb);
  cv::imwrite(prefix + "_mask.png", mask);
  cv::imwrite(prefix + "_perfect_depth.tiff", depth);
  xg::fuzz::expect_error_or_value([&] { (void)xg::load_jacquard(prefix); });
  return 0;
}
