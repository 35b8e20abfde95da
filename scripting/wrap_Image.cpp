// Lua type Image (cv::Mat, 8-bit gray or BGR) and module xg.image.
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <stdexcept>
#include <vector>

#include "core/io/image_io.h"
#include "scripting/modules.h"
#include "scripting/runtime.h"
#include "scripting/wrap_Image.h"

namespace xg::lua {

namespace {

cv::Mat& check(lua_State* L, int idx) {
  return check_type<cv::Mat>(L, idx, kImageType);
}

int w_Image_width(lua_State* L) {
  lua_pushinteger(L, check(L, 1).cols);
  return 1;
}
int w_Image_height(lua_State* L) {
  lua_pushinteger(L, check(L, 1).rows);
  return 1;
}
int w_Image_channels(lua_State* L) {
  lua_pushinteger(L, check(L, 1).channels());
  return 1;
}
int w_Image_get(lua_State* L) {
  cv::Mat& m = check(L, 1);
  const std::pair<int, int> pixel = check_pixel_args(L, 2, "Image:get", m.cols, m.rows, "image");
  const int x = pixel.first, y = pixel.second;
  if (m.channels() == 1) {
    switch (m.depth()) {
      case CV_8U:
        lua_pushinteger(L, m.at<uchar>(y, x));
        break;
      case CV_16U:
        lua_pushinteger(L, m.at<uint16_t>(y, x));
        break;
      case CV_32F:
        lua_pushnumber(L, m.at<float>(y, x));
        break;
      default:
        return raise_error(L, "Image:get: unsupported pixel type");
    }
    return 1;
  }
  cv::Vec3b p = m.at<cv::Vec3b>(y, x);
  for (int c = 0; c < 3; ++c) lua_pushinteger(L, p[c]);
  return 3;
}
int w_Image_max(lua_State* L) {
  cv::Mat& m = check(L, 1);
  double hi = 0;
  cv::minMaxLoc(m.reshape(1), nullptr, &hi);
  lua_pushnumber(L, hi);
  return 1;
}
int w_Image_count(lua_State* L) {
  cv::Mat& m = check(L, 1);
  cv::Mat gray = m;
  if (m.channels() > 1) cv::extractChannel(m, gray, 0);
  lua_pushinteger(L, cv::countNonZero(gray));
  return 1;
}
int w_Image_save(lua_State* L) {
  cv::Mat& m = check(L, 1);
  std::string path = check_path_arg(L, 2, true);
  return catch_except(L, [&] {
    save_image(m, path);
    return 0;
  });
}

int w_image_load(lua_State* L) {
  std::string path = check_path_arg(L, 1, false);
  cv::Mat m;
  catch_except(L, [&] {
    m = load_image(path);
    return 0;
  });
  push_image(L, std::move(m));
  return 1;
}

int w_image_hconcat(lua_State* L) {
  check_table_arg(L, 1);
  std::vector<cv::Mat> parts;
  for (lua_Integer k = 1; k <= lua_Integer(lua_rawlen(L, 1)); ++k) {
    lua_rawgeti(L, 1, k);
    parts.push_back(check(L, -1));
    lua_pop(L, 1);
  }
  cv::Mat out;
  catch_except(L, [&] {
    if (parts.empty()) throw std::runtime_error("xg.image.hconcat: no images");
    const int h = parts[0].rows;
    std::vector<cv::Mat> row;
    for (cv::Mat m : parts) {
      if (m.empty()) throw std::runtime_error("xg.image.hconcat: an image is empty");
      if (m.depth() != CV_8U) {
        double lo = 0, hi = 0;
        cv::minMaxLoc(m.reshape(1), &lo, &hi);
        m.convertTo(m, CV_8U, hi > lo ? 255.0 / (hi - lo) : 1.0,
                    hi > lo ? -lo * 255.0 / (hi - lo) : 0);
      }
      if (m.channels() == 1) cv::cvtColor(m, m, cv::COLOR_GRAY2BGR);
      if (m.rows != h)
        cv::resize(m, m, {std::max(1, m.cols * h / m.rows), h}, 0, 0, cv::INTER_NEAREST);
      row.push_back(m);
    }
    cv::hconcat(row, out);
    return 0;
  });
  push_image(L, std::move(out));
  return 1;
}

const Function methods[] = {
    {"width", w_Image_width, "img:width() -> integer\nWidth in pixels."},
    {"height", w_Image_height, "img:height() -> integer\nHeight in pixels."},
    {"channels", w_Image_channels,
     "img:channels() -> integer\n1 (gray, label or float image) or 3 (BGR)."},
    {"get", w_Image_get,
     "img:get(x, y) -> v | b, g, r\n"
     "The pixel at 0-based column x, row y: one value for a 1-channel image (8- or 16-bit "
     "integer, or float), b, g, r for a colour one. Error when (x, y) is outside the image."},
    {"count", w_Image_count,
     "img:count() -> integer\n"
     "The number of non-zero pixels (of the first channel for a colour image)."},
    {"max", w_Image_max,
     "img:max() -> number\n"
     "The largest value over all channels (e.g. the number of labels of a label image)."},
    {"save", w_Image_save,
     "img:save(path)\n"
     "Writes the image atomically, format by extension (.png, .jpg, .tiff, ...); error naming the "
     "path when it cannot be written or the extension is unknown."},
    {nullptr, nullptr, nullptr}};

const Function functions[] = {
    {"load", w_image_load,
     "xg.image.load(path) -> Image\n"
     "Reads an image file (PNG, JPEG, TIFF, ...) as stored: colour as BGR, 16-bit and float kept. "
     "Error naming the path when it is missing or unreadable."},
    {"hconcat", w_image_hconcat,
     "xg.image.hconcat({img, ...}) -> Image\n"
     "The images side by side, each made 8-bit BGR and scaled to the first one's height (label "
     "and float images are stretched to 0-255 for viewing). Error for an empty list or image."},
    {nullptr, nullptr, nullptr}};

}  // namespace

void push_image(lua_State* L, cv::Mat image) {
  const size_t bytes = image.total() * image.elemSize();
  push_type(L, kImageType, std::make_shared<cv::Mat>(std::move(image)));
  pace_gc(L, bytes);
}

void open_image(lua_State* L) {
  register_type(L, kImageType, methods,
                "An image (OpenCV matrix): 8-bit gray or BGR, 16-bit labels, or float maps.");
  register_module(L, "image", functions, "Image files and side-by-side composites.");
}

}  // namespace xg::lua
