#include "core/io/json_int.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/common/error.h"
#include "core/dataset/dataset.h"
#include "tests/test_util.h"

namespace xg {

using nlohmann::json;

TEST(JsonInt, WholeNumbersInRangePassOthersAreRefused) {
  EXPECT_EQ(json_int<int>(json::parse("2147483647")), 2147483647);
  EXPECT_EQ(json_int<int>(json::parse("-2147483648")), -2147483648);
  EXPECT_EQ(json_int<int>(json::parse("3.0")), 3);
  EXPECT_EQ(json_int<uint64_t>(json::parse("18446744073709551615")), UINT64_MAX);
  EXPECT_EQ(json_int<size_t>(json::parse("0")), 0u);
  // A float out of range was undefined behaviour (a plain cast); an integer out of range wrapped.
  for (const char* bad : {"1e100", "-1e100", "2147483648", "-2147483649", "4294967297"})
    EXPECT_THROW(json_int<int>(json::parse(bad)), json::out_of_range) << bad;
  for (const char* bad : {"-1", "-1e30", "1e30"})
    EXPECT_THROW(json_int<uint64_t>(json::parse(bad)), json::out_of_range) << bad;
  // A fraction is no whole number ("scenes": 2.5 read as 2 scenes).
  EXPECT_THROW(json_int<int>(json::parse("2.5")), json::out_of_range);
  EXPECT_THROW(json_int<int>(json::parse("\"7\"")), json::type_error);
  const json obj = json::parse(R"({"a": 5, "big": 1e300})");
  EXPECT_EQ(json_int_or(obj, "a", -1), 5);
  EXPECT_EQ(json_int_or(obj, "missing", -1), -1);
  EXPECT_THROW(json_int_or(obj, "big", -1), json::out_of_range);
}

namespace {

std::string dataset_json() {
  std::ifstream in(test::source_root() + "/fuzz/seeds/dataset/dataset_only.json");
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace

TEST(JsonInt, DatasetSceneCountThatDoesNotFitIsRefused) {
  // 4294967297 = 2^32 + 1 wrapped to 1 scene and was accepted.
  json j = json::parse(dataset_json());
  const auto dir = test::temp_dir();
  test::write_text(dir / "dataset.json", j.dump());
  EXPECT_NO_THROW(read_dataset_params(dir.string()));
  for (const char* scenes : {"4294967297", "1e100"}) {
    j["scenes"] = json::parse(scenes);
    test::write_text(dir / "dataset.json", j.dump());
    try {
      read_dataset_params(dir.string());
      ADD_FAILURE() << "scenes " << scenes << " was accepted";
    } catch (const Error& e) {
      EXPECT_TRUE(test::contains(e.what(), "dataset.json") && test::contains(e.what(), "fit"))
          << e.what();
    }
  }
}

TEST(JsonInt, ManifestNameTooLongForTheFileSystemIsAProblemNotAThrow) {
  const auto dir = test::temp_dir();
  const auto scene = dir / "scenes" / scene_dir_name(0);
  std::filesystem::create_directories(scene);
  test::write_text(scene / "manifest.json", R"({"files": [{"name": ")" + std::string(300, 'x') +
                                                R"(", "bytes": 1, "fnv1a64": "0"}]})");
  std::string problem;
  EXPECT_NO_THROW(problem = verify_scene(dir.string(), 0));
  EXPECT_TRUE(test::contains(problem, "missing")) << problem;
}

}  // namespace xg
