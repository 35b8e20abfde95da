#include "loader/gripper_loader.h"

#include <gtest/gtest.h>

#include <fstream>

#include "core/common/error.h"
#include "core/gripper/atlas.h"
#include "core/gripper/spec_gripper.h"
#include "tests/test_util.h"

namespace xg::lua {

namespace {

const char* kGood = R"(return {
  name = "ok", source = "test", w_min_mm = 0, w_max_mm = 80, band_mm = 10,
  fingers = {
    { root_mm = { 40, 0 }, pad = { across_mm = 20, thick_mm = 10 } },
    { root_mm = { -40, 0 }, pad_polygon_mm = { {-10, -10}, {0, -10}, {0, 10}, {-10, 10} } },
  },
})";

std::string write(const std::filesystem::path& dir, const std::string& name,
                  const std::string& text) {
  std::string p = (dir / name).string();
  std::ofstream(p) << text;
  return p;
}

std::string replace(std::string s, const std::string& from, const std::string& to) {
  auto at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return s.replace(at, from.size(), to);
}

void expect_spec_error(const std::string& path, const std::string& needle) {
  try {
    read_gripper_spec(path);
    ADD_FAILURE() << "no error for " << path << ", expected: " << needle;
  } catch (const Error& e) {
    std::string msg = e.what();
    EXPECT_NE(msg.find(needle), std::string::npos) << msg;
    EXPECT_NE(msg.find(path), std::string::npos) << "message does not name the file: " << msg;
  }
}

}  // namespace

TEST(GripperLoader, AllShippedSpecsLoadAndGiveAtlases) {
  auto names = shipped_grippers(test::source_root(), false);
  const std::vector<std::string> expected = {
      "2f-v1",      "3f-v1", "3f-v2",  "4f-v1",      "4f-v2",      "barrett", "delto_dg3f",
      "delto_dg4f", "dh3",   "franka", "kinova_kg3", "robotiq_3f", "wsg50"};
  EXPECT_EQ(names, expected);
  for (const auto& name : names) {
    GripperPtr g = load_gripper(name, test::source_root());
    EXPECT_EQ(g->name(), name);
    EXPECT_FALSE(g->source().empty()) << name;
    int fingers = g->finger_count();
    EXPECT_EQ(fingers, name[0] == '2' || name == "wsg50" || name == "franka" ? 2
                       : name[0] == '4' || name == "delto_dg4f"              ? 4
                                                                             : 3)
        << name;
    Atlas a = Atlas::compute(*g);
    for (int i = 0; i < kNumAngles; i += 5)
      for (int j = 0; j < kNumWidths; ++j) {
        ASSERT_GT(a.mask(i, j).count(), 0) << name;
        ASSERT_TRUE(a.mask(i, j).subset_of(a.path(i, j))) << name;
      }
  }
}

TEST(GripperLoader, TwoFingerSpecsOpenToTheirWidth) {
  for (const char* name : {"2f-v1", "wsg50", "franka"}) {
    auto g = std::dynamic_pointer_cast<const SpecGripper>(load_gripper(name, test::source_root()));
    ASSERT_TRUE(g);
    for (int j : {0, 5, 11}) {
      double s = Gripper::opening(j);
      EXPECT_NEAR((g->contact_m(0, s) - g->contact_m(1, s)).norm(), g->width_m(j), 1e-9) << name;
    }
  }
}

TEST(GripperLoader, AllUrdfGrippersLoadWithTheirFingersAndStroke) {
  struct Expect {
    const char* name;
    int fingers;
  };
  for (auto [name, fingers] :
       {Expect{"franka-urdf", 2}, Expect{"wsg50-urdf", 2}, Expect{"robotiq_2f_85-urdf", 2},
        Expect{"robotiq_3f-urdf", 3}, Expect{"barrett-urdf", 3}}) {
    GripperPtr g = load_gripper(name, test::source_root());
    EXPECT_EQ(g->kind(), "urdf");
    EXPECT_EQ(g->finger_count(), fingers) << name;
    auto u = std::dynamic_pointer_cast<const UrdfGripper>(g);
    // Stroke: how far the fingertips travel along the closing axis from open to closed. Every
    // fingertip vertex moves by |dx|; opposing sides each travel half the width change.
    auto open = u->finger_triangles(1.0), closed = u->finger_triangles(0.0);
    ASSERT_EQ(open.size(), closed.size());
    float tip = -1e9f;
    for (const auto& v : open) tip = std::max(tip, v.z());
    double sum = 0;
    int n = 0;
    for (size_t k = 0; k < open.size(); ++k)
      if (open[k].z() > tip - 0.005f) {
        sum += std::abs(double(open[k].x() - closed[k].x()));
        ++n;
      }
    ASSERT_GT(n, 0);
    double stroke_mm = 2 * sum / n * 1000;
    double nominal = (g->w_max_m() - g->w_min_m()) * 1000;
    EXPECT_NEAR(stroke_mm, nominal, 0.25 * nominal) << name;
  }
}

