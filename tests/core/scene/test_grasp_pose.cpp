#include <gtest/gtest.h>

#include <cmath>

#include "core/scene/scene.h"

namespace xg {

namespace {

Scene flat_scene() {
  Scene s;
  s.rgb = cv::Mat(101, 101, CV_8UC3, cv::Scalar(0, 0, 0));
  s.height = cv::Mat(101, 101, CV_32F, cv::Scalar(0));
  s.valid = cv::Mat(101, 101, CV_8U, cv::Scalar(255));
  s.m_per_px = 0.002;
  return s;
}

}  // namespace

TEST(GraspPose, WorldFrameFollowsThePixelGridAndTheAngleConvention) {
  Scene s = flat_scene();
  s.height.at<float>(30, 70) = 0.05f;
  // Pixel (70, 30): 20 px right of and 20 px above the centre (50, 50) at 2 mm/px.
  GraspPose p = grasp_pose_world(s, 70, 30, M_PI / 2);
  EXPECT_NEAR(p.position.x(), 0.04, 1e-12);
  EXPECT_NEAR(p.position.y(), 0.04, 1e-12);
  EXPECT_NEAR(p.position.z(), 0.05, 1e-7);  // the surface under the centre
  // θ = 90°: the gripper's +x points to image up, which is world +y.
  EXPECT_NEAR(p.closing.x(), 0, 1e-12);
  EXPECT_NEAR(p.closing.y(), 1, 1e-12);
  EXPECT_NEAR(p.approach.z(), -1, 1e-12);
  // Unknown height counts as the table.
  s.valid.at<uint8_t>(30, 70) = 0;
  EXPECT_EQ(grasp_pose_world(s, 70, 30, 0).position.z(), 0);
}

TEST(GraspPose, TransformMovesPositionsAndTurnsDirections) {
  Scene s = flat_scene();
  GraspPose world = grasp_pose_world(s, 50, 50, 0);  // origin, closing along +x
  // A camera 0.5 m above the origin looking down: camera z = world -z, camera x = world x.
  Eigen::Isometry3d world_from_camera = Eigen::Isometry3d::Identity();
  world_from_camera.linear() << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  world_from_camera.translation() = Eigen::Vector3d(0, 0, 0.5);
  GraspPose cam = transform_pose(world_from_camera.inverse(), world);
  EXPECT_TRUE(cam.position.isApprox(Eigen::Vector3d(0, 0, 0.5), 1e-12));
  EXPECT_TRUE(cam.approach.isApprox(Eigen::Vector3d(0, 0, 1), 1e-12));  // into the image
  EXPECT_TRUE(cam.closing.isApprox(Eigen::Vector3d(1, 0, 0), 1e-12));
  EXPECT_NEAR(cam.approach.norm(), 1, 1e-12);
}

}  // namespace xg
