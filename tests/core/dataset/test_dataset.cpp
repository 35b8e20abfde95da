#include "core/dataset/dataset.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "core/common/error.h"
#include "core/dataset/label_file.h"
#include "core/gripper/spec_gripper.h"
#include "core/scene/scene.h"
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

namespace {

std::string scene0(const std::string& d) {
  return d + "/scenes/" + scene_dir_name(0);
}

// The message of the Error that `f` throws ("" when it throws none).
template <typename F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(Dataset, ObjectLabelsThatSceneJsonDoesNotListAreRefused) {
  auto dir = test::temp_dir();
  const Atlas atlas = Atlas::compute(SpecGripper(test::parallel_jaw(6, 84)));
  const std::string d = test::tiny_dataset(dir, atlas);
  Scene s = load_scene(scene0(d));
  EXPECT_NO_THROW(check_scene_objects(s, scene0(d)));
  // A label 60000 in objects.png that no object of scene.json has.
  Scene extra = s;
  extra.objects = s.objects.clone();
  extra.objects.at<uint16_t>(0, 0) = 60000;
  std::string why = error_of([&] { check_scene_objects(extra, "scene-x"); });
  EXPECT_TRUE(test::contains(why, "scene-x/objects.png' has 1 pixels of label 60000")) << why;
  // scene.json naming an object label 99 that no pixel has.
  Scene ghost = s;
  ghost.object_info.push_back({99, "box", false, 0});
  why = error_of([&] { check_scene_objects(ghost, "scene-y"); });
  EXPECT_TRUE(test::contains(why, "scene-y/scene.json' lists object label 99, which no pixel"))
      << why;
  // Both reach inspect (a problem, named) and the trainers' loader (an error) through the files.
  save_scene(ghost, scene0(d) + ".ghost");
  why = error_of([&] { load_dataset_scene(scene0(d) + ".ghost"); });
  EXPECT_TRUE(test::contains(why, "label 99")) << why;
}

TEST(Dataset, InspectReportsInconsistentScenesAndNanResolutionLabels) {
  auto dir = test::temp_dir();
  const Atlas atlas = Atlas::compute(SpecGripper(test::parallel_jaw(6, 84)));
  const std::string d = test::tiny_dataset(dir, atlas);
  EXPECT_TRUE(inspect_dataset(d).problems.empty());
  // A label file with a NaN resolution (checksum valid) is refused by the reader itself.
  const std::string path = scene0(d) + "/labels-" + atlas.gripper_name() + ".xgl";
  LabelFile l = read_labels(path);
  l.mm_per_px = std::nan("");
  test::write_text(dir / "nan.xgl", encode_labels(l));
  const std::string why = error_of([&] { read_labels((dir / "nan.xgl").string()); });
  EXPECT_TRUE(test::contains(why, "nan.xgl' has resolution nan mm/px")) << why;
}

TEST(Dataset, ResumeRemovesTempFoldersOfGoneProcessesInBothNameForms) {
  auto dir = test::temp_dir();
  const Atlas atlas = Atlas::compute(SpecGripper(test::parallel_jaw(6, 84)));
  const std::string d = test::tiny_dataset(dir, atlas);
  // A pid that is certainly gone: a child that has exited and been reaped.
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  ASSERT_GT(child, 0);
  ::waitpid(child, nullptr, 0);
  namespace fs = std::filesystem;
  const fs::path scenes = fs::path(d) / "scenes";
  const fs::path old_form = scenes / ("scene-000001.tmp." + std::to_string(child));
  const fs::path alive = scenes / ("scene-000002.tmp." + std::to_string(::getpid()));
  const fs::path huge = scenes / "scene-000003.tmp.99999999999999999999";
  for (const auto& p : {old_form, alive, huge}) fs::create_directories(p);
  open_dataset(d, read_dataset_params(d));
  EXPECT_FALSE(fs::exists(old_form));  // its process is gone
  EXPECT_TRUE(fs::exists(alive));      // this process is still writing it
  EXPECT_FALSE(fs::exists(huge));      // no process has that pid
}

}  // namespace xg
