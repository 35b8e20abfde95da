#include "core/gripper/atlas.h"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <numbers>

#include <omp.h>
#include <sstream>

#include "core/common/error.h"
#include "core/common/hash.h"
#include "core/common/path_gate.h"
#include "core/io/atomic_file.h"

namespace xg {

namespace {

constexpr char kMagic[8] = {'X', 'G', 'A', 'T', 'L', 'A', 'S', '1'};
constexpr uint32_t kFormatVersion = 2;

// Rotates fine-grid bitmaps into output pixels: for each output pixel, the fine cell it samples
// as (word index, bit), or word -1 outside the grid.
struct Lookup {
  std::vector<int32_t> word;
  std::vector<uint8_t> bit;
};

Lookup rotation_lookup(int size, int fine_size, int ss, double theta) {
  Lookup lookup{std::vector<int32_t>(size_t(size) * size, -1),
                std::vector<uint8_t>(size_t(size) * size, 0)};
  const int words_per_row = (fine_size + 63) / 64;
  const double c = (size - 1) / 2.0, cf = (fine_size - 1) / 2.0;
  const double cs = std::cos(theta), sn = std::sin(theta);
  for (int v = 0; v < size; ++v) {
    for (int u = 0; u < size; ++u) {
      double X = u - c, Y = c - v;  // output pixels, y up
      // R(-θ) takes the image point into the gripper frame.
      double gx = cs * X + sn * Y, gy = -sn * X + cs * Y;
      long fx = std::lround(cf + gx * ss), fy = std::lround(cf - gy * ss);
      if (fx >= 0 && fy >= 0 && fx < fine_size && fy < fine_size) {
        size_t at = size_t(v) * size + u;
        lookup.word[at] = int32_t(fy * words_per_row + (fx >> 6));
        lookup.bit[at] = uint8_t(fx & 63);
      }
    }
  }
  return lookup;
}

Bitmap resample(const Bitmap& fine, const Lookup& lookup, int size) {
  Bitmap out(size, size);
  const uint64_t* words = fine.words().data();
  for (int v = 0; v < size; ++v) {
    uint64_t* row = out.row(v);
    for (int u = 0; u < size; ++u) {
      size_t at = size_t(v) * size + u;
      int32_t w = lookup.word[at];
      if (w >= 0 && ((words[w] >> lookup.bit[at]) & 1ULL)) row[u >> 6] |= 1ULL << (u & 63);
    }
  }
  return out;
}

template <typename T>
void put(std::string& buf, const T& v) {
  buf.append(reinterpret_cast<const char*>(&v), sizeof v);
}

template <typename T>
T take(const std::string& buf, size_t& at, const std::string& path) {
  if (at + sizeof(T) > buf.size()) fail("Atlas::load: '", path, "' is truncated");
  T v;
  std::memcpy(&v, buf.data() + at, sizeof v);
  at += sizeof v;
  return v;
}

}  // namespace

size_t Atlas::index(int i, int j) {
  if (i < 0 || i >= kNumAngles || j < 0 || j >= kNumWidths)
    fail("Atlas: action (", i, ", ", j, ") is outside 72 angles x 12 widths");
  return size_t(i) * kNumWidths + size_t(j);
}

const Bitmap& Atlas::finger_path(int k, int i, int j) const {
  if (k < 0 || k >= finger_count_)
    fail("Atlas::finger_path: finger ", k, " is outside [0, ", finger_count_, ")");
  return finger_paths_[size_t(k) * kNumActions + index(i, j)];
}

double Atlas::width_m(int j) const {
  return w_min_m_ + Gripper::opening(j) * (w_max_m_ - w_min_m_);
}

Atlas Atlas::compute(const Gripper& gripper, const AtlasOptions& options) {
  if (!(options.m_per_px > 0.0001 && options.m_per_px < 0.05))
    fail("Atlas::compute: resolution ", options.m_per_px * 1000, " mm/px is outside (0.1, 50)");
  if (options.supersample < 1 || options.supersample % 2 == 0 || options.supersample > 9)
    fail("Atlas::compute: supersample must be odd in [1, 9], got ", options.supersample);
  if (!(options.max_step_px > 0)) fail("Atlas::compute: max_step_px must be > 0");

  Atlas atlas;
  atlas.m_per_px_ = options.m_per_px;
  atlas.gripper_name_ = gripper.name();
  atlas.gripper_hash_ = gripper.content_hash();
  atlas.w_min_m_ = gripper.w_min_m();
  atlas.w_max_m_ = gripper.w_max_m();
  atlas.finger_count_ = gripper.finger_count();
  const int half = int(std::ceil(gripper.reach_m() / options.m_per_px)) + 2;
  atlas.size_ = 2 * half + 1;
  const int ss = options.supersample;
  FootprintGrid grid{atlas.size_ * ss, options.m_per_px / ss};

  // Fine masks and per-finger fine paths at each width, grown width by width:
  // P_k(j) = P_k(j-1) ∪ finger k's footprints on the way from W(j) down to W(j-1).
  const size_t fingers = size_t(gripper.finger_count());
  const Bitmap blank(grid.size, grid.size);
  std::vector<Bitmap> fine_masks;                        // [j]
  std::vector<std::vector<Bitmap>> fine_paths(fingers);  // [k][j]
  std::vector<Bitmap> path(fingers, blank), finger_mask(fingers, blank);
  for (int j = 0; j < kNumWidths; ++j) {
    std::fill(finger_mask.begin(), finger_mask.end(), blank);
    double s1 = Gripper::opening(j);
    gripper.rasterize_fingers(s1, grid, finger_mask);
    if (j > 0) {
      double s0 = Gripper::opening(j - 1);
      double move_px = gripper.max_speed_m() * (s1 - s0) / options.m_per_px;
      int steps = std::max(1, int(std::ceil(move_px / options.max_step_px)));
      for (int k = 1; k < steps; ++k)
        gripper.rasterize_fingers(s0 + (s1 - s0) * k / steps, grid, path);
    }
    Bitmap mask = blank;
    for (size_t f = 0; f < fingers; ++f) {
      path[f] |= finger_mask[f];
      mask |= finger_mask[f];
      fine_paths[f].push_back(path[f]);
    }
    fine_masks.push_back(std::move(mask));
  }

  atlas.masks_.resize(kNumActions);
  atlas.paths_.resize(kNumActions);
  atlas.finger_paths_.resize(fingers * kNumActions);
  const int size = atlas.size_;
#pragma omp parallel for schedule(dynamic) \
    num_threads(options.threads > 0 ? options.threads : omp_get_max_threads())
  for (int i = 0; i < kNumAngles; ++i) {
    auto lookup = rotation_lookup(size, grid.size, ss, angle_deg(i) * std::numbers::pi / 180.0);
    for (int j = 0; j < kNumWidths; ++j) {
      atlas.masks_[index(i, j)] = resample(fine_masks[size_t(j)], lookup, size);
      Bitmap all(size, size);
      for (size_t f = 0; f < fingers; ++f) {
        Bitmap fp = resample(fine_paths[f][size_t(j)], lookup, size);
        all |= fp;
        atlas.finger_paths_[f * kNumActions + index(i, j)] = std::move(fp);
      }
      atlas.paths_[index(i, j)] = std::move(all);
    }
  }
  return atlas;
}

void Atlas::check_resolution(double m_per_px, const std::string& what) const {
  if (std::abs(m_per_px - m_per_px_) > 1e-9)
    fail(what, ": resolution ", m_per_px * 1000, " mm/px does not match atlas of '", gripper_name_,
         "' at ", m_per_px_ * 1000, " mm/px");
}

void Atlas::save(const std::string& path) const {
  std::string buf(kMagic, sizeof kMagic);
  put(buf, kFormatVersion);
  put(buf, gripper_hash_);
  put(buf, m_per_px_);
  put(buf, w_min_m_);
  put(buf, w_max_m_);
  put(buf, int32_t(size_));
  put(buf, int32_t(finger_count_));
  put(buf, int32_t(kNumAngles));
  put(buf, int32_t(kNumWidths));
  put(buf, uint32_t(gripper_name_.size()));
  buf += gripper_name_;
  for (const auto* set : {&masks_, &finger_paths_})
    for (const Bitmap& b : *set)
      buf.append(reinterpret_cast<const char*>(b.words().data()), b.words().size() * 8);
  put(buf, fnv1a64_bytes(buf.data(), buf.size()));
  write_file_atomic(path, buf);
}

Atlas Atlas::load(const std::string& path) {
  std::string buf = read_file(path, "Atlas::load");
  if (buf.size() < sizeof kMagic + 8 || std::memcmp(buf.data(), kMagic, sizeof kMagic) != 0)
    fail("Atlas::load: '", path, "' is not an xgrasp atlas file (bad magic)");
  uint64_t stored;
  std::memcpy(&stored, buf.data() + buf.size() - 8, 8);
  if (fnv1a64_bytes(buf.data(), buf.size() - 8) != stored)
    fail("Atlas::load: '", path, "' is corrupt (checksum mismatch)");
  size_t at = sizeof kMagic;
  uint32_t version = take<uint32_t>(buf, at, path);
  if (version != kFormatVersion)
    fail("Atlas::load: '", path, "' has format version ", version, ", expected ", kFormatVersion);
  Atlas a;
  a.gripper_hash_ = take<uint64_t>(buf, at, path);
  a.m_per_px_ = take<double>(buf, at, path);
  a.w_min_m_ = take<double>(buf, at, path);
  a.w_max_m_ = take<double>(buf, at, path);
  a.size_ = take<int32_t>(buf, at, path);
  a.finger_count_ = take<int32_t>(buf, at, path);
  int32_t angles = take<int32_t>(buf, at, path), widths = take<int32_t>(buf, at, path);
  if (angles != kNumAngles || widths != kNumWidths)
    fail("Atlas::load: '", path, "' has ", angles, " x ", widths, " actions, expected 72 x 12");
  if (a.size_ <= 0 || a.size_ > 4096 || a.size_ % 2 == 0)
    fail("Atlas::load: '", path, "' has a bad image size ", a.size_);
  uint32_t name_len = take<uint32_t>(buf, at, path);
  if (at + name_len > buf.size()) fail("Atlas::load: '", path, "' is truncated");
  a.gripper_name_ = buf.substr(at, name_len);
  at += name_len;
  Bitmap proto(a.size_, a.size_);
  size_t bytes = proto.words().size() * 8;
  if (a.finger_count_ < 1 || a.finger_count_ > 8)
    fail("Atlas::load: '", path, "' has a bad finger count ", a.finger_count_);
  const size_t expected = at + size_t(1 + a.finger_count_) * kNumActions * bytes + 8;
  if (expected != buf.size())
    fail("Atlas::load: '", path, "' has ", buf.size(), " bytes, expected ", expected);
  a.masks_.assign(kNumActions, proto);
  a.finger_paths_.assign(size_t(a.finger_count_) * kNumActions, proto);
  for (auto* set : {&a.masks_, &a.finger_paths_})
    for (Bitmap& b : *set) {
      std::memcpy(b.words().data(), buf.data() + at, bytes);
      at += bytes;
    }
  a.paths_.assign(kNumActions, proto);
  for (int k = 0; k < a.finger_count_; ++k)
    for (size_t x = 0; x < size_t(kNumActions); ++x)
      a.paths_[x] |= a.finger_paths_[size_t(k) * kNumActions + x];
  return a;
}

std::string Atlas::cache_file_name(const Gripper& gripper, double m_per_px) {
  char hash[17];
  std::snprintf(hash, sizeof hash, "%016llx", (unsigned long long)gripper.content_hash());
  return safe_file_name(gripper.name()) + "-" + hash + "-" +
         std::to_string(std::lround(m_per_px * 1e6)) + "um.xga";
}

Atlas Atlas::cached(const Gripper& gripper, const AtlasOptions& options,
                    const std::string& cache_dir, bool* hit) {
  std::filesystem::path file =
      std::filesystem::path(cache_dir) / cache_file_name(gripper, options.m_per_px);
  if (std::filesystem::exists(file)) {
    try {
      Atlas a = load(file.string());
      if (a.gripper_hash_ == gripper.content_hash() &&
          std::abs(a.m_per_px_ - options.m_per_px) < 1e-12) {
        if (hit) *hit = true;
        return a;
      }
    } catch (const Error& e) {
      // A corrupt cache entry (a half-written file from an older version, a damaged disk) is
      // rebuilt below, and said so.
      std::fprintf(stderr, "xgrasp: warning: %s; rebuilding the atlas cache\n", e.what());
    }
  }
  if (hit) *hit = false;
  Atlas a = compute(gripper, options);
  gate_write(cache_dir, "Atlas::cached");
  std::filesystem::create_directories(cache_dir);
  a.save(file.string());
  return a;
}

}  // namespace xg
