#include "core/common/bitmap.h"

#include <gtest/gtest.h>

#include "core/common/error.h"

namespace xg {

TEST(Bitmap, SetGetAndOutOfRange) {
  Bitmap b(130, 3);
  EXPECT_EQ(b.words_per_row(), 3);
  b.set(0, 0);
  b.set(64, 1);
  b.set(129, 2);
  b.set(-1, 0);   // ignored
  b.set(130, 0);  // ignored
  EXPECT_TRUE(b.get(0, 0));
  EXPECT_TRUE(b.get(64, 1));
  EXPECT_TRUE(b.get(129, 2));
  EXPECT_FALSE(b.get(1, 0));
  EXPECT_FALSE(b.get(-1, 0));
  EXPECT_FALSE(b.get(0, 3));
  EXPECT_EQ(b.count(), 3);
  b.set(64, 1, false);
  EXPECT_EQ(b.count(), 2);
}

TEST(Bitmap, SpanCrossesWordsAndClips) {
  Bitmap b(200, 2);
  b.set_span(0, 60, 140);
  EXPECT_EQ(b.count(), 80);
  EXPECT_FALSE(b.get(59, 0));
  EXPECT_TRUE(b.get(60, 0));
  EXPECT_TRUE(b.get(139, 0));
  EXPECT_FALSE(b.get(140, 0));
  b.set_span(1, -10, 5);
  b.set_span(1, 195, 400);
  EXPECT_EQ(b.count(), 80 + 5 + 5);
  b.set_span(1, 10, 10);  // empty
  EXPECT_EQ(b.count(), 90);
}

TEST(Bitmap, UnionIntersectionSubset) {
  Bitmap a(70, 4), b(70, 4);
  a.set_span(1, 0, 10);
  b.set_span(1, 5, 20);
  Bitmap u = a;
  u |= b;
  EXPECT_EQ(u.count(), 20);
  Bitmap i = a;
  i &= b;
  EXPECT_EQ(i.count(), 5);
  EXPECT_TRUE(i.subset_of(a));
  EXPECT_TRUE(a.subset_of(u));
  EXPECT_FALSE(u.subset_of(a));
  Bitmap other(71, 4);
  EXPECT_THROW(a |= other, Error);
  EXPECT_THROW(Bitmap(-1, 2), Error);
}

}  // namespace xg
