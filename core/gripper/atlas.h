#pragma once
// Atlas: the gripper image G(a) for all 864 actions a = (i, j): mask M(a) and path P(a) as
// bitmaps of size() x size() pixels at `m_per_px`, centred on the grasp point (pixel c, c with
// c = (size - 1) / 2; size is odd).
//
// Angle convention (tested): at angle index i the gripper frame is turned by θ_i = 5°·i
// counter-clockwise *as seen in the image* (image u right, v down). So at θ = 0 gripper +x is image
// +u, and at θ = 90° gripper +x is image −v (up). A pixel (u, v) shows gripper-frame point
// R(−θ)·((u − c)·m_per_px, (c − v)·m_per_px).
//
// M(i, j): fingertip footprint at width W(j). P(i, j): union of footprints while the width goes
// from W(j) to w_min, sampled so that no pad point moves more than half a pixel between samples.
// Footprints are sampled on a grid `supersample` times finer than the output and rotated by
// nearest lookup, so one construction serves spec and mesh grippers alike.
#include <cstdint>
#include <string>
#include <vector>

#include "core/common/bitmap.h"
#include "core/gripper/gripper.h"
#include "core/scene/grid.h"  // kDefaultMetresPerPixel: the atlas is drawn at the scene resolution

namespace xg {

struct AtlasOptions {
  double m_per_px = kDefaultMetresPerPixel;
  int supersample = 3;       // odd; footprint grid is this many times finer than the output
  double max_step_px = 0.5;  // largest pad displacement between path samples, output pixels
  int threads = 0;           // 0 = OpenMP default
};

class Atlas {
 public:
  // Computes all 864 masks and paths (throws on a bad resolution).
  static Atlas compute(const Gripper& gripper, const AtlasOptions& options = {});

  // Loads a cache file written by save(); throws xg::Error naming the file on a bad magic,
  // version, size or checksum.
  static Atlas load(const std::string& path);
  // Writes atomically (temp file + rename).
  void save(const std::string& path) const;

  // Loads the cached atlas for (gripper, resolution) from `cache_dir`, or computes and stores it.
  // `hit` (optional) tells which happened.
  static Atlas cached(const Gripper& gripper, const AtlasOptions& options,
                      const std::string& cache_dir, bool* hit = nullptr);
  // File name of the cache entry: NAME-HASH-RESum.xga.
  static std::string cache_file_name(const Gripper& gripper, double m_per_px);

  int size() const { return size_; }
  double m_per_px() const { return m_per_px_; }
  const std::string& gripper_name() const { return gripper_name_; }
  uint64_t gripper_hash() const { return gripper_hash_; }
  double w_min_m() const { return w_min_m_; }
  double w_max_m() const { return w_max_m_; }
  int finger_count() const { return finger_count_; }
  double width_m(int j) const;
  static double angle_deg(int i) { return kAngleStepDeg * i; }

  const Bitmap& mask(int i, int j) const { return masks_[index(i, j)]; }
  const Bitmap& path(int i, int j) const { return paths_[index(i, j)]; }
  // Finger k's own path (the union over k is path(i, j)); the decision rule needs every finger
  // to reach the object.
  const Bitmap& finger_path(int k, int i, int j) const;

  // Throws when `m_per_px` differs from the atlas resolution (message names both, in mm/px).
  void check_resolution(double m_per_px, const std::string& what) const;

 private:
  static size_t index(int i, int j);
  int size_ = 0;
  double m_per_px_ = 0;
  std::string gripper_name_;
  uint64_t gripper_hash_ = 0;
  double w_min_m_ = 0;
  double w_max_m_ = 0;
  int finger_count_ = 0;
  std::vector<Bitmap> masks_;  // index(i, j)
  std::vector<Bitmap> paths_;
  std::vector<Bitmap> finger_paths_;  // k * kNumActions + index(i, j)
};

}  // namespace xg
