#include "core/gripper/check.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "core/common/error.h"
#include "core/gripper/spec_gripper.h"
#include "core/gripper/urdf_gripper.h"
#include "tests/core/gripper/grippers.h"
#include "tests/test_util.h"

namespace xg {

namespace {

namespace fs = std::filesystem;

UrdfSidecar franka() {
  return test::franka_sidecar("franka-check");
}

UrdfSidecar robotiq_2f_85() {
  return test::robotiq_2f_85_sidecar();
}

bool has_finding(const GripperCheck& c, CheckSeverity severity, const std::string& field,
                 const std::string& words) {
  for (const auto& f : c.findings)
    if (f.severity == severity && f.field == field && f.message.find(words) != std::string::npos)
      return true;
  return false;
}

std::string dump(const GripperCheck& c) {
  return format_check(c);
}

// A copy of the franka URDF with the follower (mimic) joint's multiplier set to `multiplier`,
// its mesh paths made absolute so the copy loads from anywhere.
std::string franka_urdf_with_mimic(double multiplier) {
  const fs::path dir = test::shared_dir() + "/grippers-urdf/franka";
  std::ifstream in(dir / "model.urdf");
  std::stringstream ss;
  ss << in.rdbuf();
  std::string xml = ss.str();
  xml = std::regex_replace(xml, std::regex("filename=\"(?!/)([^\"]+)\""),
                           "filename=\"" + fs::absolute(dir).lexically_normal().string() + "/$1\"");
  std::regex mimic("<mimic joint=\"([^\"]+)\"\\s*/>");
  EXPECT_TRUE(std::regex_search(xml, mimic));
  xml = std::regex_replace(
      xml, mimic, "<mimic joint=\"$1\" multiplier=\"" + std::to_string(multiplier) + "\"/>");
  fs::path out = test::temp_dir() / "franka-flipped.urdf";
  std::ofstream(out) << xml;
  return out.string();
}

}  // namespace

TEST(GripperCheck, ParallelJawMeasuresItsOwnWidths) {
  SpecGripper g(test::parallel_jaw(0, 80, 20, 10));
  GripperCheck c = check_gripper(g);
  EXPECT_EQ(c.gap_mode, "opposed");
  EXPECT_EQ(c.finger_count, 2);
  EXPECT_EQ(c.separate_pieces, 2);
  for (int j = 0; j < kNumWidths; ++j)
    EXPECT_NEAR(c.gap_mm[size_t(j)], g.width_m(j) * 1000, 0.75) << "j = " << j;
  EXPECT_NEAR(c.stroke_mm, 80, 1.0);
  EXPECT_LT(c.centre_offset_mm.norm(), 0.75);
  EXPECT_GT(c.mirror_iou_x, 0.95);
  EXPECT_GT(c.mirror_iou_y, 0.95);
  ASSERT_EQ(c.fingers.size(), 2u);
  // 20 mm across (y), 10 mm thick (x).
  EXPECT_NEAR(c.fingers[0].extent_open_mm.x(), 10, 0.75);
  EXPECT_NEAR(c.fingers[0].extent_open_mm.y(), 20, 0.75);
  EXPECT_NEAR(c.fingers[0].area_open_mm2, 200, 12);
  EXPECT_EQ(c.errors(), 0) << dump(c);
  EXPECT_EQ(c.warnings(), 0) << dump(c);
}

TEST(GripperCheck, ThreeFingersOnACircleAreRadial) {
  GripperSpec s;
  s.name = "ring";
  s.source = "test";
  s.w_min_mm = 20;
  s.w_max_mm = 100;
  s.band_mm = 10;
  for (int k = 0; k < 3; ++k) {
    FingerSpec f;
    double a = 2 * 3.14159265358979 * k / 3;
    f.root_mm = {50 * std::cos(a), 50 * std::sin(a)};
    f.pad_polygon_mm = rectangle_pad(12, 8);
    s.fingers.push_back(f);
  }
  SpecGripper g(s);
  GripperCheck c = check_gripper(g);
  EXPECT_EQ(c.gap_mode, "radial");
  for (int j = 0; j < kNumWidths; ++j)
    EXPECT_NEAR(c.gap_mm[size_t(j)], g.width_m(j) * 1000, 1.5) << "j = " << j;
  EXPECT_EQ(c.errors() + c.warnings(), 0) << dump(c);
}

TEST(GripperCheck, DeclaredWidthsThatDisagreeWarnAndStrictRefuses) {
  // Pads 80 mm apart at open, but the file says 0-120.
  GripperSpec s = test::parallel_jaw(0, 80);
  s.w_max_mm = 120;
  for (auto& f : s.fingers) f.travel_mm = 40;
  SpecGripper g(s);
  GripperCheck c = check_gripper(g);
  EXPECT_TRUE(has_finding(c, CheckSeverity::kWarning, "w_max_mm", "measured")) << dump(c);
  EXPECT_EQ(c.errors(), 0);
  EXPECT_EQ(enforce_check(c, "here: ", false).size(), 1u);
  EXPECT_THROW(enforce_check(c, "here: ", true), Error);
  try {
    enforce_check(c, "gripper spec 'x.lua': ", true);
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("gripper spec 'x.lua': w_max_mm"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("--strict"), std::string::npos);
  }
}

TEST(GripperCheck, OffCentreFingersWarn) {
  GripperSpec s = test::parallel_jaw(0, 80);
  for (auto& f : s.fingers) {
    f.close_dir = {f.root_mm.x() > 0 ? -1.0 : 1.0, 0.0};
    f.root_mm.y() += 9;
  }
  SpecGripper g(s);
  GripperCheck c = check_gripper(g);
  EXPECT_NEAR(c.centre_offset_mm.y(), 9, 0.75);
  EXPECT_TRUE(has_finding(c, CheckSeverity::kWarning, "fingers", "off the grasp centre"))
      << dump(c);
}

TEST(GripperCheck, AFingerThatOpensWhileClosingIsAnError) {
  GripperSpec s = test::parallel_jaw(0, 80);
  s.fingers[1].close_dir = {-1, 0};  // the -x jaw travels further out
  SpecGripper g(s);
  GripperCheck c = check_gripper(g);
  EXPECT_TRUE(has_finding(c, CheckSeverity::kError, "fingers[2]", "moves outward")) << dump(c);
  EXPECT_THROW(enforce_check(c, "", false), Error);
}

TEST(GripperCheck, AGripperReachingFarOutIsRefusedBeforeItIsMeasured) {
  // A finger 350 mm out (a unit mistake, or a fuzzed URDF): measuring it took minutes.
  SpecGripper g(test::parallel_jaw(0, 700));
  try {
    check_gripper(g);
    FAIL() << "a 700 mm gripper was measured";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("more than 300 mm (check the units)"), std::string::npos)
        << e.what();
  }
}

