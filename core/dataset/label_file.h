#pragma once
// Label files: the decision-rule labels of one scene for one gripper (docs/dataset-format.md).
//
//   "XGLABEL1"  8 bytes magic
//   u32 version (1), u32 point count P, u32 finger count, u32 0
//   f64 mm_per_px, u64 gripper content hash, u32 name length, name bytes
//   P x {i16 u, i16 v, u16 target label, u16 feasible action count}
//   P x 14 x u64 feasibility bits (bit i * 12 + j of the 896-bit set)
//   u64 FNV-1a 64 checksum of every byte before it
// All little-endian. Quality q is not stored: it follows from the feasible set (rule.h).
#include <string>
#include <vector>

#include "core/label/labeler.h"

namespace xg {

struct LabelFile {
  std::string gripper;
  uint64_t gripper_hash = 0;
  int finger_count = 0;
  double mm_per_px = 0;
  std::vector<GraspPoint> points;
  std::vector<ActionSet> feasible;  // one per point
};

// Serialises / writes atomically.
std::string encode_labels(const LabelFile& labels);
void write_labels(const std::string& path, const LabelFile& labels);
// Reads and checks magic, version, sizes and checksum; throws xg::Error naming the file.
LabelFile read_labels(const std::string& path);
// Throws xg::Error naming `path` when a point lies outside a cols x rows scene: a file can be
// intact (its checksum matches) and still not belong to the scene it sits beside.
void check_label_points(const LabelFile& labels, int cols, int rows, const std::string& path);

}  // namespace xg
