// libxgrasp_codecs.so: OpenCV's image codecs behind core/io/image_codec.h.
#include <opencv2/imgcodecs.hpp>

#include "core/io/image_codec.h"

namespace {

bool encode(const std::string& ext, const cv::Mat& image, std::vector<uchar>& bytes) {
  return cv::imencode(ext, image, bytes);
}

cv::Mat decode(const cv::Mat& buffer, int flags) {
  return cv::imdecode(buffer, flags);
}

}  // namespace

extern "C" __attribute__((visibility("default"))) const xg::CodecApi* xgrasp_codecs_api() {
  static const xg::CodecApi api{&encode, &decode};
  return &api;
}