TEST(GripperCheck, DeclaredFingerCountMustMatch) {
  SpecGripper g(test::parallel_jaw());
  GripperCheckOptions o;
  o.declared_fingers = 3;
  GripperCheck c = check_gripper(g, o);
  EXPECT_TRUE(has_finding(c, CheckSeverity::kError, "fingers", "declares 3 fingers, measured 2"))
      << dump(c);
}

TEST(GripperCheck, CorrectUrdfSidecarsPass) {
  for (const UrdfSidecar& sc : {franka(), robotiq_2f_85()}) {
    auto g = UrdfGripper::load(sc);
    GripperCheck c = check_gripper(*g);
    EXPECT_EQ(c.errors() + c.warnings(), 0) << dump(c);
    // Width-true: the measured gap matches W(j) within one atlas pixel at every width.
    EXPECT_LE(c.max_width_error_mm(), 1.5) << dump(c);
  }
}

TEST(GripperCheck, LinkageWidthsAreSolvedNotInterpolated) {
  UrdfSidecar linear = robotiq_2f_85();
  linear.measured_widths = false;
  auto g_lin = UrdfGripper::load(linear);
  auto g_true = UrdfGripper::load(robotiq_2f_85());
  GripperCheck c_lin = check_gripper(*g_lin), c_true = check_gripper(*g_true);
  // The four-bar linkage is not linear in its joint: interpolating the joint is off by more
  // than two pixels somewhere, solving it is within one.
  EXPECT_GT(c_lin.max_width_error_mm(), 3.0) << dump(c_lin);
  EXPECT_LE(c_true.max_width_error_mm(), 1.5) << dump(c_true);
  EXPECT_NE(g_lin->content_hash(), g_true->content_hash());
  // drive() is monotone from 0 to 1.
  double prev = -1;
  for (int k = 0; k <= 20; ++k) {
    double d = g_true->drive(k / 20.0);
    EXPECT_GE(d, prev);
    prev = d;
  }
  EXPECT_NEAR(g_true->drive(1.0), 1.0, 0.05);
}

