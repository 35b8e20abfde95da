#pragma once
// Private helpers of the dataset loaders (core/formats/*.cpp): file checks, image decoding and
// strict number parsing, all failing with xg::Error messages that name the file.
#include <opencv2/core.hpp>

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace xg::formats {

// Throws "`what`: 'path' is missing" (or "is a folder").
void require_file(const std::string& path, const std::string& what);
// Decodes an image file with cv::imdecode `flags`; throws naming the file when it is missing,
// empty or not a readable image.
cv::Mat read_image(const std::string& path, int flags, const std::string& what);
// Whitespace-trimmed view.
std::string_view trim(std::string_view s);
// Splits on any of `separators`, dropping empty pieces when `skip_empty`.
std::vector<std::string_view> split(std::string_view s, std::string_view separators,
                                    bool skip_empty);
// The whole token as a double ("nan" and "inf" accepted), or nullopt.
std::optional<double> parse_double(std::string_view token);
// The file's lines (without line endings).
std::vector<std::string> read_lines(const std::string& path, const std::string& what);

}  // namespace xg::formats
