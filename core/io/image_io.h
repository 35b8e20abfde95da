#pragma once
// Image files through OpenCV, written atomically. Images are cv::Mat (8-bit BGR or gray).
#include <opencv2/core.hpp>

#include <string>

#include "core/common/bitmap.h"

namespace xg {

// Writes PNG (or any extension OpenCV knows) atomically; throws xg::Error naming the path.
void save_image(const cv::Mat& image, const std::string& path);
// Reads an image (8-bit, colour kept); throws xg::Error naming the path when unreadable.
cv::Mat load_image(const std::string& path);
// A bitmap as an 8-bit image: 255 where set.
cv::Mat bitmap_to_mat(const Bitmap& bitmap);

}  // namespace xg
