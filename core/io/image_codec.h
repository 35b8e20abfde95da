#pragma once
// Image encoding and decoding through OpenCV's codecs (PNG, TIFF, JPEG, ...), which live in the
// plugin libxgrasp_codecs.so (core/common/plugin.h): libopencv_imgcodecs brings about 140 shared
// libraries (GDAL among them) and costs about 90 ms to load, so it is loaded the first time an
// image is encoded or decoded, not when a program starts.
#include <opencv2/core.hpp>

#include <string>
#include <vector>

namespace xg {

// cv::imencode(ext, image, bytes): false when OpenCV cannot encode `image` as `ext` (".png",
// ".tiff", ...). OpenCV's exceptions pass through.
bool encode_image_bytes(const std::string& ext, const cv::Mat& image, std::vector<uchar>& bytes);
// cv::imdecode(buffer, flags) (flags: cv::IMREAD_*): an empty Mat when `buffer` is not an image.
cv::Mat decode_image_bytes(const cv::Mat& buffer, int flags);

// The plugin's function table (core/io/codecs_plugin.cpp).
struct CodecApi {
  bool (*encode)(const std::string& ext, const cv::Mat& image, std::vector<uchar>& bytes);
  cv::Mat (*decode)(const cv::Mat& buffer, int flags);
};

}  // namespace xg
