#include "core/dataset/label_file.h"

#include <cstring>

#include "core/common/error.h"
#include "core/common/hash.h"
#include "core/io/atomic_file.h"

namespace xg {

namespace {

constexpr char kMagic[8] = {'X', 'G', 'L', 'A', 'B', 'E', 'L', '1'};
constexpr uint32_t kVersion = 1;

template <typename T>
void put(std::string& b, const T& v) {
  b.append(reinterpret_cast<const char*>(&v), sizeof v);
}

struct Reader {
  const std::string& buf;
  const std::string& path;
  size_t at = 0;
  template <typename T>
  T take() {
    if (at + sizeof(T) > buf.size()) fail("read_labels: '", path, "' is truncated");
    T v;
    std::memcpy(&v, buf.data() + at, sizeof v);
    at += sizeof v;
    return v;
  }
};

}  // namespace

std::string encode_labels(const LabelFile& l) {
  if (l.points.size() != l.feasible.size())
    fail("encode_labels: ", l.points.size(), " points but ", l.feasible.size(), " label sets");
  std::string b(kMagic, sizeof kMagic);
  put(b, kVersion);
  put(b, uint32_t(l.points.size()));
  put(b, uint32_t(l.finger_count));
  put(b, uint32_t(0));
  put(b, l.mm_per_px);
  put(b, l.gripper_hash);
  put(b, uint32_t(l.gripper.size()));
  b += l.gripper;
  for (size_t k = 0; k < l.points.size(); ++k) {
    put(b, l.points[k].u);
    put(b, l.points[k].v);
    put(b, l.points[k].target);
    put(b, uint16_t(l.feasible[k].count()));
  }
  for (const ActionSet& s : l.feasible)
    for (uint64_t w : s.bits) put(b, w);
  put(b, fnv1a64_bytes(b.data(), b.size()));
  return b;
}

void write_labels(const std::string& path, const LabelFile& labels) {
  write_file_atomic(path, encode_labels(labels));
}

LabelFile read_labels(const std::string& path) {
  std::string buf = read_file(path, "read_labels");
  if (buf.size() < sizeof kMagic + 8 || std::memcmp(buf.data(), kMagic, sizeof kMagic) != 0)
    fail("read_labels: '", path, "' is not an xgrasp label file (bad magic)");
  uint64_t stored;
  std::memcpy(&stored, buf.data() + buf.size() - 8, 8);
  if (fnv1a64_bytes(buf.data(), buf.size() - 8) != stored)
    fail("read_labels: '", path, "' is corrupt (checksum mismatch)");
  Reader r{buf, path, sizeof kMagic};
  uint32_t version = r.take<uint32_t>();
  if (version != kVersion)
    fail("read_labels: '", path, "' has version ", version, ", expected ", kVersion);
  LabelFile l;
  uint32_t n = r.take<uint32_t>();
  l.finger_count = int(r.take<uint32_t>());
  r.take<uint32_t>();
  l.mm_per_px = r.take<double>();
  if (!(l.mm_per_px > 0 && l.mm_per_px <= 100))  // NaN fails too
    fail("read_labels: '", path, "' has resolution ", l.mm_per_px,
         " mm/px, expected a number in (0, 100]");
  l.gripper_hash = r.take<uint64_t>();
  uint32_t name_len = r.take<uint32_t>();
  if (r.at + name_len > buf.size()) fail("read_labels: '", path, "' is truncated");
  l.gripper = buf.substr(r.at, name_len);
  r.at += name_len;
  if (r.at + size_t(n) * (8 + 14 * 8) + 8 != buf.size())
    fail("read_labels: '", path, "' has ", buf.size(), " bytes, not what ", n, " points need");
  std::vector<uint16_t> counts(n);
  l.points.resize(n);
  for (uint32_t k = 0; k < n; ++k) {
    l.points[k].u = r.take<int16_t>();
    l.points[k].v = r.take<int16_t>();
    l.points[k].target = r.take<uint16_t>();
    counts[k] = r.take<uint16_t>();
  }
  l.feasible.resize(n);
  for (uint32_t k = 0; k < n; ++k) {
    for (uint64_t& w : l.feasible[k].bits) w = r.take<uint64_t>();
    if (l.feasible[k].count() != counts[k] || (l.feasible[k].bits[13] >> 32) != 0)
      fail("read_labels: '", path, "' point ", k, " has inconsistent feasibility bits");
  }
  return l;
}

void check_label_points(const LabelFile& labels, int cols, int rows, const std::string& path) {
  for (size_t k = 0; k < labels.points.size(); ++k) {
    const GraspPoint& p = labels.points[k];
    if (p.u < 0 || p.v < 0 || p.u >= cols || p.v >= rows)
      fail("read_labels: '", path, "' point ", k, " at (", p.u, ", ", p.v, ") lies outside the ",
           cols, " x ", rows, " scene");
  }
}

}  // namespace xg
