#include "core/model/trainer.h"

#include <gtest/gtest.h>

#include "core/dataset/label_file.h"

#include <cmath>
#include <filesystem>

#include "core/common/error.h"
#include "core/dataset/dataset.h"
#include "core/gripper/spec_gripper.h"
#include "core/label/rule.h"
#include "tests/core/gripper/grippers.h"
#include "tests/core/model/tiny_dataset.h"
#include "tests/test_util.h"

namespace xg {

namespace {

// Training on the tiny dataset in DIR/data into DIR/OUT: no validation split, two threads.
TrainOptions tiny_options(const std::filesystem::path& dir, const Atlas& atlas,
                          const std::string& out, int epochs, int points) {
  TrainOptions o;
  o.data_dir = test::tiny_dataset(dir, atlas);
  o.out_dir = (dir / out).string();
  o.epochs = epochs;
  o.val_fraction = 0;
  o.points_per_scene = points;
  o.threads = 2;
  return o;
}

}  // namespace

TEST(Trainer, LossesFallCheckpointsResumeAndTheModelLoads) {
  auto dir = test::temp_dir();
  Atlas atlas = Atlas::compute(SpecGripper(test::parallel_jaw(6, 84)));
  TrainOptions o = tiny_options(dir, atlas, "model", 2, 6);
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
  EXPECT_EQ(all[1].awp_val_hit, -1);  // no validation split, and so read back
  // On four scenes the model fits: the GPP loss of the last epoch is below the first one's.
  EXPECT_LT(all[5].gpp_train, all[0].gpp_train);
  GraspModel m = GraspModel::load(o.out_dir);
  EXPECT_EQ(m.meta().prototype.size(), size_t(kEmbeddingDim));
  EXPECT_EQ(m.meta().training_grippers, std::vector<std::string>{atlas.gripper_name()});
  EXPECT_TRUE(m.meta().awp_overlap);  // the default AWP, recorded in the model
  EXPECT_TRUE(std::filesystem::exists(o.out_dir + "/losses.csv"));
  // Resuming that checkpoint as the additive AWP is refused, naming both.
  o.awp_overlap = false;
  o.epochs = 7;
  try {
    train_model(o, atlases);
    ADD_FAILURE() << "resumed an overlap checkpoint as an additive AWP";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("has AWP fusion overlap"), std::string::npos) << what;
    EXPECT_NE(what.find("asks for add"), std::string::npos) << what;
  }
  // Without the overlap term the model has fewer AWP weights and says so in its metadata.
  o.resume = false;
  o.epochs = 1;
  o.out_dir = (dir / "additive").string();
  train_model(o, atlases);
  GraspModel additive = GraspModel::load(o.out_dir);
  EXPECT_FALSE(additive.meta().awp_overlap);
  EXPECT_LT(additive.parameter_counts().second, m.parameter_counts().second);
}

TEST(Trainer, TheAlignedAwpTrainsWithTheListwiseLossAndResumesOnlyAsItself) {
  auto dir = test::temp_dir();
  Atlas atlas = Atlas::compute(SpecGripper(test::parallel_jaw(6, 84)));
  TrainOptions o = tiny_options(dir, atlas, "aligned", 3, 4);
  o.awp_aligned = true;
  std::map<std::string, const Atlas*> atlases = {{atlas.gripper_name(), &atlas}};
  // The loss belongs to the kind: listwise for the aligned AWP and only for it, triplet-all
  // only for the AWP on crops.
  o.awp_loss = "triplet-all";
  try {
    train_model(o, atlases);
    ADD_FAILURE() << "trained the aligned AWP with triplet-all";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("listwise"), std::string::npos) << e.what();
  }
  o.awp_loss = "listwise";
  auto history = train_model(o, atlases);
  ASSERT_EQ(history.size(), 3u);
  for (const auto& e : history) EXPECT_TRUE(std::isfinite(e.awp_train) && e.awp_train > 0);
  // Four scenes are fitted: the AWP's loss (listwise plus the scene maps') falls.
  EXPECT_LT(history[2].awp_train, history[0].awp_train);
  GraspModel m = GraspModel::load(o.out_dir);
  EXPECT_TRUE(m.meta().awp_aligned);
  EXPECT_FALSE(m.meta().awp_overlap);
  EXPECT_EQ(m.meta().prototype.size(), size_t(kEmbeddingDim));
  EXPECT_NE(m.meta().notes.find("AWP fusion aligned"), std::string::npos) << m.meta().notes;
  // Its checkpoint does not resume as another kind.
  TrainOptions other = o;
  other.awp_aligned = false;
  other.awp_loss = "triplet";
  other.resume = true;
  other.epochs = 4;
  try {
    train_model(other, atlases);
    ADD_FAILURE() << "resumed an aligned checkpoint as the overlap AWP";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("has AWP fusion aligned"), std::string::npos) << e.what();
  }
  o.awp_aligned = false;  // listwise without the aligned AWP
  EXPECT_THROW(train_model(o, atlases), Error);
  // The ablation's other losses train it too, from the same 864 embeddings per point.
  o.awp_aligned = true;
  o.epochs = 1;
  for (const char* loss : {"triplet", "contrastive", "regression"}) {
    o.awp_loss = loss;
    o.out_dir = (dir / loss).string();
    auto one = train_model(o, atlases);
    ASSERT_EQ(one.size(), 1u) << loss;
    EXPECT_TRUE(std::isfinite(one[0].awp_train)) << loss;
    EXPECT_EQ(GraspModel::load(o.out_dir).meta().prototype.size(), size_t(kEmbeddingDim)) << loss;
  }
}

