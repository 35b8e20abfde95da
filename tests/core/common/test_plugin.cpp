// core/common/plugin.h: plugins load from the folder beside libxgrasp_core.so, once, and a missing
// library or symbol is an error naming it.
#include "core/common/plugin.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <opencv2/core.hpp>

#include "core/common/error.h"
#include "core/io/image_codec.h"

namespace xg {
namespace {

TEST(Plugin, DirIsBesideTheCoreLibrary) {
  const std::filesystem::path dir = plugin_dir();
  EXPECT_EQ(dir.filename(), "xgrasp");
  EXPECT_TRUE(std::filesystem::exists(dir.parent_path() / "libxgrasp_core.so")) << dir;
  EXPECT_TRUE(std::filesystem::exists(dir / "libxgrasp_codecs.so")) << dir;
}

TEST(Plugin, MissingLibraryNamesTheFile) {
  try {
    plugin_symbol("xgrasp_no_such_plugin", "entry");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("libxgrasp_no_such_plugin.so"), std::string::npos)
        << e.what();
  }
}

TEST(Plugin, MissingSymbolNamesIt) {
  try {
    plugin_symbol("xgrasp_codecs", "xgrasp_no_such_symbol");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("xgrasp_no_such_symbol"), std::string::npos) << e.what();
  }
}

TEST(Plugin, CodecsRoundTripThroughThePlugin) {
  cv::Mat image(7, 5, CV_8UC3);
  cv::randu(image, 0, 255);
  std::vector<uchar> bytes;
  ASSERT_TRUE(encode_image_bytes(".png", image, bytes));
  EXPECT_EQ(std::string(reinterpret_cast<const char*>(bytes.data()) + 1, 3), "PNG");
  cv::Mat back = decode_image_bytes(cv::Mat(1, int(bytes.size()), CV_8U, bytes.data()), -1);
  ASSERT_EQ(back.size(), image.size());
  EXPECT_EQ(cv::norm(back, image, cv::NORM_INF), 0);
  EXPECT_NE(loaded_plugins().find("xgrasp_codecs"), std::string::npos) << loaded_plugins();
  // Garbage is no image: an empty Mat, not a crash.
  const std::string junk = "not an image at all";
  EXPECT_TRUE(
      decode_image_bytes(cv::Mat(1, int(junk.size()), CV_8U, (void*)junk.data()), -1).empty());
}

TEST(Plugin, EnvironmentOverridesTheFolder) {
  ::setenv("XGRASP_PLUGIN_DIR", "/nonexistent/plugins", 1);
  EXPECT_EQ(plugin_dir(), "/nonexistent/plugins");
  ::unsetenv("XGRASP_PLUGIN_DIR");
  EXPECT_NE(plugin_dir(), "/nonexistent/plugins");
}

}  // namespace
}  // namespace xg
