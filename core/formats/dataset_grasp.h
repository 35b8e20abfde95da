#pragma once
// Grasp rectangles from datasets (Jacquard, Cornell), mapped into a canonical Scene's pixels.
//
// Angle convention: the same as the atlas (core/gripper/atlas.h): angle_rad is the direction of the
// closing axis (the line the jaws move along), measured counter-clockwise *as seen in the image*
// from image +u (u right, v down). So the closing axis runs along (cos a, -sin a) in (u, v). These
// are parallel-jaw labels, symmetric under a half turn: angles are reported in (-pi/2, pi/2].
#include <Eigen/Core>

#include <array>

namespace xg {

struct DatasetGrasp {
  Eigen::Vector2d centre_px = Eigen::Vector2d::Zero();  // scene pixel (u, v)
  double angle_rad = 0;  // closing-axis direction, counter-clockwise as seen, (-pi/2, pi/2]
  double opening_m = 0;  // distance between the jaws along the closing axis, metres
  double jaw_m = 0;      // jaw (finger) size across the closing axis, metres
  // Rectangle corners in scene pixels; edges 0->1 and 3->2 run along the closing axis.
  std::array<Eigen::Vector2d, 4> corners_px{};
};

// Normalises an angle to (-pi/2, pi/2] (half-turn symmetry of parallel-jaw grasps).
double normalize_half_turn(double angle_rad);
// Corners (edges 0->1 and 3->2 along the closing axis) of the rectangle with this centre, angle
// (convention above), opening and jaw size, all in pixels.
std::array<Eigen::Vector2d, 4> grasp_corners(const Eigen::Vector2d& centre_px, double angle_rad,
                                             double opening_px, double jaw_px);
// A grasp from four corners in scene pixels (edge 0->1 along the closing axis, as Cornell files
// and GR-ConvNet read them): centre = mean, opening = |p1 - p0|, jaw = |p2 - p1|, times m_per_px.
DatasetGrasp grasp_from_corners(const std::array<Eigen::Vector2d, 4>& corners_px, double m_per_px);

}  // namespace xg
