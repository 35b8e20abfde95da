#pragma once
// UrdfGripper: a gripper from a URDF and its meshes plus a sidecar (docs/gripper-urdf.md) that
// names the closing joints with their open/closed values. Forward kinematics places the finger
// links (the links moved by closing joints, mimic joints followed); the footprint at opening s is
// the part of the finger meshes within `band` of the fingertips along the approach axis, seen
// from above and rendered with OSMesa.
#include <Eigen/Core>

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "core/gripper/gripper.h"

namespace xg {

struct UrdfSidecar {
  std::string origin;  // the sidecar file ("" when built in code)
  std::string name;
  std::string source;
  std::string urdf_path;  // resolved path of the URDF
  struct Range {
    double open = 0;
    double closed = 0;
  };
  std::map<std::string, Range> closing_joints;  // driven joints: value at s = 1 and s = 0
  std::map<std::string, double> held_joints;    // other joints fixed at a value (default 0)
  Eigen::Vector3d approach{0, 0, 1};            // base frame: palm -> fingertips
  Eigen::Vector3d closing_axis{1, 0, 0};        // base frame: shown as image +x at angle 0
  Eigen::Vector3d centre_mm{0, 0, 0};           // grasp centre in the base frame (projected)
  double w_min_mm = 0;                          // nominal opening range for W(j)
  double w_max_mm = 0;
  double band_mm = 10;
  std::vector<std::string> finger_links;  // optional override of the links that form the mask
  bool use_visual = false;                // meshes from <visual> instead of <collision>
  int declared_fingers = 0;               // `fingers` in the sidecar (0 = not given)
  // W(j) true to the geometry: the closing joints are solved for the measured gap (a monotone
  // search over the joints' range, core/gripper/check.h). False: the joints are interpolated
  // linearly between closed and open (`widths = "joints"`).
  bool measured_widths = true;
};

class UrdfGripper : public Gripper {
 public:
  // Parses the URDF, loads the meshes; throws xg::Error naming the file and the problem (bad XML,
  // unknown joint, missing mesh, no finger links).
  static std::shared_ptr<UrdfGripper> load(const UrdfSidecar& sidecar);

  int finger_count() const override { return finger_count_; }
  std::string kind() const override { return "urdf"; }
  double reach_m() const override { return reach_m_; }
  double max_speed_m() const override { return max_speed_m_; }
  void rasterize_fingers(double s, const FootprintGrid& grid,
                         std::vector<Bitmap>& out) const override;
  uint64_t content_hash() const override { return hash_; }

  const UrdfSidecar& sidecar() const { return sidecar_; }
  // Finger mesh vertices at opening s in the view frame (x, y in the palm plane, z = depth
  // along the approach from the centre), metres; 3 per triangle.
  std::vector<Eigen::Vector3f> finger_triangles(double s) const;
  // Finger index of each triangle of finger_triangles() (fingers are the separate pieces of the
  // fingertip band at full open; every finger link belongs to the piece it overlaps most).
  const std::vector<uint8_t>& triangle_fingers() const { return triangle_finger_; }
  // Joint values at opening s: the closing joints at drive(s) of their way from closed to open,
  // mimic joints followed.
  std::map<std::string, double> joint_values(double s) const;
  // Fraction of the joints' way from closed to open that gives the width W at opening s: the
  // measured gap is W when measured_widths, else drive(s) = s.
  double drive(double s) const;
  // The measured inner gap (mm) at drive values 0, 1/(n-1), ..., 1 (empty with "joints").
  const std::vector<double>& measured_gaps_mm() const { return gap_at_drive_mm_; }
  std::vector<std::string> finger_link_names() const;

  struct Impl;
  ~UrdfGripper() override;

 private:
  UrdfGripper() = default;
  UrdfSidecar sidecar_;
  std::unique_ptr<Impl> impl_;
  int finger_count_ = 0;
  std::vector<uint8_t> triangle_finger_;
  double reach_m_ = 0;
  double max_speed_m_ = 0;
  uint64_t hash_ = 0;
  std::vector<double> gap_at_drive_mm_;  // monotone non-decreasing, evenly spaced in drive
};

}  // namespace xg
