#pragma once
// Bitmap: a binary image, bit-packed row by row (64 pixels per word), the storage of every mask and
// path in xgrasp. Pixel (x, y): x is the column (image u, rightwards), y the row (image v,
// downwards). Out-of-range reads return false; out-of-range writes are ignored.
#include <cstddef>
#include <cstdint>
#include <vector>

namespace xg {

class Bitmap {
 public:
  Bitmap() = default;
  Bitmap(int width, int height);

  int width() const { return width_; }
  int height() const { return height_; }
  int words_per_row() const { return words_per_row_; }
  bool empty() const { return width_ == 0 || height_ == 0; }

  bool get(int x, int y) const {
    if (x < 0 || y < 0 || x >= width_ || y >= height_) return false;
    return (words_[size_t(y) * words_per_row_ + (x >> 6)] >> (x & 63)) & 1ULL;
  }
  void set(int x, int y, bool on = true) {
    if (x < 0 || y < 0 || x >= width_ || y >= height_) return;
    uint64_t& w = words_[size_t(y) * words_per_row_ + (x >> 6)];
    const uint64_t bit = 1ULL << (x & 63);
    w = on ? (w | bit) : (w & ~bit);
  }
  // Sets pixels [x0, x1) of row y (clipped).
  void set_span(int y, int x0, int x1);

  const uint64_t* row(int y) const { return words_.data() + size_t(y) * words_per_row_; }
  uint64_t* row(int y) { return words_.data() + size_t(y) * words_per_row_; }
  const std::vector<uint64_t>& words() const { return words_; }
  std::vector<uint64_t>& words() { return words_; }

  // Number of set pixels.
  int64_t count() const;
  // In-place union / intersection with a bitmap of the same size (throws on size mismatch).
  Bitmap& operator|=(const Bitmap& other);
  Bitmap& operator&=(const Bitmap& other);
  // True when every set pixel of this is set in `other` (same size).
  bool subset_of(const Bitmap& other) const;
  bool operator==(const Bitmap& other) const = default;

 private:
  int width_ = 0;
  int height_ = 0;
  int words_per_row_ = 0;
  std::vector<uint64_t> words_;
};

}  // namespace xg
