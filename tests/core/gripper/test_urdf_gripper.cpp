#include "core/gripper/urdf_gripper.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/common/error.h"
#include "core/gripper/atlas.h"
#include "tests/core/gripper/grippers.h"
#include "tests/test_util.h"

namespace xg {

namespace {

UrdfSidecar franka_sidecar() {
  UrdfSidecar s = test::franka_sidecar();
  s.w_min_mm = 0;
  s.measured_widths = false;  // joint values interpolated linearly (tested below)
  return s;
}

// Smallest inner gap over all rows that have both pads (pixels between innermost set pixels).
int min_inner_gap(const Bitmap& m) {
  int c = (m.width() - 1) / 2, best = -1;
  for (int y = 0; y < m.height(); ++y) {
    int left = -1, right = -1;
    for (int x = c; x >= 0 && left < 0; --x)
      if (m.get(x, y)) left = x;
    for (int x = c; x < m.width() && right < 0; ++x)
      if (m.get(x, y)) right = x;
    if (left >= 0 && right >= 0 && (best < 0 || right - left - 1 < best)) best = right - left - 1;
  }
  return best;
}

void expect_error(const UrdfSidecar& s, const std::string& needle) {
  try {
    UrdfGripper::load(s);
    ADD_FAILURE() << "no error, expected " << needle;
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

}  // namespace

TEST(UrdfGripper, FrankaFollowsItsMimicJointAndSpans80mm) {
  auto g = UrdfGripper::load(franka_sidecar());
  EXPECT_EQ(g->finger_count(), 2);
  auto q = g->joint_values(1.0);
  EXPECT_DOUBLE_EQ(q.at("panda_finger_joint2"), 0.04);  // mimic of joint1
  EXPECT_EQ(g->finger_link_names().size(), 2u);
  Atlas a = Atlas::compute(*g);
  // Full open: the pads' inner faces 80 mm apart, within a pixel; closed: they touch.
  EXPECT_NEAR(min_inner_gap(a.mask(0, 11)) * a.m_per_px() * 1000, 80.0, a.m_per_px() * 1000);
  EXPECT_LE(min_inner_gap(a.mask(0, 0)), 1);
  for (int i = 0; i < kNumAngles; i += 7)
    for (int j = 0; j < kNumWidths; ++j) ASSERT_TRUE(a.mask(i, j).subset_of(a.path(i, j)));
}

TEST(UrdfGripper, FootprintIsTheFingertipBandOnly) {
  // A thin band shows less of the fingers than a thick one, and always a subset of it.
  UrdfSidecar thin = franka_sidecar(), thick = franka_sidecar();
  thin.band_mm = 2;
  thick.band_mm = 30;
  auto gt = UrdfGripper::load(thin), gk = UrdfGripper::load(thick);
  FootprintGrid grid{301, 0.0005};
  Bitmap bt(grid.size, grid.size), bk(grid.size, grid.size);
  gt->rasterize_footprint(1.0, grid, bt);
  gk->rasterize_footprint(1.0, grid, bk);
  EXPECT_GT(bt.count(), 0);
  EXPECT_LT(bt.count(), bk.count());
  EXPECT_TRUE(test::within_border(bt, bk, 1));
  EXPECT_NE(gt->content_hash(), gk->content_hash());
}

TEST(UrdfGripper, BadSidecarsAndFilesAreClearErrors) {
  auto dir = test::temp_dir();
  UrdfSidecar s = franka_sidecar();
  s.closing_joints = {{"no_such_joint", {0.04, 0}}};
  expect_error(s, "no_such_joint");
  s = franka_sidecar();
  s.closing_joints.clear();
  expect_error(s, "closing joints");
  s = franka_sidecar();
  s.approach = {0, 0, 0};
  expect_error(s, "approach");
  s = franka_sidecar();
  s.closing_axis = {0, 0, 2};
  expect_error(s, "parallel");
  s = franka_sidecar();
  s.urdf_path = (dir / "missing.urdf").string();
  expect_error(s, "cannot read");
  // Not XML at all.
  std::ofstream(dir / "bad.urdf") << "<robot name='x'><link name='a'></robot";
  s.urdf_path = (dir / "bad.urdf").string();
  expect_error(s, "not a valid URDF");
  // A mesh that does not exist.
  std::ofstream(dir / "nomesh.urdf")
      << "<robot name='r'><link name='base'/><link name='f'><collision><geometry>"
         "<mesh filename='meshes/gone.stl'/></geometry></collision></link>"
         "<joint name='j' type='prismatic'><parent link='base'/><child link='f'/>"
         "<axis xyz='1 0 0'/><limit lower='0' upper='0.1' effort='1' velocity='1'/></joint>"
         "</robot>";
  s = franka_sidecar();
  s.urdf_path = (dir / "nomesh.urdf").string();
  s.closing_joints = {{"j", {0.05, 0}}};
  expect_error(s, "gone.stl");
  // A mesh file that is not a mesh.
  std::filesystem::create_directories(dir / "meshes");
  std::ofstream(dir / "meshes/gone.stl") << "solid nothing here\n";
  expect_error(s, "gone.stl");
  // XML nested 100 000 deep and a chain of 20 000 links: refused before the recursive parser
  // and the forward kinematics see them (both overflowed the stack).
  {
    std::ofstream deep(dir / "deep.urdf");
    deep << "<robot name='r'>";
    for (int k = 0; k < 100000; ++k) deep << "<a>";
    for (int k = 0; k < 100000; ++k) deep << "</a>";
    deep << "</robot>";
  }
  s = franka_sidecar();
  s.urdf_path = (dir / "deep.urdf").string();
  expect_error(s, "levels deep");
  {
    std::ofstream chain(dir / "chain.urdf");
    chain << "<robot name='r'><link name='l0'/>";
    for (int k = 1; k <= 20000; ++k)
      chain << "<link name='l" << k << "'/><joint name='j" << k << "' type='fixed'><parent link='l"
            << k - 1 << "'/><child link='l" << k << "'/></joint>";
    chain << "</robot>";
  }
  s.urdf_path = (dir / "chain.urdf").string();
  expect_error(s, "at most 10000");
  // A link that two joints name as their child.
  std::ofstream(dir / "two.urdf")
      << "<robot name='r'><link name='palm'/><link name='b'/><link name='f'/>"
         "<joint name='j1' type='prismatic'><parent link='palm'/><child link='f'/><axis xyz='1 0 "
         "0'/><limit lower='0' upper='0.05' effort='1' velocity='1'/></joint>"
         "<joint name='j2' type='fixed'><parent link='b'/><child link='f'/></joint>"
         "<joint name='j0' type='fixed'><parent link='palm'/><child link='b'/></joint></robot>";
  s.urdf_path = (dir / "two.urdf").string();
  expect_error(s, "has two parents");
}

TEST(UrdfGripper, BoxPrimitiveFingersFromAnInlineUrdf) {
  auto dir = test::temp_dir();
  // Two 10 x 20 x 30 mm box fingers on opposed prismatic joints, inner faces at +-q.
  std::ofstream(dir / "boxes.urdf")
      << "<robot name='boxes'><link name='palm'/>"
         "<link name='l'><collision><origin xyz='-0.005 0 0.015'/><geometry><box size='0.01 0.02 "
         "0.03'/></geometry></collision></link>"
         "<link name='r'><collision><origin xyz='0.005 0 0.015'/><geometry><box size='0.01 0.02 "
         "0.03'/></geometry></collision></link>"
         "<joint name='jl' type='prismatic'><parent link='palm'/><child link='l'/><axis xyz='-1 0 "
         "0'/><limit lower='0' upper='0.05' effort='1' velocity='1'/></joint>"
         "<joint name='jr' type='prismatic'><parent link='palm'/><child link='r'/><axis xyz='1 0 "
         "0'/><limit lower='0' upper='0.05' effort='1' velocity='1'/><mimic joint='jl'/></joint>"
         "</robot>";
  UrdfSidecar s;
  s.name = "boxes";
  s.source = "test";
  s.urdf_path = (dir / "boxes.urdf").string();
  s.closing_joints["jl"] = {0.03, 0.005};
  s.w_min_mm = 10;
  s.w_max_mm = 60;
  auto g = UrdfGripper::load(s);
  EXPECT_EQ(g->finger_count(), 2);
  Atlas a = Atlas::compute(*g);
  for (int j = 0; j < kNumWidths; ++j) {
    double w_mm = 10 + 50.0 * j / 11;
    // One atlas pixel of quantisation, plus the width-true search's own 0.5 mm measuring cell.
    EXPECT_NEAR(min_inner_gap(a.mask(0, j)) * 1.5, w_mm, 2.0) << j;
  }
  // Pads are 10 mm thick and 20 mm across: about 7 x 13 pixels each.
  EXPECT_NEAR(double(a.mask(0, 5).count()), 2 * (10.0 / 1.5) * (20.0 / 1.5), 30);
}

}  // namespace xg
