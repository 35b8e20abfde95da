#pragma once
// Scatter plots of embedded points (e.g. a t-SNE of AWP embeddings, viz/tsne.h), coloured by a
// class (feasible / infeasible) with a legend, or by a continuous value (q) with a colour bar.
//   2 columns: drawn with OpenCV, equal scale on both axes, ticks, axis labels.
//   3 columns: points as small shaded cubes rendered with OSMesa (OffscreenContext; 2x
//     supersampled up to 2048 x 2048), orthographic view from (azimuth, elevation), equal scale on
//     the three axes, the three back panes with grid lines, labelled axes with ticks; text added
//     with OpenCV. Points farther from the viewer are drawn paler (depth cue).
// Both return an 8-bit BGR image of width x height pixels with the title at the top and the
// legend or colour bar at the right.
#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <limits>
#include <string>
#include <vector>

namespace xg::viz {

struct ScatterOptions {
  std::string title;
  std::string x_label = "t-SNE 1", y_label = "t-SNE 2", z_label = "t-SNE 3";
  int width = 640, height = 480;  // pixels, at least 240 x 180
  int point_px = 3;               // marker radius (2D) or cube half size (3D), pixels, 1 .. 20

  // Colouring: `classes`, `values`, or neither (every point in the first palette colour).
  std::vector<int> classes;               // one per point, 0 .. K-1; higher ids drawn on top
                                          // (2D; in 3D the nearer point hides the farther)
  std::vector<std::string> class_names;   // legend text per class id (default "class k")
  std::vector<cv::Scalar> class_colours;  // BGR per class id (default: a 10-colour palette)
  std::vector<double> values;             // one per point: viridis colour map, colour bar;
                                          // higher values drawn on top
  std::string value_label = "value";      // colour bar caption
  double value_min = std::numeric_limits<double>::quiet_NaN();  // colour bar range; NaN: from
  double value_max = std::numeric_limits<double>::quiet_NaN();  // the values (out of range clamps)

  // 3D view, degrees: azimuth of the eye around the vertical (z) axis from the x axis, and
  // elevation above the x-y plane, in [-90, 90] (matplotlib's convention and defaults).
  double azimuth_deg = -60, elevation_deg = 30;
};

// The scatter image of the rows of `coords` (N x 2 or N x 3). When `pixels` is given it receives
// each point's centre in the image (x right, y down, pixels), e.g. to find a point in the picture.
// Throws xg::Error, naming viz::scatter and the bad value, for an image below 240 x 180, no
// points, a column count other than 2 or 3, a NaN or infinite coordinate or value, a class or
// value list whose length differs from the points, a class id without a colour or name, both
// classes and values, or an option out of range.
cv::Mat scatter(const Eigen::MatrixXd& coords, const ScatterOptions& options,
                std::vector<cv::Point2f>* pixels = nullptr);

// The default class colours (BGR), in class id order.
const std::vector<cv::Scalar>& scatter_palette();

// The viridis colour (BGR) of t in [0, 1] (clamped), as the value colouring uses it.
cv::Scalar viridis(double t);

}  // namespace xg::viz