TEST(Trainer, BadOptionsAndMissingAtlasesAreErrors) {
  auto dir = test::temp_dir();
  Atlas atlas = Atlas::compute(SpecGripper(test::parallel_jaw(6, 84)));
  TrainOptions o;
  o.data_dir = test::tiny_dataset(dir, atlas);
  o.out_dir = (dir / "model").string();
  EXPECT_THROW(train_model(o, {}), Error);  // no atlas for the dataset's gripper
  o.epochs = 0;
  EXPECT_THROW(train_model(o, {{atlas.gripper_name(), &atlas}}), Error);
  o.epochs = 1;
  o.data_dir = (dir / "nowhere").string();
  EXPECT_THROW(train_model(o, {{atlas.gripper_name(), &atlas}}), Error);
  // A label file with a valid checksum whose point lies off the scene: refused, naming it.
  o.data_dir = test::tiny_dataset(dir / "off", atlas);
  const std::string victim =
      o.data_dir + "/scenes/scene-000001/labels-" + atlas.gripper_name() + ".xgl";
  LabelFile l = read_labels(victim);
  l.points[0].u = 5000;
  write_labels(victim, l);
  try {
    train_model(o, {{atlas.gripper_name(), &atlas}});
    FAIL();
  } catch (const Error& e) {
    EXPECT_TRUE(test::contains(e.what(), "scene-000001/labels-")) << e.what();
    EXPECT_TRUE(test::contains(e.what(), "lies outside")) << e.what();
  }
}

TEST(Trainer, ValidationJudgesTheAwpAndCameraViewsAreTrainedOn) {
  auto dir = test::temp_dir();
  Atlas atlas = Atlas::compute(SpecGripper(test::parallel_jaw(6, 84)));
  std::map<std::string, const Atlas*> atlases = {{atlas.gripper_name(), &atlas}};
  TrainOptions o;
  o.data_dir = test::tiny_dataset(dir, atlas, true);
  o.epochs = 1;
  o.val_fraction = 0.5;
  o.points_per_scene = 3;
  o.threads = 1;
  o.out_dir = (dir / "canonical").string();
  auto canonical = train_model(o, atlases);
  ASSERT_EQ(canonical.size(), 1u);
  // The share of validation points whose action nearest the prototype passes the rule.
  EXPECT_GE(canonical[0].awp_val_hit, 0);
  EXPECT_LE(canonical[0].awp_val_hit, 1);
  o.out_dir = (dir / "camera").string();
  o.camera_views = 1;
  auto camera = train_model(o, atlases);
  ASSERT_EQ(camera.size(), 1u);
  EXPECT_TRUE(std::isfinite(camera[0].gpp_train) && std::isfinite(camera[0].awp_train));
  // Every training step saw the noisy reprojected view instead of the render; validation did
  // not change (the canonical scenes), but the weights it judged did.
  EXPECT_NE(camera[0].gpp_train, canonical[0].gpp_train);
  EXPECT_NE(GraspModel::load(o.out_dir).meta().notes.find("camera views 1"), std::string::npos);
  // Out of range, and a dataset made without camera views: errors that say so.
  o.camera_views = 1.5;
  EXPECT_THROW(train_model(o, atlases), Error);
  auto no_camera = test::temp_dir();
  o.data_dir = test::tiny_dataset(no_camera, atlas);
  o.camera_views = 0.5;
  try {
    train_model(o, atlases);
    ADD_FAILURE() << "camera views trained from a dataset without them";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("--no-camera"), std::string::npos) << e.what();
  }
}

