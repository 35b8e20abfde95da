#include "core/model/trainer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "core/common/error.h"
#include "core/dataset/dataset.h"
#include "core/gripper/spec_gripper.h"
#include "core/label/rule.h"
#include "tests/core/gripper/grippers.h"
#include "tests/test_util.h"

namespace xg {

namespace {

// A four-scene dataset labelled for one parallel jaw.
std::string tiny_dataset(const std::filesystem::path& dir, const Atlas& atlas) {
  DatasetParams p;
  p.seed = 2;
  p.scenes = 4;
  p.camera = false;
  p.sampling.stride_px = 4;
  p.grippers = {{atlas.gripper_name(), atlas.gripper_hash(), atlas.finger_count(), 6, 84}};
  const std::string d = (dir / "data").string();
  open_dataset(d, p);
  RuleAtlas rule(atlas);
  for (int k = 0; k < p.scenes; ++k) write_dataset_scene(d, p, k, {&rule}, 1);
  return d;
}

}  // namespace

TEST(Trainer, LossesFallCheckpointsResumeAndTheModelLoads) {
  auto dir = test::temp_dir();
  Atlas atlas = Atlas::compute(SpecGripper(test::parallel_jaw(6, 84)));
  TrainOptions o;
  o.data_dir = tiny_dataset(dir, atlas);
  o.out_dir = (dir / "model").string();
  o.epochs = 2;
  o.val_fraction = 0;
  o.points_per_scene = 6;
  o.threads = 2;
  std::map<std::string, const Atlas*> atlases = {{atlas.gripper_name(), &atlas}};
  auto first = train_model(o, atlases);
  ASSERT_EQ(first.size(), 2u);
  for (const auto& e : first) {
    EXPECT_TRUE(std::isfinite(e.gpp_train) && std::isfinite(e.awp_train));
    EXPECT_GT(e.gpp_train, 0);
  }
  EXPECT_TRUE(std::filesystem::exists(o.out_dir + ".checkpoint/model.json"));
  // Resume to 6 epochs: the first two are kept, and training goes on from the checkpoint.
  o.epochs = 6;
  o.resume = true;
  auto all = train_model(o, atlases);
  ASSERT_EQ(all.size(), 6u);
  EXPECT_DOUBLE_EQ(all[0].gpp_train, first[0].gpp_train);
  EXPECT_DOUBLE_EQ(all[1].awp_train, first[1].awp_train);
  // On four scenes the model fits: the GPP loss of the last epoch is below the first one's.
  EXPECT_LT(all[5].gpp_train, all[0].gpp_train);
  GraspModel m = GraspModel::load(o.out_dir);
  EXPECT_EQ(m.meta().prototype.size(), size_t(kEmbeddingDim));
  EXPECT_EQ(m.meta().training_grippers, std::vector<std::string>{atlas.gripper_name()});
  EXPECT_TRUE(std::filesystem::exists(o.out_dir + "/losses.csv"));
}

TEST(Trainer, BadOptionsAndMissingAtlasesAreErrors) {
  auto dir = test::temp_dir();
  Atlas atlas = Atlas::compute(SpecGripper(test::parallel_jaw(6, 84)));
  TrainOptions o;
  o.data_dir = tiny_dataset(dir, atlas);
  o.out_dir = (dir / "model").string();
  EXPECT_THROW(train_model(o, {}), Error);  // no atlas for the dataset's gripper
  o.epochs = 0;
  EXPECT_THROW(train_model(o, {{atlas.gripper_name(), &atlas}}), Error);
  o.epochs = 1;
  o.data_dir = (dir / "nowhere").string();
  EXPECT_THROW(train_model(o, {{atlas.gripper_name(), &atlas}}), Error);
}

}  // namespace xg
