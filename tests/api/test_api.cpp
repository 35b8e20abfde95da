// The C++ API (api/xgrasp/xgrasp.h) over the real libraries: what it returns agrees with the
// rule, the poses with the pixels, and bad input is an xgrasp::Error naming the call.
#include "xgrasp/xgrasp.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <thread>

namespace {

double norm3(const std::array<double, 3>& a) {
  return std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
}

TEST(Api, GripperAndItsAtlas) {
  const xgrasp::Gripper g = xgrasp::Gripper::load("robotiq_3f");
  EXPECT_EQ(g.name(), "robotiq_3f");
  EXPECT_EQ(g.fingers(), 3);
  EXPECT_LT(g.min_width_m(), g.max_width_m());
  EXPECT_NEAR(g.width_m(0), g.min_width_m(), 1e-9);
  EXPECT_NEAR(g.width_m(11), g.max_width_m(), 1e-9);
  const int S = g.atlas_size();
  ASSERT_GT(S, 0);
  ASSERT_EQ(S % 2, 1);
  // M(a) ⊆ P(a), and P(i, 0) = M(i, 0) (README "Conventions").
  for (int i : {0, 18, 45}) {
    for (int j : {0, 6, 11}) {
      const xgrasp::Image m = g.atlas_mask(i, j), p = g.atlas_path(i, j);
      ASSERT_EQ(m.rows, S);
      ASSERT_EQ(m.channels, 1);
      int mask_px = 0;
      for (size_t k = 0; k < m.data.size(); ++k) {
        if (m.data[k]) {
          ++mask_px;
          EXPECT_TRUE(p.data[k]) << "mask pixel outside the path at " << i << ", " << j;
        }
        if (j == 0) {
          EXPECT_EQ(bool(m.data[k]), bool(p.data[k]));
        }
      }
      EXPECT_GT(mask_px, 0);
    }
  }
  EXPECT_NEAR(xgrasp::Gripper::angle_rad(18), M_PI / 2, 1e-12);
}

TEST(Api, ErrorsNameTheCallAndTheValue) {
  try {
    xgrasp::Gripper::load("no_such_gripper");
    FAIL();
  } catch (const xgrasp::Error& e) {
    EXPECT_NE(std::string(e.what()).find("Gripper::load"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("no_such_gripper"), std::string::npos) << e.what();
  }
  xgrasp::Image rgb{4, 4, 3, std::vector<uint8_t>(48, 0)};
  xgrasp::FloatImage depth{4, 5, std::vector<float>(20, 0.5f)};
  try {
    xgrasp::Scene::from_rgbd(rgb, depth, {100, 100, 2, 2, 4, 4});
    FAIL();
  } catch (const xgrasp::Error& e) {
    EXPECT_NE(std::string(e.what()).find("Scene::from_rgbd: depth is 4 x 5"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(xgrasp::Predictor::load("magic"), xgrasp::Error);
  const xgrasp::Gripper g = xgrasp::Gripper::load("wsg50");
  EXPECT_THROW(g.atlas_mask(72, 0), xgrasp::Error);
  EXPECT_THROW(xgrasp::Scene().rows(), xgrasp::Error);  // empty handle, not a crash
}

TEST(Api, TruthPredictionPassesTheRuleAndItsPoseIsThePixel) {
  const xgrasp::Gripper g = xgrasp::Gripper::load("wsg50");
  const xgrasp::Scene scene = xgrasp::Scene::synthetic(11);
  ASSERT_TRUE(scene.has_ground_truth());
  ASSERT_TRUE(scene.has_camera());
  const xgrasp::Prediction p = xgrasp::Predictor::load("truth").predict(scene, g, {3});
  ASSERT_TRUE(p.feasible);
  ASSERT_FALSE(p.grasps.empty());
  ASSERT_LE(p.grasps.size(), 3u);
  for (const xgrasp::Grasp& grasp : p.grasps) {
    // The truth predictor's grasps are feasible on the true objects by construction.
    const xgrasp::RuleCheck rule = xgrasp::check_grasp(scene, g, grasp);
    EXPECT_TRUE(rule.feasible);
    EXPECT_GT(rule.target, 0);
    EXPECT_GT(rule.feasible_actions, 0);
    EXPECT_GT(rule.quality, 0);
    // The table-frame position is the pixel's world point (Scene: 1.5 mm, centred).
    const double mpp = scene.metres_per_pixel();
    EXPECT_NEAR(grasp.pose_table.position_m[0], (grasp.u - (scene.cols() - 1) / 2.0) * mpp, 1e-6);
    EXPECT_NEAR(grasp.pose_table.position_m[1], ((scene.rows() - 1) / 2.0 - grasp.v) * mpp, 1e-6);
    EXPECT_NEAR(grasp.pose_table.approach[2], -1, 1e-9);  // straight down
    // The closing direction turns with the angle, counter-clockwise as seen from above.
    EXPECT_NEAR(grasp.pose_table.closing[0], std::cos(grasp.angle_rad), 1e-9);
    EXPECT_NEAR(grasp.pose_table.closing[1], std::sin(grasp.angle_rad), 1e-9);
    ASSERT_TRUE(grasp.pose_camera.has_value());
    EXPECT_NEAR(norm3(grasp.pose_camera->approach), 1, 1e-9);
    const auto& q = grasp.pose_table.orientation_xyzw;
    EXPECT_NEAR(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3], 1, 1e-9);
  }
  // A width the rule refuses: the narrowest width at the best point is usually a collision;
  // whichever it is, check_grasp must agree with the count it reports.
  xgrasp::Grasp other = p.grasps[0];
  int feasible = 0;
  for (int i = 0; i < 72; ++i)
    for (int j = 0; j < 12; ++j) {
      other.angle_index = i;
      other.width_index = j;
      feasible += xgrasp::check_grasp(scene, g, other).feasible;
    }
  EXPECT_EQ(feasible, xgrasp::check_grasp(scene, g, p.grasps[0]).feasible_actions);
}

TEST(Api, DefaultPredictorOnACameraViewAndPictures) {
  const xgrasp::Gripper g = xgrasp::Gripper::load("robotiq_2f_85-urdf");
  const xgrasp::Scene scene = xgrasp::Scene::synthetic(5);
  const xgrasp::Prediction p = xgrasp::Predictor::load().predict(scene, g);
  EXPECT_EQ(p.method, "search");
  ASSERT_EQ(p.heatmap.rows, scene.rows());
  if (!p.feasible) GTEST_SKIP() << "no feasible grasp on this scene";
  // The shipped model has a lift confidence: every grasp reports it.
  for (const xgrasp::Grasp& grasp : p.grasps) {
    EXPECT_GE(grasp.lift_confidence, 0);
    EXPECT_LE(grasp.lift_confidence, 1);
  }
  const xgrasp::Image overlay = xgrasp::draw_grasp(scene, g, p);
  EXPECT_EQ(overlay.channels, 3);
  EXPECT_EQ(overlay.cols, 2 * 2 * scene.cols());  // scene | heatmap, scale 2
  EXPECT_THROW(xgrasp::draw_grasp(scene, g, p, int(p.grasps.size())), xgrasp::Error);
  const auto dir = std::filesystem::temp_directory_path() / "xgrasp-test-api-png";
  std::filesystem::create_directories(dir);
  xgrasp::save_png(overlay, (dir / "o.png").string());
  EXPECT_GT(std::filesystem::file_size(dir / "o.png"), 1000u);
  std::filesystem::remove_all(dir);
}

TEST(Api, SceneRoundTripAndRgbd) {
  const xgrasp::Scene scene = xgrasp::Scene::synthetic(2);
  const auto dir = std::filesystem::temp_directory_path() / "xgrasp-test-api-scene";
  std::filesystem::remove_all(dir);
  scene.save(dir.string());
  const xgrasp::Scene back = xgrasp::Scene::load(dir.string());
  EXPECT_EQ(back.rows(), scene.rows());
  EXPECT_EQ(back.rgb().data, scene.rgb().data);
  EXPECT_EQ(back.height().data, scene.height().data);
  std::filesystem::remove_all(dir);
  // A flat table seen from 0.5 m straight down, with the camera pose given: an empty scene
  // whose heights are about zero.
  const int W = 64, H = 48;
  xgrasp::Image rgb{H, W, 3, std::vector<uint8_t>(size_t(W) * H * 3, 120)};
  xgrasp::FloatImage depth{H, W, std::vector<float>(size_t(W) * H, 0.5f)};
  xgrasp::Transform down = {1, 0, 0, 0, 0, -1, 0, 0, 0, 0, -1, 0.5, 0, 0, 0, 1};
  const xgrasp::Scene flat = xgrasp::Scene::from_rgbd(rgb, depth, {60, 60, 31.5, 23.5, W, H}, down);
  EXPECT_TRUE(flat.has_camera());
  double highest = 0;
  for (float h : flat.height().data) highest = std::max(highest, double(h));
  EXPECT_LT(highest, 0.002);
  xgrasp::Transform bad = down;
  bad[0] = 2;  // not a rotation
  EXPECT_THROW(xgrasp::Scene::from_rgbd(rgb, depth, {60, 60, 31.5, 23.5, W, H}, bad),
               xgrasp::Error);
}

TEST(Api, WorkspaceAndSeveralViews) {
  const int W = 64, H = 48;
  xgrasp::RgbdFrame frame;
  frame.rgb = {H, W, 3, std::vector<uint8_t>(size_t(W) * H * 3, 120)};
  frame.depth = {H, W, std::vector<float>(size_t(W) * H, 0.5f)};
  frame.intrinsics = {60, 60, 31.5, 23.5, W, H};
  frame.table_from_camera = xgrasp::Transform{1, 0, 0, 0, 0, -1, 0, 0, 0, 0, -1, 0.5, 0, 0, 0, 1};
  EXPECT_EQ(xgrasp::Scene::from_rgbd(frame).workspace(), "default");
  // A size asked: exactly that many pixels at 1.5 mm, centred where asked.
  xgrasp::SceneOptions sized;
  sized.workspace = "size";
  sized.size_m = {0.3, 0.15};
  sized.centre_m = {0.01, -0.02};
  const xgrasp::Scene s = xgrasp::Scene::from_rgbd(frame, sized);
  EXPECT_EQ(s.cols(), 200);
  EXPECT_EQ(s.rows(), 100);
  EXPECT_EQ(s.workspace(), "size");
  EXPECT_DOUBLE_EQ(s.workspace_centre_m()[1], -0.02);
  // Fitted to the table in view (0.53 x 0.40 m from 0.5 m up), and two views of it fused.
  xgrasp::SceneOptions fit;
  fit.workspace = "auto";
  const xgrasp::Scene a = xgrasp::Scene::from_rgbd(frame, fit);
  EXPECT_NEAR(a.workspace_size_m()[0], 0.533, 0.02);
  EXPECT_NEAR(a.workspace_size_m()[1], 0.4, 0.02);
  const xgrasp::Scene both = xgrasp::Scene::from_views({frame, frame}, fit);
  EXPECT_EQ(both.views(), 2);
  EXPECT_EQ(both.cols(), a.cols());
  xgrasp::RgbdFrame unposed = frame;
  unposed.table_from_camera.reset();
  try {
    xgrasp::Scene::from_views({frame, unposed});
    FAIL();
  } catch (const xgrasp::Error& e) {
    EXPECT_NE(std::string(e.what()).find("views without world_from_camera cannot be fused"),
              std::string::npos)
        << e.what();
  }
  xgrasp::SceneOptions bad;
  bad.workspace = "everything";
  EXPECT_THROW(xgrasp::Scene::from_rgbd(frame, bad), xgrasp::Error);
}

}  // namespace

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include "xgrasp/pcl.h"

namespace {

// A PCL cloud of a table 0.5 m below a camera looking down, with a 4 cm box on it.
pcl::PointCloud<pcl::PointXYZRGB> box_cloud() {
  const int W = 160, H = 120;
  const double f = 150;
  pcl::PointCloud<pcl::PointXYZRGB> cloud(W, H);
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      const double x = (u - W / 2.0) / f, y = (v - H / 2.0) / f;
      double z = 0.5;
      if (std::abs(x * 0.5) < 0.02 && std::abs(y * 0.5) < 0.02) z = 0.46;  // the box's top
      pcl::PointXYZRGB& p = cloud(u, v);
      p.x = float(x * z);
      p.y = float(y * z);
      p.z = float(z);
      p.r = 200, p.g = 100, p.b = 50;
    }
  return cloud;
}

// The box cloud's scene has the box and a feasible grasp on it, from_pcl keeps colours and the
// organised grid.
TEST(Api, PclCloudToScene) {
  const int W = 160, H = 120;
  const pcl::PointCloud<pcl::PointXYZRGB> cloud = box_cloud();
  const xgrasp::Cloud plain = xgrasp::from_pcl(cloud);
  ASSERT_EQ(plain.width, W);
  ASSERT_EQ(plain.height, H);
  ASSERT_EQ(plain.colors.size(), plain.points.size());
  EXPECT_EQ(plain.colors[0][0], 200);
  const xgrasp::Scene scene = xgrasp::Scene::from_cloud(plain);
  double highest = 0;
  for (float h : scene.height().data) highest = std::max(highest, double(h));
  EXPECT_NEAR(highest, 0.04, 0.004);
  const xgrasp::Gripper g = xgrasp::Gripper::load("wsg50");
  const xgrasp::Prediction p = xgrasp::Predictor::load().predict(scene, g);
  ASSERT_TRUE(p.feasible);
  // The rule, on the objects the cloud was segmented into, accepts the predicted grasp.
  EXPECT_TRUE(xgrasp::check_grasp(scene, g, p.grasps[0]).feasible);
}

// What one predict call gives, with the rule's verdict on its best grasp.
struct Outcome {
  bool feasible = false;
  std::vector<std::array<int, 4>> grasps;  // u, v, angle index, width index
  std::vector<double> scores;
  int feasible_actions = -1;  // check_grasp on the best grasp
  bool operator==(const Outcome&) const = default;
};

Outcome predict_and_check(const xgrasp::Predictor& predictor, const xgrasp::Scene& scene,
                          const xgrasp::Gripper& gripper) {
  const xgrasp::Prediction p = predictor.predict(scene, gripper, {3});
  Outcome o;
  o.feasible = p.feasible;
  for (const xgrasp::Grasp& g : p.grasps) {
    o.grasps.push_back({g.u, g.v, g.angle_index, g.width_index});
    o.scores.push_back(g.score);
  }
  if (p.feasible)
    o.feasible_actions = xgrasp::check_grasp(scene, gripper, p.grasps[0]).feasible_actions;
  return o;
}

std::string describe(const Outcome& o) {
  std::string s = o.feasible ? "feasible" : "none feasible";
  for (size_t k = 0; k < o.grasps.size(); ++k)
    s += " (" + std::to_string(o.grasps[k][0]) + ", " + std::to_string(o.grasps[k][1]) + ", " +
         std::to_string(o.grasps[k][2]) + ", " + std::to_string(o.grasps[k][3]) + ") " +
         std::to_string(o.scores[k]);
  return s + ", rule " + std::to_string(o.feasible_actions);
}

// Threads (xgrasp.h): 8 threads, each loading its own gripper (a different one each) and making
// its own scene, over one shared Predictor; every thread also predicts with one Gripper loaded
// before them (its atlas built by whichever thread comes first) on one shared synthetic scene
// and one shared camera scene (whose check_grasp judges the objects the last prediction found).
// Every result equals the serial call's.
TEST(Api, ThreadsSharingPredictorGripperAndSceneGetTheSerialResults) {
  const std::array<const char*, 8> names = {"wsg50",   "robotiq_3f",        "franka",
                                            "barrett", "kinova_kg3",        "dh3",
                                            "2f-v1",   "robotiq_2f_85-urdf"};
  const xgrasp::Scene camera_scene = xgrasp::Scene::from_cloud(xgrasp::from_pcl(box_cloud()));
  const xgrasp::Scene synthetic_scene = xgrasp::Scene::synthetic(290);
  for (const char* method : {"search", "truth"}) {
    SCOPED_TRACE(method);
    const xgrasp::Predictor predictor = xgrasp::Predictor::load(method);
    const bool camera = std::string(method) == "search";  // truth needs ground truth
    const xgrasp::Scene& shared_scene = camera ? camera_scene : synthetic_scene;
    std::vector<Outcome> own(names.size());
    Outcome shared;
    {
      for (size_t t = 0; t < names.size(); ++t)
        own[t] = predict_and_check(predictor, xgrasp::Scene::synthetic(300 + t),
                                   xgrasp::Gripper::load(names[t]));
      shared = predict_and_check(predictor, shared_scene, xgrasp::Gripper::load("robotiq_3f"));
    }
    ASSERT_TRUE(shared.feasible) << describe(shared);
    const xgrasp::Gripper shared_gripper = xgrasp::Gripper::load("robotiq_3f");
    std::vector<Outcome> own_threads(names.size()), shared_threads(names.size());
    std::vector<std::string> errors(names.size());
    std::vector<std::thread> threads;
    for (size_t t = 0; t < names.size(); ++t)
      threads.emplace_back([&, t] {
        try {
          const xgrasp::Gripper mine = xgrasp::Gripper::load(names[t]);
          own_threads[t] = predict_and_check(predictor, xgrasp::Scene::synthetic(300 + t), mine);
          shared_threads[t] = predict_and_check(predictor, shared_scene, shared_gripper);
        } catch (const std::exception& e) {
          errors[t] = e.what();
        }
      });
    for (std::thread& th : threads) th.join();
    for (size_t t = 0; t < names.size(); ++t) {
      EXPECT_EQ(errors[t], "") << names[t];
      EXPECT_EQ(own_threads[t], own[t])
          << names[t] << ": " << describe(own_threads[t]) << " vs serial " << describe(own[t]);
      EXPECT_EQ(shared_threads[t], shared) << "thread " << t << ": " << describe(shared_threads[t])
                                           << " vs serial " << describe(shared);
    }
  }
}

}  // namespace