TEST(Trainer, BaseAnnotationKeepsOneGraspAndItsWiderOpenings) {
  LabelFile l;
  l.finger_count = 2;
  ActionSet f;
  // Width 3 feasible at angles 10..20 (the longest run, middle 15) and 30..32; at angles 10..20
  // every wider opening too; angle 51 (15 + 180°) feasible at widths 5 and 6 only.
  for (int i = 10; i <= 20; ++i)
    for (int j = 3; j < kNumWidths; ++j) f.set(i, j);
  for (int i = 30; i <= 32; ++i) f.set(i, 3);
  f.set(51, 5);
  f.set(51, 6);
  f.set(60, 7);
  l.feasible = {f, ActionSet{}};
  l.points = {GraspPoint{}, GraspPoint{}};
  reduce_to_base_annotation(l);
  const ActionSet& b = l.feasible[0];
  for (int i = 0; i < kNumAngles; ++i)
    for (int j = 0; j < kNumWidths; ++j) {
      const bool expected = (i == 15 && j >= 3) || (i == 51 && (j == 5 || j == 6));
      EXPECT_EQ(b.test(i, j), expected) << "action (" << i << ", " << j << ")";
      if (b.test(i, j)) {
        EXPECT_TRUE(f.test(i, j)) << "base is a subset of the feasible set";
      }
    }
  EXPECT_FALSE(l.feasible[1].any());
  // A 3-finger gripper has no opposite-angle twin; a run that wraps around 0 is one run.
  l.finger_count = 3;
  ActionSet w;
  for (int i : {70, 71, 0, 1, 2}) w.set(i, 0);
  w.set(40, 0);
  l.feasible = {w};
  l.points = {GraspPoint{}};
  reduce_to_base_annotation(l);
  EXPECT_EQ(l.feasible[0].count(), 1);
  EXPECT_TRUE(l.feasible[0].test(0, 0));
}

TEST(Trainer, AblationOptionsTrainAndBadValuesAreErrors) {
  auto dir = test::temp_dir();
  Atlas atlas = Atlas::compute(SpecGripper(test::parallel_jaw(6, 84)));
  std::map<std::string, const Atlas*> atlases = {{atlas.gripper_name(), &atlas}};
  TrainOptions o;
  o.data_dir = test::tiny_dataset(dir, atlas);
  o.epochs = 1;
  o.val_fraction = 0;
  o.points_per_scene = 4;
  o.threads = 1;
  int k = 0;
  for (const char* loss : {"contrastive", "regression", "triplet-all"})
    for (const char* channels : {"mask", "path"}) {
      o.out_dir = (dir / ("m" + std::to_string(k++))).string();
      o.awp_loss = loss;
      o.gripper_channels = channels;
      o.labels = k % 2 ? "base" : "relabelled";
      auto h = train_model(o, atlases);
      ASSERT_EQ(h.size(), 1u);
      EXPECT_TRUE(std::isfinite(h[0].awp_train) && h[0].awp_train >= 0) << loss;
      GraspModel m = GraspModel::load(o.out_dir);
      EXPECT_EQ(m.meta().gripper_channels, channels);
      EXPECT_NE(m.meta().notes.find(loss), std::string::npos);
    }
  o.out_dir = (dir / "bad").string();
  o.awp_loss = "hinge";
  EXPECT_THROW(train_model(o, atlases), Error);
  o.awp_loss = "triplet";
  o.labels = "sparse";
  EXPECT_THROW(train_model(o, atlases), Error);
  o.labels = "base";
  o.gripper_channels = "depth";
  EXPECT_THROW(train_model(o, atlases), Error);
  o.gripper_channels = "both";
  o.grippers = {"no-such-gripper"};
  try {
    train_model(o, atlases);
    ADD_FAILURE() << "an unknown gripper trained";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("no-such-gripper"), std::string::npos) << e.what();
  }
}

}  // namespace xg