TEST(GripperLoader, BadSpecsNameTheFieldAndTheFile) {
  auto dir = test::temp_dir();
  EXPECT_NO_THROW(read_gripper_spec(write(dir, "good.lua", kGood)));
  expect_spec_error(write(dir, "missing.lua", replace(kGood, "band_mm = 10,", "")),
                    "band_mm is missing");
  expect_spec_error(write(dir, "negative.lua", replace(kGood, "w_min_mm = 0", "w_min_mm = -5")),
                    "w_min_mm must be >= 0");
  expect_spec_error(write(dir, "inverted.lua", replace(kGood, "w_max_mm = 80", "w_max_mm = 0")),
                    "must be greater than w_min_mm");
  expect_spec_error(write(dir, "nofingers.lua",
                          "return { name = 'x', source = 's', w_min_mm = 0, w_max_mm = 9, "
                          "band_mm = 1, fingers = {} }"),
                    "fingers is empty");
  expect_spec_error(
      write(dir, "twopoints.lua",
            replace(kGood, "{-10, -10}, {0, -10}, {0, 10}, {-10, 10}", "{0, 0}, {1, 1}")),
      "fingers[2].pad_polygon_mm needs at least 3 vertices");
  expect_spec_error(
      write(dir, "flat.lua",
            replace(kGood, "{-10, -10}, {0, -10}, {0, 10}, {-10, 10}", "{0, 0}, {1, 1}, {2, 2}")),
      "zero area");
  expect_spec_error(write(dir, "nan.lua", replace(kGood, "band_mm = 10", "band_mm = 0/0")),
                    "band_mm must be a finite number");
  expect_spec_error(
      write(dir, "inf.lua", replace(kGood, "root_mm = { 40, 0 }", "root_mm = { math.huge, 0 }")),
      "fingers[1].root_mm");
  expect_spec_error(
      write(dir, "unknown.lua", replace(kGood, "band_mm = 10,", "band_mm = 10, colour = 'red',")),
      "colour is not a known field");
  expect_spec_error(
      write(dir, "unknown_pad.lua", replace(kGood, "thick_mm = 10", "thick_mm = 10, depth_mm = 3")),
      "fingers[1].pad.depth_mm is not a known field");
  expect_spec_error(write(dir, "negpad.lua", replace(kGood, "across_mm = 20", "across_mm = -3")),
                    "fingers[1].pad.across_mm must be > 0");
  expect_spec_error(
      write(
          dir, "both.lua",
          replace(kGood, "pad = { across_mm = 20, thick_mm = 10 }",
                  "pad = { across_mm = 20, thick_mm = 10 }, pad_polygon_mm = {{0,0},{1,0},{0,1}}")),
      "give exactly one");
  expect_spec_error(write(dir, "type.lua", replace(kGood, "w_max_mm = 80", "w_max_mm = '80'")),
                    "w_max_mm must be a number, got string");
  expect_spec_error(
      write(dir, "law.lua",
            replace(kGood, "root_mm = { 40, 0 },", "root_mm = { 40, 0 }, law = 'magic',")),
      "fingers[1].law must be");
  expect_spec_error(
      write(dir, "rotary.lua",
            replace(kGood, "root_mm = { 40, 0 },", "root_mm = { 40, 0 }, law = 'rotary',")),
      "fingers[1].pivot_mm is missing");
  expect_spec_error(write(dir, "number.lua", "return 42"), "must return a table, got number");
  expect_spec_error(write(dir, "nothing.lua", "local x = 1"), "must return a table, got nil");
  expect_spec_error(write(dir, "syntax.lua", "return { name = "), "syntax.lua");
  expect_spec_error(write(dir, "raises.lua", "error('boom')"), "boom");
  expect_spec_error(write(dir, "loop.lua", "while true do end"), "instruction budget");
  expect_spec_error(
      write(dir, "memory.lua", "local t = {} for i = 1, 1e8 do t[i] = i end return t"),
      "not enough memory");
  expect_spec_error(write(dir, "io.lua", "return io.open('/etc/passwd')"), "io");
  // Work in C, where the instruction budget does not look: refused at once.
  expect_spec_error(write(dir, "rep.lua", "return string.rep('', 2^50, '')"), "is over 1000000");
  expect_spec_error(write(dir, "rep_method.lua", "return ('x'):rep(2^40)"), "is over 1000000");
  expect_spec_error(write(dir, "pattern.lua", "return string.find(string.rep('a', 9), '.-.-b')"),
                    "find");
  expect_spec_error(write(dir, "pattern_method.lua", "return ('a'):match('.-b')"), "match");
  // Few instructions, much C work each: the time budget ends it (the count alone would allow
  // minutes of this).
  expect_spec_error(write(dir, "slow_c.lua",
                          "local t = {} for i = 1, 200000 do t[i] = 'x' end\n"
                          "while true do local s = table.concat(t) end"),
                    "time budget exceeded");
  // What a spec may use still works.
  EXPECT_NO_THROW(read_gripper_spec(
      write(dir, "strings.lua",
            replace(kGood,
                    "name = ", "note = nil, name = string.rep('x', 0) .. ('%s'):format('') .. "))));
  expect_spec_error((dir / "absent.lua").string(), "cannot read");
}

