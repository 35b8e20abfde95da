#include "core/common/bitmap.h"

#include <algorithm>
#include <bit>

#include "core/common/error.h"

namespace xg {

Bitmap::Bitmap(int width, int height) {
  if (width < 0 || height < 0) fail("Bitmap: negative size ", width, " x ", height);
  width_ = width;
  height_ = height;
  words_per_row_ = (width + 63) / 64;
  words_.assign(size_t(words_per_row_) * size_t(height), 0);
}

void Bitmap::set_span(int y, int x0, int x1) {
  if (y < 0 || y >= height_) return;
  x0 = std::max(x0, 0);
  x1 = std::min(x1, width_);
  if (x0 >= x1) return;
  uint64_t* r = row(y);
  int w0 = x0 >> 6, w1 = (x1 - 1) >> 6;
  uint64_t first = ~0ULL << (x0 & 63);
  uint64_t last = ~0ULL >> (63 - ((x1 - 1) & 63));
  if (w0 == w1) {
    r[w0] |= first & last;
    return;
  }
  r[w0] |= first;
  for (int w = w0 + 1; w < w1; ++w) r[w] = ~0ULL;
  r[w1] |= last;
}

int64_t Bitmap::count() const {
  int64_t n = 0;
  for (uint64_t w : words_) n += std::popcount(w);
  return n;
}

static void check_same(const Bitmap& a, const Bitmap& b, const char* op) {
  if (a.width() != b.width() || a.height() != b.height())
    fail("Bitmap::", op, ": size ", b.width(), "x", b.height(), " does not match ", a.width(), "x",
         a.height());
}

Bitmap& Bitmap::operator|=(const Bitmap& other) {
  check_same(*this, other, "operator|=");
  for (size_t i = 0; i < words_.size(); ++i) words_[i] |= other.words_[i];
  return *this;
}

Bitmap& Bitmap::operator&=(const Bitmap& other) {
  check_same(*this, other, "operator&=");
  for (size_t i = 0; i < words_.size(); ++i) words_[i] &= other.words_[i];
  return *this;
}

bool Bitmap::subset_of(const Bitmap& other) const {
  check_same(*this, other, "subset_of");
  for (size_t i = 0; i < words_.size(); ++i)
    if (words_[i] & ~other.words_[i]) return false;
  return true;
}

}  // namespace xg
