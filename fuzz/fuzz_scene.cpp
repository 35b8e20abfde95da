// Scene folders (core/scene/scene.cpp, load_scene): scene.json beside fixed small images, so the
// metadata (format, version, resolution, objects, camera and pose, size) is what varies.
#include <opencv2/imgcodecs.hpp>

#include "core/scene/scene.h"
#include "fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto dir = xg::fuzz::clean() / "scene";
  xg::fuzz::write(dir / "scene.json", {reinterpret_cast<const char*>(data), size});
  cv::Mat objects(16, 16, CV_16U, cv::Scalar(0));
  objects(cv::Rect(4, 4, 8, 8)) = 1;
  cv::imwrite((dir / "rgb.png").string(), cv::Mat(16, 16, CV_8UC3, cv::Scalar(80, 90, 100)));
  cv::imwrite((dir / "height.tiff").string(), cv::Mat(16, 16, CV_32F, cv::Scalar(0.01f)));
  cv::imwrite((dir / "valid.png").string(), cv::Mat(16, 16, CV_8U, cv::Scalar(255)));
  cv::imwrite((dir / "objects.png").string(), objects);
  xg::fuzz::expect_error_or_value([&] { (void)xg::load_scene(dir.string()); });
  return 0;
}
