#include "viz/dataset_sheet.h"

#include <gtest/gtest.h>

#include "core/common/error.h"
#include "core/dataset/dataset.h"
#include "core/dataset/label_file.h"
#include "core/gripper/spec_gripper.h"
#include "tests/core/gripper/grippers.h"
#include "tests/core/model/tiny_dataset.h"
#include "tests/test_util.h"

namespace xg {

// A label file that is intact (its checksum matches) but holds a point far off the scene used to
// index the sheet's image with it (SIGSEGV); the sheet now refuses it, naming the file.
TEST(DatasetSheet, LabelPointsOffTheSceneAreRefusedNamingTheFile) {
  auto dir = test::temp_dir();
  const Atlas atlas = Atlas::compute(SpecGripper(test::parallel_jaw(6, 84)));
  const std::string d = test::tiny_dataset(dir, atlas);
  const viz::DatasetSheetOptions o;
  const cv::Mat good = viz::dataset_sheet(d, {&atlas}, o);
  EXPECT_FALSE(good.empty());
  const std::string path =
      d + "/scenes/" + scene_dir_name(0) + "/labels-" + atlas.gripper_name() + ".xgl";
  const LabelFile original = read_labels(path);
  ASSERT_GE(original.points.size(), 2u);
  for (const auto& [u, v] :
       std::vector<std::pair<int, int>>{{32767, 32767}, {-5, 10}, {3, -32768}}) {
    LabelFile l = original;
    l.points[1].u = int16_t(u);
    l.points[1].v = int16_t(v);
    write_labels(path, l);
    try {
      viz::dataset_sheet(d, {&atlas}, o);
      ADD_FAILURE() << "drew a point at (" << u << ", " << v << ")";
    } catch (const Error& e) {
      EXPECT_TRUE(test::contains(e.what(), path + "' point 1 at (" + std::to_string(u) + ", " +
                                               std::to_string(v) + ") lies outside"))
          << e.what();
    }
  }
}

}  // namespace xg
