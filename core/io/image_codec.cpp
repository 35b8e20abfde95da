#include "core/io/image_codec.h"

#include "core/common/plugin.h"

namespace xg {

namespace {
const CodecApi& codecs() {
  static const CodecApi& api = plugin_api<CodecApi>("xgrasp_codecs", "xgrasp_codecs_api");
  return api;
}
}  // namespace

bool encode_image_bytes(const std::string& ext, const cv::Mat& image, std::vector<uchar>& bytes) {
  return codecs().encode(ext, image, bytes);
}

cv::Mat decode_image_bytes(const cv::Mat& buffer, int flags) {
  return codecs().decode(buffer, flags);
}

}  // namespace xg
