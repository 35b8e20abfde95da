#include "core/io/image_io.h"
#include "core/io/image_codec.h"

#include <opencv2/imgcodecs.hpp>

#include <filesystem>

#include "core/common/error.h"
#include "core/io/atomic_file.h"

namespace xg {

void save_image(const cv::Mat& image, const std::string& path) {
  if (image.empty()) fail("save_image: image for '", path, "' is empty (0 x 0)");
  std::string ext = std::filesystem::path(path).extension().string();
  if (ext.empty()) fail("save_image: '", path, "' has no extension (use .png)");
  std::vector<uchar> bytes;
  bool ok = false;
  try {
    ok = xg::encode_image_bytes(ext, image, bytes);
  } catch (const cv::Exception& e) {
    fail("save_image: cannot encode '", path, "': ", e.what());
  }
  if (!ok) fail("save_image: cannot encode '", path, "' as ", ext);
  write_file_atomic(path, std::string(bytes.begin(), bytes.end()));
}

cv::Mat load_image(const std::string& path) {
  std::string bytes = read_file(path, "load_image");
  cv::Mat raw(1, int(bytes.size()), CV_8U, bytes.data());
  cv::Mat image = xg::decode_image_bytes(raw, cv::IMREAD_UNCHANGED);
  if (image.empty()) fail("load_image: '", path, "' is not a readable image");
  return image;
}

cv::Mat bitmap_to_mat(const Bitmap& bitmap) {
  cv::Mat out(bitmap.height(), bitmap.width(), CV_8U, cv::Scalar(0));
  for (int y = 0; y < bitmap.height(); ++y)
    for (int x = 0; x < bitmap.width(); ++x)
      if (bitmap.get(x, y)) out.at<uchar>(y, x) = 255;
  return out;
}

}  // namespace xg
