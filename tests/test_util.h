#pragma once
// Helpers shared by the gtest binaries: the source tree, a fresh temp folder per test, and
// geometric measurements on bitmaps.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "core/common/bitmap.h"
#include "core/common/build_info.h"

namespace xg::test {

inline std::string source_root() {
  return xg::build::kSourceRoot;
}
inline std::string shared_dir() {
  return source_root() + "/../shared";
}

// A new empty folder under the system temp dir, named after the running test.
inline std::filesystem::path temp_dir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  auto dir = std::filesystem::temp_directory_path() /
             ("xgrasp-test-" + std::string(info->test_suite_name()) + "-" + info->name());
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

// True when `needle` occurs in `s` (for checking error messages).
inline bool contains(const std::string& s, const std::string& needle) {
  return s.find(needle) != std::string::npos;
}

// Writes `text` to `p` as is (fixtures).
inline void write_text(const std::filesystem::path& p, const std::string& text) {
  std::ofstream(p, std::ios::binary) << text;
}

// True when every set pixel of `a` lies within `radius` pixels (Chebyshev) of a set pixel of b.
inline bool within_border(const Bitmap& a, const Bitmap& b, int radius) {
  for (int y = 0; y < a.height(); ++y)
    for (int x = 0; x < a.width(); ++x) {
      if (!a.get(x, y)) continue;
      bool near = false;
      for (int dy = -radius; dy <= radius && !near; ++dy)
        for (int dx = -radius; dx <= radius && !near; ++dx) near = b.get(x + dx, y + dy);
      if (!near) return false;
    }
  return true;
}

}  // namespace xg::test
