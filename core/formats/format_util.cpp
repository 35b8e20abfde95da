#include "core/formats/format_util.h"
#include "core/io/image_codec.h"

#include <opencv2/imgcodecs.hpp>

#include <charconv>
#include <filesystem>

#include "core/common/error.h"
#include "core/io/atomic_file.h"

namespace fs = std::filesystem;

namespace xg::formats {

void require_file(const std::string& path, const std::string& what) {
  std::error_code ec;
  if (!fs::exists(path, ec)) fail(what, ": '", path, "' is missing");
  if (fs::is_directory(path, ec)) fail(what, ": '", path, "' is a folder, not a file");
}

cv::Mat read_image(const std::string& path, int flags, const std::string& what) {
  require_file(path, what);
  std::string bytes = read_file(path, what);
  if (bytes.empty()) fail(what, ": '", path, "' is empty (0 bytes)");
  cv::Mat image;
  try {
    image = xg::decode_image_bytes(cv::Mat(1, int(bytes.size()), CV_8U, bytes.data()), flags);
  } catch (const cv::Exception& e) {
    fail(what, ": '", path, "' is not a readable image: ", e.what());
  }
  if (image.empty())
    fail(what, ": '", path, "' is not a readable image (corrupt or unknown format)");
  return image;
}

std::string_view trim(std::string_view s) {
  const char* ws = " \t\r\n\f\v";
  const size_t b = s.find_first_not_of(ws);
  if (b == std::string_view::npos) return {};
  const size_t e = s.find_last_not_of(ws);
  return s.substr(b, e - b + 1);
}

std::vector<std::string_view> split(std::string_view s, std::string_view separators,
                                    bool skip_empty) {
  std::vector<std::string_view> out;
  size_t start = 0;
  while (true) {
    const size_t pos = s.find_first_of(separators, start);
    const std::string_view piece =
        s.substr(start, pos == std::string_view::npos ? pos : pos - start);
    if (!(skip_empty && piece.empty())) out.push_back(piece);
    if (pos == std::string_view::npos) break;
    start = pos + 1;
  }
  return out;
}

std::optional<double> parse_double(std::string_view token) {
  token = trim(token);
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  if (token.empty()) return std::nullopt;
  double value = 0;  // from_chars: locale-independent, whole token or nothing
  const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
  if (ec != std::errc() || end != token.data() + token.size()) return std::nullopt;
  return value;
}

std::vector<std::string> read_lines(const std::string& path, const std::string& what) {
  require_file(path, what);
  const std::string text = read_file(path, what);
  std::vector<std::string> lines;
  size_t start = 0;
  while (start < text.size()) {
    size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    std::string line = text.substr(start, end - start);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    lines.push_back(std::move(line));
    start = end + 1;
  }
  return lines;
}

}  // namespace xg::formats
