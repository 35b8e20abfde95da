#include "core/formats/dataset_grasp.h"

#include <cmath>

namespace xg {

double normalize_half_turn(double a) {
  a = std::remainder(a, M_PI);  // [-pi/2, pi/2]
  if (a <= -M_PI / 2) a += M_PI;
  return a;
}

std::array<Eigen::Vector2d, 4> grasp_corners(const Eigen::Vector2d& c, double angle,
                                             double opening_px, double jaw_px) {
  const Eigen::Vector2d a(std::cos(angle), -std::sin(angle));   // closing axis in (u, v)
  const Eigen::Vector2d b(-std::sin(angle), -std::cos(angle));  // a turned 90 deg ccw as seen
  const Eigen::Vector2d ha = a * (opening_px / 2), hb = b * (jaw_px / 2);
  return {c - ha - hb, c + ha - hb, c + ha + hb, c - ha + hb};
}

DatasetGrasp grasp_from_corners(const std::array<Eigen::Vector2d, 4>& p, double m_per_px) {
  DatasetGrasp g;
  g.corners_px = p;
  g.centre_px = (p[0] + p[1] + p[2] + p[3]) / 4;
  const Eigen::Vector2d axis = p[1] - p[0];
  g.angle_rad = normalize_half_turn(std::atan2(-axis.y(), axis.x()));
  g.opening_m = axis.norm() * m_per_px;
  g.jaw_m = (p[2] - p[1]).norm() * m_per_px;
  return g;
}

}  // namespace xg
