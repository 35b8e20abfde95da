#pragma once
// Grippers built in code for core tests (the shipped spec files are tested in scripting/).
#include <Eigen/Geometry>

#include "core/gripper/atlas.h"
#include "core/gripper/spec.h"
#include "core/gripper/spec_gripper.h"
#include "core/gripper/urdf_gripper.h"
#include "tests/test_util.h"

namespace xg::test {

// Sidecars of the URDF grippers in ../shared/grippers-urdf, built in code. Franka: prismatic
// fingers, 2.5-80 mm between the collision meshes; Robotiq 2F-85: a four-bar linkage.
inline UrdfSidecar franka_sidecar(const std::string& name = "franka-test") {
  UrdfSidecar s;
  s.name = name;
  s.source = "test";
  s.urdf_path = shared_dir() + "/grippers-urdf/franka/model.urdf";
  s.closing_joints["panda_finger_joint1"] = {0.04, 0.0};
  s.approach = {0, 0, 1};
  s.closing_axis = {0, 1, 0};
  s.w_min_mm = 2.5;
  s.w_max_mm = 80;
  s.band_mm = 10;
  return s;
}

inline UrdfSidecar robotiq_2f_85_sidecar() {
  UrdfSidecar s = franka_sidecar("robotiq-2f-test");
  s.urdf_path = shared_dir() + "/grippers-urdf/robotiq_2f_85/model.urdf";
  s.closing_joints.clear();
  s.closing_joints["finger_joint"] = {0.0, 0.8};
  s.w_min_mm = 1.5;
  s.w_max_mm = 85;
  return s;
}

// Parallel jaw: contact faces at +-w/2 on the x axis.
inline GripperSpec parallel_jaw(double w_min = 0, double w_max = 80, double across = 20,
                                double thick = 10) {
  GripperSpec s;
  s.name = "test-2f";
  s.source = "test";
  s.w_min_mm = w_min;
  s.w_max_mm = w_max;
  s.band_mm = 10;
  for (double side : {1.0, -1.0}) {
    FingerSpec f;
    f.root_mm = {side * w_max / 2, 0};
    f.pad_polygon_mm = rectangle_pad(across, thick);
    s.fingers.push_back(f);
  }
  return s;
}

// The 6-84 mm parallel jaw with 20 mm pads, its atlas computed once per test process.
inline const Atlas& jaw_atlas() {
  static const Atlas a = Atlas::compute(SpecGripper(parallel_jaw(6, 84)));
  return a;
}

// Asymmetric three-finger gripper with one rotary finger (tests every law and the angle sense).
inline GripperSpec asymmetric_3f() {
  GripperSpec s;
  s.name = "test-3f";
  s.source = "test";
  s.w_min_mm = 10;
  s.w_max_mm = 90;
  s.band_mm = 10;
  FingerSpec a;
  a.root_mm = {45, 0};
  a.pad_polygon_mm = {{-12, -8}, {0, -5}, {0, 5}, {-12, 8}};
  s.fingers.push_back(a);
  for (double side : {1.0, -1.0}) {
    FingerSpec b;
    b.root_mm = {-45, side * 18};
    b.law = side > 0 ? ClosingLaw::kRotary : ClosingLaw::kLinear;
    b.pivot_mm = {-45, side * 60};
    b.sweep_deg = side * -40;
    b.close_dir = {1, 0};
    b.pad_polygon_mm = rectangle_pad(14, 9);
    s.fingers.push_back(b);
  }
  return s;
}

// The same gripper turned by `deg` counter-clockwise in the gripper frame.
inline GripperSpec rotated(GripperSpec s, double deg) {
  Eigen::Rotation2Dd r(deg * M_PI / 180);
  for (FingerSpec& f : s.fingers) {
    f.root_mm = r * f.root_mm;
    f.pivot_mm = r * f.pivot_mm;
    f.close_dir = r * f.close_dir;
    if (f.has_facing) f.facing_deg += deg;
  }
  return s;
}

}  // namespace xg::test
