// SceneNetCv (core/infer/scene_net_cv.h) against the LibTorch SceneNet it stands in for.
#include "core/infer/scene_net_cv.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "core/common/error.h"
#include "core/model/predictor.h"
#include "core/model/scene_net.h"
#include "core/scene/synthetic.h"
#include "core/search/scene_net_io.h"
#include "tests/core/gripper/grippers.h"
#include "tests/test_util.h"

namespace xg {

namespace {

std::string shipped_model() {
  return test::source_root() + "/assets/models/scene";
}

double max_difference(const SceneMaps& a, const SceneMaps& b) {
  double d = 0;
  d = std::max(d, cv::norm(a.occupancy, b.occupancy, cv::NORM_INF));
  d = std::max(d, cv::norm(a.separation, b.separation, cv::NORM_INF));
  d = std::max(d, cv::norm(a.prior, b.prior, cv::NORM_INF));
  return d;
}

std::string read_bytes(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

void write_bytes(const std::filesystem::path& p, const std::string& bytes) {
  std::ofstream(p, std::ios::binary) << bytes;
}

}  // namespace

TEST(SceneNetCv, MapsEqualLibTorchsOnRendersNoisyHeightsAndAnySize) {
  // The shipped network (trained: its batch norms fold into real scales and shifts) on a canonical
  // render, the same with noisy heights and a hole, and a 400 x 267 px workspace that runs padded.
  const SceneNet torch_net = SceneNet::load(shipped_model());
  const auto cv_net = SceneNetCv::load(shipped_model());
  EXPECT_DOUBLE_EQ(cv_net->m_per_px(), torch_net.meta().m_per_px);
  SyntheticSceneOptions o;
  o.seed = 21;
  o.render_camera = false;
  const Scene render = generate_scene(o).scene;
  Scene noisy = render;
  noisy.height = render.height.clone();
  noisy.valid = render.valid.clone();
  cv::Mat noise(noisy.height.size(), CV_32F);
  cv::randn(noise, 0, 0.002);
  noisy.height += noise;
  noisy.valid(cv::Rect(60, 70, 40, 30)).setTo(0);
  SyntheticSceneOptions wide = o;
  wide.view.cols = 400;
  wide.view.rows = 267;
  const Scene workspace = generate_scene(wide).scene;
  for (const Scene* s : {&render, static_cast<const Scene*>(&noisy), &workspace}) {
    const SceneMaps a = torch_net.maps(*s), b = cv_net->maps(*s);
    ASSERT_EQ(b.occupancy.size(), s->rgb.size());
    EXPECT_LT(max_difference(a, b), 1e-4) << s->cols() << " x " << s->rows();
    // The instances the search runs on are the same.
    EXPECT_EQ(cv::countNonZero(instances_from_maps(a.occupancy, a.separation) !=
                               instances_from_maps(b.occupancy, b.separation)),
              0);
  }
  // Another resolution is refused with both values.
  Scene other = render;
  other.m_per_px = 0.002;
  try {
    cv_net->maps(other);
    FAIL();
  } catch (const Error& e) {
    EXPECT_TRUE(test::contains(e.what(), "2 mm/px does not match the model's 1.5 mm/px"));
  }
}

TEST(SceneNetCv, TheSearchOnItGivesLibTorchsGrasps) {
  const auto on_torch = make_search_predictor(SceneNet::load(shipped_model()));
  const auto on_cv = make_search_predictor_cv(shipped_model());
  EXPECT_EQ(on_cv->method(), "search");
  SyntheticSceneOptions o;
  o.seed = 8;
  o.render_camera = false;
  const Scene s = generate_scene(o).scene;
  PredictorOptions po;
  const PredictorResult a = on_torch->predict(s, test::jaw_atlas(), po);
  const PredictorResult b = on_cv->predict(s, test::jaw_atlas(), po);
  ASSERT_EQ(a.feasible, b.feasible);
  ASSERT_EQ(a.grasps.size(), b.grasps.size());
  for (size_t k = 0; k < a.grasps.size(); ++k) {
    EXPECT_EQ(a.grasps[k].u, b.grasps[k].u);
    EXPECT_EQ(a.grasps[k].v, b.grasps[k].v);
    EXPECT_EQ(a.grasps[k].angle_index, b.grasps[k].angle_index);
    EXPECT_EQ(a.grasps[k].width_index, b.grasps[k].width_index);
  }
}

TEST(SceneNetCv, SavedNetworksCarryTheirFoldedWeightsAndBadFilesAreNamed) {
  const auto dir = test::temp_dir();
  SceneNetMeta meta;
  meta.seed = 3;
  const SceneNet net = SceneNet::create(meta);
  const std::string folder = (dir / "net").string();
  net.save(folder);
  EXPECT_TRUE(SceneNetCv::available(folder));
  SyntheticSceneOptions o;
  o.seed = 4;
  o.render_camera = false;
  const Scene s = generate_scene(o).scene;
  EXPECT_LT(max_difference(net.maps(s), SceneNetCv::load(folder)->maps(s)), 1e-4);

  const auto file = dir / "net" / kSceneNetInferenceFile;
  const std::string good = read_bytes(file);
  auto message = [&] {
    try {
      SceneNetCv::load(folder);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  // Truncated, corrupt: the file is named.
  write_bytes(file, good.substr(0, good.size() / 2));
  EXPECT_TRUE(test::contains(message(), "inference.bin' is truncated or corrupt")) << message();
  std::string flipped = good;
  flipped[flipped.size() / 2] ^= 0x40;
  write_bytes(file, flipped);
  EXPECT_TRUE(test::contains(message(), "inference.bin' is truncated or corrupt")) << message();
  // A file that matches its checksum but not the network (another layer's shape).
  std::vector<FoldedTensor> t = decode_folded(good, "good");
  t[0].shape = {16, 4, 3, 3};
  t[0].values.resize(16 * 4 * 9);
  EXPECT_THROW(decode_folded(encode_folded(t), "bad.bin"), Error);
  try {
    decode_folded(encode_folded(t), "bad.bin");
  } catch (const Error& e) {
    EXPECT_TRUE(test::contains(
        e.what(), "'bad.bin': tensor 0 is 'e0.weight', expected 'e0.weight' (16 x 5 x 3 x 3)"))
        << e.what();
  }
  EXPECT_THROW(decode_folded("XGSNFOLD", "short.bin"), Error);
  EXPECT_THROW(decode_folded(std::string(64, 'x'), "magic.bin"), Error);
  // A folder saved without them: not available, and load says how to add them, which
  // SceneNet::write_inference then does.
  write_bytes(file, good);
  test::write_text(dir / "net" / "model.json", [&] {
    std::string j = read_bytes(dir / "net" / "model.json");
    const size_t at = j.find("\"inference\"");
    const size_t end = j.find('}', at);
    return j.substr(0, at) + j.substr(end + 3);  // the entry and its ",\n"
  }());
  EXPECT_FALSE(SceneNetCv::available(folder));
  EXPECT_TRUE(test::contains(message(), "records no folded weights")) << message();
  SceneNet::write_inference(folder);
  EXPECT_TRUE(SceneNetCv::available(folder));
  EXPECT_EQ(read_bytes(file), good);
  EXPECT_EQ(message(), "no error");
}

}  // namespace xg