TEST(GripperCheck, SwappedOpenAndClosedIsRefused) {
  UrdfSidecar sc = franka();
  sc.closing_joints["panda_finger_joint1"] = {0.0, 0.04};
  auto g = UrdfGripper::load(sc);
  GripperCheck c = check_gripper(*g);
  EXPECT_GT(c.errors(), 0) << dump(c);
  EXPECT_TRUE(has_finding(c, CheckSeverity::kError, "joints", "open and closed swapped"))
      << dump(c);
}

TEST(GripperCheck, WrongApproachSignIsRefused) {
  // Seen from the wrong end the band is the fingers' roots at the knuckles, which barely move.
  UrdfSidecar sc = robotiq_2f_85();
  sc.approach = {0, 0, -1};
  auto g = UrdfGripper::load(sc);
  GripperCheck c = check_gripper(*g);
  EXPECT_TRUE(has_finding(c, CheckSeverity::kError, "joints", "does not")) << dump(c);
}

TEST(GripperCheck, FlippedFollowerJointIsRefused) {
  UrdfSidecar sc = franka();
  sc.urdf_path = franka_urdf_with_mimic(-1.0);
  auto g = UrdfGripper::load(sc);
  GripperCheck c = check_gripper(*g);
  EXPECT_GT(c.errors(), 0) << dump(c);
}

TEST(GripperCheck, MimicJointAsClosingJointIsRefused) {
  UrdfSidecar sc = franka();
  sc.closing_joints.clear();
  sc.closing_joints["panda_finger_joint2"] = {0.04, 0.0};
  try {
    UrdfGripper::load(sc);
    FAIL() << "a mimic closing joint was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("joints.panda_finger_joint2 is a mimic joint"),
              std::string::npos)
        << e.what();
  }
}

TEST(GripperCheck, OffCentrePalmWarnsOnUrdf) {
  UrdfSidecar sc = franka();
  sc.centre_mm = {0, 9, 0};  // the closing axis is y: the fingers close 9 mm off the centre
  auto g = UrdfGripper::load(sc);
  GripperCheck c = check_gripper(*g);
  EXPECT_NEAR(c.centre_offset_mm.norm(), 9, 1.0) << dump(c);
  EXPECT_TRUE(has_finding(c, CheckSeverity::kWarning, "centre_mm", "off the grasp centre"))
      << dump(c);
}

TEST(GripperCheck, UrdfDeclaredWidthsOutsideTheGeometryWarn) {
  UrdfSidecar sc = franka();
  sc.w_max_mm = 120;
  auto g = UrdfGripper::load(sc);
  GripperCheck c = check_gripper(*g);
  EXPECT_TRUE(has_finding(c, CheckSeverity::kWarning, "w_max_mm", "2.5-82.5 mm")) << dump(c);
}

TEST(GripperCheck, ReportNamesEveryPart) {
  SpecGripper g(test::parallel_jaw());
  std::string text = format_check(check_gripper(g));
  for (const char* part : {"gripper", "fingers", "gap", "stroke", "centre", "symmetry", "finger 1",
                           "finger 2", "result"})
    EXPECT_NE(text.find(part), std::string::npos) << part;
}

}  // namespace xg