TEST(GripperLoader, ResolvesNamesAndPaths) {
  auto dir = test::temp_dir();
  std::string home = test::source_root();
  EXPECT_EQ(resolve_gripper_file("wsg50", home), home + "/assets/grippers/wsg50.lua");
  EXPECT_EQ(resolve_gripper_file("franka-urdf", home),
            home + "/assets/grippers/urdf/franka-urdf.lua");
  std::string own = write(dir, "own.lua", kGood);
  EXPECT_EQ(load_gripper(own, home)->name(), "ok");
  try {
    resolve_gripper_file("no-such-gripper", home);
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("unknown gripper 'no-such-gripper'"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("wsg50"), std::string::npos);  // lists what exists
  }
  EXPECT_THROW(resolve_gripper_file((dir / "gone.lua").string(), home), Error);
}

TEST(GripperLoader, BadSidecarsNameTheProblem) {
  auto dir = test::temp_dir();
  std::string urdf = test::shared_dir() + "/grippers-urdf/franka/model.urdf";
  std::string good = "return { name = 'f', source = 's', urdf = '" + urdf +
                     "', joints = { panda_finger_joint1 = { open = 0.04, closed = 0 } }, approach "
                     "= {0, 0, 1}, closing_axis = {0, 1, 0}, w_min_mm = 0, w_max_mm = 80 }";
  EXPECT_EQ(load_gripper(write(dir, "good.lua", good), test::source_root())->finger_count(), 2);
  auto expect_error = [&](const std::string& name, const std::string& text,
                          const std::string& needle) {
    try {
      load_gripper(write(dir, name, text), test::source_root());
      ADD_FAILURE() << "no error: " << needle;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  expect_error("nourdf.lua", replace(good, urdf, "/nonexistent/model.urdf"), "does not exist");
  expect_error("joint.lua", replace(good, "panda_finger_joint1", "elbow"), "joint 'elbow'");
  expect_error("axis.lua", replace(good, "approach = {0, 0, 1}", "approach = {0, 0}"),
               "approach must have 3 numbers");
  expect_error("extra.lua", replace(good, "w_min_mm = 0", "w_min_mm = 0, speed = 3"),
               "speed is not a known field");
  expect_error("range.lua", replace(good, "closed = 0", "shut = 0"),
               "joints.panda_finger_joint1.closed is missing");
}

}  // namespace xg::lua
