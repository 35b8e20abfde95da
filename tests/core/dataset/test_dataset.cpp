#include "core/dataset/dataset.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fstream>

#include "core/common/error.h"
#include "core/gripper/spec_gripper.h"
#include "tests/core/gripper/grippers.h"
#include "tests/core/model/tiny_dataset.h"
#include "tests/test_util.h"

namespace xg {

TEST(Dataset, ParamsOutOfRangeAreRefusedNamingTheFileAndValue) {
  auto dir = test::temp_dir();
  const Atlas atlas = Atlas::compute(SpecGripper(test::parallel_jaw(6, 84)));
  const std::string d = test::tiny_dataset(dir, atlas);
  const DatasetParams good = read_dataset_params(d);
  EXPECT_EQ(good.scenes, 4);
  const std::string meta = d + "/dataset.json";
  nlohmann::json original;
  std::ifstream(meta) >> original;
  // Each edit alone, with the words the message must hold.
  const std::vector<std::pair<std::function<void(nlohmann::json&)>, std::string>> edits = {
      {[](nlohmann::json& j) { j["scenes"] = 2147483647; }, "scenes is 2147483647"},
      {[](nlohmann::json& j) { j["scenes"] = -3; }, "scenes is -3"},
      {[](nlohmann::json& j) { j["mm_per_px"] = 0; }, "mm_per_px is 0"},
      {[](nlohmann::json& j) { j["rows"] = 100000; }, "rows is 100000"},
      {[](nlohmann::json& j) { j["point_stride_px"] = 0; }, "point_stride_px is 0"},
      {[](nlohmann::json& j) { j["multi_fraction"] = 7; }, "multi_fraction is 7"},
      {[](nlohmann::json& j) { j["grippers"][0]["name"] = "../../etc/x"; },
       "not a plain file-name"},
      {[](nlohmann::json& j) { j["grippers"][0]["w_min_mm"] = 90; }, "has widths 90 to 84"},
      {[](nlohmann::json& j) { j["grippers"][0]["fingers"] = 1; }, "finger count is 1"},
      {[](nlohmann::json& j) { j["grippers"][0]["hash"] = "zz"; }, "not a hexadecimal"},
      {[](nlohmann::json& j) { j["grippers"] = nlohmann::json::array(); }, "lists no gripper"},
  };
  for (const auto& [edit, words] : edits) {
    nlohmann::json j = original;
    edit(j);
    test::write_text(meta, j.dump());
    try {
      read_dataset_params(d);
      ADD_FAILURE() << "accepted: " << words;
    } catch (const Error& e) {
      EXPECT_TRUE(test::contains(e.what(), "dataset.json")) << e.what();
      EXPECT_TRUE(test::contains(e.what(), words)) << e.what();
    }
  }
  test::write_text(meta, original.dump());
  EXPECT_EQ(read_dataset_params(d).scenes, 4);
}

}  // namespace xg
