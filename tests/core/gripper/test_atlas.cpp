#include "core/gripper/atlas.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/common/error.h"
#include "core/gripper/spec_gripper.h"
#include "tests/core/gripper/grippers.h"
#include "tests/test_util.h"

namespace xg {

namespace {

// Inner gap (pixels between the innermost set pixels) along row `y` around column c.
int inner_gap_row(const Bitmap& m, int y) {
  int c = (m.width() - 1) / 2, left = -1, right = -1;
  for (int x = c; x >= 0 && left < 0; --x)
    if (m.get(x, y)) left = x;
  for (int x = c; x < m.width() && right < 0; ++x)
    if (m.get(x, y)) right = x;
  return (left < 0 || right < 0) ? -1 : right - left - 1;
}

Bitmap transpose(const Bitmap& m) {
  Bitmap t(m.height(), m.width());
  for (int y = 0; y < m.height(); ++y)
    for (int x = 0; x < m.width(); ++x)
      if (m.get(x, y)) t.set(y, x);
  return t;
}

const Atlas& parallel_atlas() {
  static const Atlas atlas = Atlas::compute(SpecGripper(test::parallel_jaw(6, 84)));
  return atlas;
}

const Atlas& asymmetric_atlas() {
  static const Atlas atlas = Atlas::compute(SpecGripper(test::asymmetric_3f()));
  return atlas;
}

}  // namespace

TEST(Atlas, SizeIsOddAndHoldsTheGripper) {
  const Atlas& a = parallel_atlas();
  EXPECT_EQ(a.size() % 2, 1);
  EXPECT_DOUBLE_EQ(a.m_per_px(), kDefaultMetresPerPixel);
  // Nothing touches the border: the gripper fits at every action.
  for (int i = 0; i < kNumAngles; ++i)
    for (int j = 0; j < kNumWidths; ++j)
      for (int k = 0; k < a.size(); ++k) {
        ASSERT_FALSE(a.path(i, j).get(k, 0));
        ASSERT_FALSE(a.path(i, j).get(0, k));
        ASSERT_FALSE(a.path(i, j).get(k, a.size() - 1));
        ASSERT_FALSE(a.path(i, j).get(a.size() - 1, k));
      }
}

TEST(Atlas, ParallelPadDistanceEqualsWidthWithinOnePixel) {
  const Atlas& a = parallel_atlas();
  const int c = (a.size() - 1) / 2;
  for (int j = 0; j < kNumWidths; ++j) {
    double w_px = a.width_m(j) / a.m_per_px();
    // θ = 0 and 180: pads left and right, measured along rows; 90 and 270: along columns.
    for (int i : {0, 36}) EXPECT_NEAR(inner_gap_row(a.mask(i, j), c), w_px, 1.0) << i << "," << j;
    for (int i : {18, 54})
      EXPECT_NEAR(inner_gap_row(transpose(a.mask(i, j)), c), w_px, 1.0) << i << "," << j;
  }
}

TEST(Atlas, MaskInsidePathAndPathGrowsWithWidth) {
  for (const Atlas* a : {&parallel_atlas(), &asymmetric_atlas()})
    for (int i = 0; i < kNumAngles; ++i)
      for (int j = 0; j < kNumWidths; ++j) {
        ASSERT_GT(a->mask(i, j).count(), 0);
        ASSERT_TRUE(a->mask(i, j).subset_of(a->path(i, j))) << i << "," << j;
        if (j > 0) {
          ASSERT_TRUE(a->path(i, j - 1).subset_of(a->path(i, j))) << i << "," << j;
        }
      }
}

TEST(Atlas, PathAtNarrowestWidthIsTheMask) {
  for (const Atlas* a : {&parallel_atlas(), &asymmetric_atlas()})
    for (int i = 0; i < kNumAngles; ++i) EXPECT_EQ(a->path(i, 0), a->mask(i, 0)) << i;
}

TEST(Atlas, PathSweepLeavesNoGap) {
  // Along the closing axis every pixel between the open and the closed pad is swept.
  const Atlas& a = parallel_atlas();
  const int c = (a.size() - 1) / 2;
  const Bitmap& p = a.path(0, 11);
  int inner = int(std::ceil(a.width_m(0) / 2 / a.m_per_px()));
  int outer = int(std::floor(a.width_m(11) / 2 / a.m_per_px()));
  for (int d = inner + 1; d <= outer; ++d) {
    EXPECT_TRUE(p.get(c + d, c)) << d;
    EXPECT_TRUE(p.get(c - d, c)) << d;
  }
  EXPECT_FALSE(p.get(c, c));  // w_min = 6 mm: the centre stays free
}

TEST(Atlas, AngleTurnsCounterClockwiseInTheImage) {
  // Finger 0 of the asymmetric gripper sits alone on +x: right of centre at θ = 0,
  // above the centre (smaller v) at θ = 90°, left at 180°, below at 270°.
  const Atlas& a = asymmetric_atlas();
  const int c = (a.size() - 1) / 2;
  const int d = int(std::round(0.050 / a.m_per_px()));  // inside finger 0's pad (45-57 mm)
  EXPECT_TRUE(a.mask(0, 11).get(c + d, c));
  EXPECT_TRUE(a.mask(18, 11).get(c, c - d));
  EXPECT_TRUE(a.mask(36, 11).get(c - d, c));
  EXPECT_TRUE(a.mask(54, 11).get(c, c + d));
  EXPECT_FALSE(a.mask(18, 11).get(c, c + d));
}

TEST(Atlas, RotatingTheGripperBy90DegreesShiftsTheAngleBy18) {
  const Atlas& a = asymmetric_atlas();
  Atlas b = Atlas::compute(SpecGripper(test::rotated(test::asymmetric_3f(), 90)));
  ASSERT_EQ(a.size(), b.size());
  for (int i = 0; i < kNumAngles; ++i)
    for (int j = 0; j < kNumWidths; j += 1) {
      int k = (i + 18) % kNumAngles;
      ASSERT_TRUE(test::within_border(b.mask(i, j), a.mask(k, j), 1)) << i << "," << j;
      ASSERT_TRUE(test::within_border(a.mask(k, j), b.mask(i, j), 1)) << i << "," << j;
      ASSERT_TRUE(test::within_border(b.path(i, j), a.path(k, j), 1)) << i << "," << j;
      ASSERT_TRUE(test::within_border(a.path(k, j), b.path(i, j), 1)) << i << "," << j;
    }
}

TEST(Atlas, SaveLoadRoundTripAndCache) {
  auto dir = test::temp_dir();
  SpecGripper g(test::parallel_jaw(6, 84));
  const Atlas& a = parallel_atlas();
  std::string file = (dir / "a.xga").string();
  a.save(file);
  Atlas b = Atlas::load(file);
  EXPECT_EQ(b.size(), a.size());
  EXPECT_EQ(b.gripper_name(), a.gripper_name());
  EXPECT_EQ(b.gripper_hash(), g.content_hash());
  for (int i = 0; i < kNumAngles; ++i)
    for (int j = 0; j < kNumWidths; ++j) {
      ASSERT_EQ(a.mask(i, j), b.mask(i, j));
      ASSERT_EQ(a.path(i, j), b.path(i, j));
    }
  bool hit = true;
  Atlas::cached(g, {}, (dir / "cache").string(), &hit);
  EXPECT_FALSE(hit);
  Atlas c = Atlas::cached(g, {}, (dir / "cache").string(), &hit);
  EXPECT_TRUE(hit);
  EXPECT_EQ(c.mask(5, 5), a.mask(5, 5));
  // A different resolution is a different entry.
  AtlasOptions coarse;
  coarse.m_per_px = 0.002;
  Atlas d = Atlas::cached(g, coarse, (dir / "cache").string(), &hit);
  EXPECT_FALSE(hit);
  EXPECT_DOUBLE_EQ(d.m_per_px(), 0.002);
  EXPECT_THROW(d.check_resolution(0.0015, "Test"), Error);
  EXPECT_NO_THROW(d.check_resolution(0.002, "Test"));
}

TEST(Atlas, CorruptFilesAreNamedAndRejected) {
  auto dir = test::temp_dir();
  std::string file = (dir / "a.xga").string();
  parallel_atlas().save(file);
  std::string bytes;
  {
    std::ifstream in(file, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  auto write = [&](const std::string& name, const std::string& data) {
    std::string p = (dir / name).string();
    std::ofstream(p, std::ios::binary) << data;
    return p;
  };
  auto expect_error = [](const std::string& path, const std::string& needle) {
    try {
      Atlas::load(path);
      ADD_FAILURE() << "no error for " << path;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    }
  };
  std::string flipped = bytes;
  flipped[flipped.size() / 2] ^= 0x10;
  expect_error(write("flipped.xga", flipped), "checksum");
  expect_error(write("truncated.xga", bytes.substr(0, bytes.size() / 3)), "checksum");
  expect_error(write("magic.xga", "not an atlas at all"), "bad magic");
  expect_error(write("empty.xga", ""), "bad magic");
  expect_error((dir / "missing.xga").string(), "cannot read");
  // A corrupt cache entry is rebuilt, not trusted, with a warning naming the file; the rebuilt
  // entry is written back and read the next time.
  SpecGripper g(test::parallel_jaw(6, 84));
  auto cache = dir / "cache";
  std::filesystem::create_directories(cache);
  const std::string entry =
      write("cache/" + Atlas::cache_file_name(g, kDefaultMetresPerPixel), flipped);
  bool hit = true;
  testing::internal::CaptureStderr();
  Atlas rebuilt = Atlas::cached(g, {}, cache.string(), &hit);
  const std::string warning = testing::internal::GetCapturedStderr();
  EXPECT_FALSE(hit);
  EXPECT_NE(warning.find("warning: Atlas::load: '" + entry + "' is corrupt"), std::string::npos)
      << warning;
  EXPECT_NE(warning.find("rebuilding the atlas cache"), std::string::npos) << warning;
  EXPECT_EQ(rebuilt.mask(3, 3), parallel_atlas().mask(3, 3));
  EXPECT_NO_THROW(Atlas::load(entry));
  Atlas::cached(g, {}, cache.string(), &hit);
  EXPECT_TRUE(hit);
}

TEST(Atlas, BadOptionsAreErrors) {
  SpecGripper g(test::parallel_jaw());
  AtlasOptions o;
  o.m_per_px = 0;
  EXPECT_THROW(Atlas::compute(g, o), Error);
  o = {};
  o.supersample = 2;
  EXPECT_THROW(Atlas::compute(g, o), Error);
  EXPECT_THROW(parallel_atlas().mask(72, 0), Error);
  EXPECT_THROW(parallel_atlas().path(0, 12), Error);
}

}  // namespace xg
