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

// Back from a pose to the scene: the pixel under its position and the angle of its +x axis,
// read from the quaternion (what a planner gets), in the world frame.
static void pose_to_pixel(const Scene& s, const Eigen::Isometry3d& world_from_frame,
                          const GraspPose& p, double* u, double* v, double* theta) {
  const Eigen::Vector3d position = world_from_frame * p.position;
  const Eigen::Matrix3d r = world_from_frame.linear() * p.orientation().toRotationMatrix();
  const Eigen::Vector2d px = s.world_to_pixel(position.x(), position.y());
  *u = px.x();
  *v = px.y();
  *theta = std::atan2(r(1, 0), r(0, 0));
  EXPECT_TRUE(r.col(2).isApprox(Eigen::Vector3d(0, 0, -1), 1e-9)) << "approach not straight down";
}

TEST(GraspPose, TheQuaternionRoundTripsToThePixelAndAngleForATiltedCamera) {
  Scene s = flat_scene();
  s.height.at<float>(20, 75) = 0.03f;
  // A camera 0.6 m up and 0.3 m to the side, tilted 35° about an oblique axis and rolled.
  Eigen::Isometry3d world_from_camera = Eigen::Isometry3d::Identity();
  world_from_camera.linear() =
      (Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()) *
       Eigen::AngleAxisd(M_PI - 35 * M_PI / 180, Eigen::Vector3d(1, 0.3, 0).normalized()))
          .toRotationMatrix();
  world_from_camera.translation() = Eigen::Vector3d(0.3, -0.1, 0.6);
  for (double theta_deg : {0.0, 35.0, 90.0, 137.5, 180.0, 275.0}) {
    const double theta = theta_deg * M_PI / 180;
    const GraspPose world = grasp_pose_world(s, 75, 20, theta);
    const GraspPose camera = transform_pose(world_from_camera.inverse(), world);
    // A right-handed rotation, x = closing, z = approach, in both frames.
    for (const GraspPose* p : {&world, &camera}) {
      const Eigen::Matrix3d r = p->orientation().toRotationMatrix();
      EXPECT_NEAR(r.determinant(), 1, 1e-9);
      EXPECT_TRUE(r.col(0).isApprox(p->closing, 1e-9));
      EXPECT_TRUE(r.col(2).isApprox(p->approach, 1e-9));
    }
    double u, v, back;
    pose_to_pixel(s, world_from_camera, camera, &u, &v, &back);
    EXPECT_NEAR(u, 75, 1e-9);
    EXPECT_NEAR(v, 20, 1e-9);
    EXPECT_NEAR(std::remainder(back - theta, 2 * M_PI), 0, 1e-9) << theta_deg;
    EXPECT_NEAR((world_from_camera * camera.position).z(), 0.03, 1e-6);
    pose_to_pixel(s, Eigen::Isometry3d::Identity(), world, &u, &v, &back);
    EXPECT_NEAR(std::remainder(back - theta, 2 * M_PI), 0, 1e-9);
  }
}

}  // namespace xg
