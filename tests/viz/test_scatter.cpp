// Scatter images of embeddings (2D OpenCV, 3D OSMesa): pixel truths that follow from the
// coordinates and colours, error paths, and golden images.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>

#include "core/common/error.h"
#include "tests/test_util.h"
#include "tests/viz/golden.h"
#include "viz/scatter.h"

namespace xg::viz {

namespace {

double hash_uniform(uint64_t k) {
  k += 0x9e3779b97f4a7c15ULL;
  k = (k ^ (k >> 30)) * 0xbf58476d1ce4e5b9ULL;
  k = (k ^ (k >> 27)) * 0x94d049bb133111ebULL;
  return double((k ^ (k >> 31)) >> 11) * 0x1.0p-53;
}

// Three blobs in `dims` dimensions (reproducible), class = blob % 2, value = distance-like ramp.
Eigen::MatrixXd blobs(int dims, std::vector<int>& classes, std::vector<double>& values) {
  const int per = 60;
  Eigen::MatrixXd x(3 * per, dims);
  classes.clear();
  values.clear();
  uint64_t k = 0;
  for (int c = 0; c < 3; ++c)
    for (int p = 0; p < per; ++p) {
      for (int d = 0; d < dims; ++d)
        x(c * per + p, d) = 10.0 * std::cos(2.1 * c + d) + 4 * (hash_uniform(k++) - 0.5);
      classes.push_back(c % 2);
      values.push_back(double(p) / (per - 1));
    }
  return x;
}

bool near_colour(cv::Vec3b p, cv::Scalar c, int tol) {
  return std::abs(p[0] - c[0]) <= tol && std::abs(p[1] - c[1]) <= tol &&
         std::abs(p[2] - c[2]) <= tol;
}

int count_colour(const cv::Mat& img, cv::Scalar c, int tol = 8) {
  int n = 0;
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) n += near_colour(img.at<cv::Vec3b>(y, x), c, tol);
  return n;
}

int dark_pixels(const cv::Mat& img) {
  int n = 0;
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) {
      const cv::Vec3b p = img.at<cv::Vec3b>(y, x);
      n += p[0] < 90 && p[1] < 90 && p[2] < 90;
    }
  return n;
}

// Pixels in a (2r+1)^2 window at `at` where red clearly dominates (or blue, when `blue`).
int tinted(const cv::Mat& img, cv::Point2f at, int r, bool blue) {
  int n = 0;
  for (int dy = -r; dy <= r; ++dy)
    for (int dx = -r; dx <= r; ++dx) {
      const int x = int(std::lround(at.x)) + dx, y = int(std::lround(at.y)) + dy;
      if (x < 0 || y < 0 || x >= img.cols || y >= img.rows) continue;
      const cv::Vec3b p = img.at<cv::Vec3b>(y, x);
      n += blue ? p[0] > p[2] + 60 : p[2] > p[0] + 60;
    }
  return n;
}

std::string error_of(const Eigen::MatrixXd& xy, const ScatterOptions& o) {
  try {
    scatter(xy, o);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

const cv::Scalar kRed(40, 39, 214), kBlue(180, 119, 31);

}  // namespace

TEST(Scatter2D, EachPointIsItsColourWhereItsCoordinatesSay) {
  Eigen::MatrixXd xy(4, 2);
  xy << 0, 0, 10, 0, 0, 10, 10, 10;
  ScatterOptions o;
  o.classes = {0, 1, 1, 0};
  o.class_names = {"infeasible", "feasible"};
  o.class_colours = {kBlue, kRed};
  o.point_px = 4;
  std::vector<cv::Point2f> px;
  const cv::Mat img = scatter(xy, o, &px);
  ASSERT_EQ(img.size(), cv::Size(640, 480));
  ASSERT_EQ(img.type(), CV_8UC3);
  ASSERT_EQ(px.size(), 4u);
  for (int k = 0; k < 4; ++k) {
    const cv::Vec3b c = img.at<cv::Vec3b>(int(std::lround(px[k].y)), int(std::lround(px[k].x)));
    EXPECT_TRUE(near_colour(c, o.class_colours[size_t(o.classes[size_t(k)])], 2))
        << "point " << k << " at " << px[k] << " is " << c;
  }
  // x grows to the right, y upwards, and both axes have the same scale.
  EXPECT_GT(px[1].x, px[0].x + 100);
  EXPECT_NEAR(px[1].y, px[0].y, 0.5);
  EXPECT_LT(px[2].y, px[0].y - 100);
  EXPECT_NEAR(px[1].x - px[0].x, px[0].y - px[2].y, 1.0);
  // The legend at the right shows both colours and their names (dark text pixels).
  const cv::Rect legend(int(std::max(px[1].x, px[3].x)) + 20, 30, 0, 80);
  const cv::Mat key = img(cv::Rect(legend.x, legend.y, img.cols - legend.x, legend.height));
  EXPECT_GT(count_colour(key, kRed, 2), 40);
  EXPECT_GT(count_colour(key, kBlue, 2), 40);
  EXPECT_GT(dark_pixels(key), 100);
  // The title is written.
  ScatterOptions titled = o;
  titled.title = "AWP embeddings";
  const cv::Mat with_title = scatter(xy, titled);
  EXPECT_GT(dark_pixels(with_title(cv::Rect(0, 0, 300, 34))),
            dark_pixels(img(cv::Rect(0, 0, 300, 34))) + 100);
}

TEST(Scatter2D, ValuesUseTheColourMapAndDrawAColourBar) {
  Eigen::MatrixXd xy(3, 2);
  xy << 0, 0, 1, 1, 2, 0;
  ScatterOptions o;
  o.values = {0.0, 0.5, 1.0};
  o.value_label = "q";
  std::vector<cv::Point2f> px;
  const cv::Mat img = scatter(xy, o, &px);
  for (int k = 0; k < 3; ++k) {
    const cv::Vec3b c = img.at<cv::Vec3b>(int(std::lround(px[k].y)), int(std::lround(px[k].x)));
    EXPECT_TRUE(near_colour(c, viridis(o.values[size_t(k)]), 2)) << "point " << k << ": " << c;
  }
  // The bar at the right holds the two ends of the map; low values (dark purple) at the bottom.
  const cv::Mat bar = img(cv::Rect(px[2].x + 20, 30, img.cols - int(px[2].x) - 20, img.rows - 40));
  EXPECT_GT(count_colour(bar, viridis(0), 3), 10);
  EXPECT_GT(count_colour(bar, viridis(1), 3), 10);
  int y_low = -1, y_high = -1;
  for (int y = 0; y < bar.rows; ++y)
    for (int x = 0; x < bar.cols; ++x) {
      if (near_colour(bar.at<cv::Vec3b>(y, x), viridis(0), 3)) y_low = y;
      if (y_high < 0 && near_colour(bar.at<cv::Vec3b>(y, x), viridis(1), 3)) y_high = y;
    }
  EXPECT_GT(y_low, y_high + 100);
  // A fixed range: values outside it clamp to the ends.
  o.value_min = 0.5;
  o.value_max = 0.6;
  const cv::Mat clamped = scatter(xy, o, &px);
  EXPECT_TRUE(near_colour(
      clamped.at<cv::Vec3b>(int(std::lround(px[0].y)), int(std::lround(px[0].x))), viridis(0), 2));
  EXPECT_TRUE(near_colour(
      clamped.at<cv::Vec3b>(int(std::lround(px[2].y)), int(std::lround(px[2].x))), viridis(1), 2));
}

TEST(Scatter2D, HigherClassesAreDrawnOnTop) {
  Eigen::MatrixXd xy(3, 2);
  xy << 0, 0, 0, 0, 5, 5;  // points 0 and 1 coincide
  ScatterOptions o;
  o.classes = {1, 0, 0};
  o.class_colours = {kBlue, kRed};
  std::vector<cv::Point2f> px;
  const cv::Mat img = scatter(xy, o, &px);
  EXPECT_TRUE(near_colour(img.at<cv::Vec3b>(int(std::lround(px[0].y)), int(std::lround(px[0].x))),
                          kRed, 2));
}

TEST(Scatter3D, PointsAppearAtTheirProjectionAndTheNearerOneHidesTheFarther) {
  // Eye on the +x axis (azimuth 0, elevation 0): (+4, 0, 0) hides (-4, 0, 0).
  Eigen::MatrixXd p(6, 3);
  p << 4, 0, 0, -4, 0, 0, 0, 4, 0, 0, -4, 0, 0, 0, 4, 0, 0, -4;
  ScatterOptions o;
  o.classes = {0, 1, 1, 1, 1, 1};
  o.class_colours = {kRed, kBlue};
  o.azimuth_deg = 0;
  o.elevation_deg = 0;
  o.point_px = 5;
  std::vector<cv::Point2f> px;
  const cv::Mat img = scatter(p, o, &px);
  ASSERT_EQ(img.size(), cv::Size(640, 480));
  EXPECT_NEAR(px[0].x, px[1].x, 0.5);
  EXPECT_NEAR(px[0].y, px[1].y, 0.5);
  EXPECT_GT(tinted(img, px[0], 2, false), 15);  // red wins at the shared spot
  EXPECT_EQ(tinted(img, px[0], 2, true), 0);
  // Seen from +x (looking towards -x, z up), +y is to the right.
  EXPECT_GT(px[2].x, px[3].x + 100);
  EXPECT_LT(px[4].y, px[5].y - 100);  // +z is up
  for (int k = 2; k < 6; ++k) EXPECT_GT(tinted(img, px[k], 3, true), 15) << "point " << k;
  // From the other side the blue point is in front.
  o.azimuth_deg = 180;
  const cv::Mat back = scatter(p, o, &px);
  EXPECT_GT(tinted(back, px[1], 2, true), 15);
  EXPECT_EQ(tinted(back, px[1], 2, false), 0);
  EXPECT_LT(px[2].x, px[3].x - 100);  // now +y is on the left
}

TEST(Scatter3D, TheViewAngleMovesThePointsAndTheLegendIsDrawn) {
  std::vector<int> classes;
  std::vector<double> values;
  const Eigen::MatrixXd p = blobs(3, classes, values);
  ScatterOptions o;
  o.classes = classes;
  o.class_names = {"infeasible", "feasible"};
  o.class_colours = {kBlue, kRed};
  std::vector<cv::Point2f> a, b;
  const cv::Mat img = scatter(p, o, &a);
  o.azimuth_deg = 30;
  o.elevation_deg = 60;
  scatter(p, o, &b);
  double moved = 0;
  for (size_t k = 0; k < a.size(); ++k) moved += cv::norm(a[k] - b[k]) / double(a.size());
  EXPECT_GT(moved, 20);
  int visible = 0;
  for (size_t k = 0; k < a.size(); ++k) visible += tinted(img, a[k], 1, classes[k] == 0) > 0;
  EXPECT_GT(visible, int(a.size()) * 8 / 10);  // most cubes show their colour where projected
  const cv::Mat key = img(cv::Rect(img.cols - 120, 36, 120, 70));
  EXPECT_GT(count_colour(key, kRed, 2), 40);
  EXPECT_GT(count_colour(key, kBlue, 2), 40);
  EXPECT_GT(dark_pixels(key), 100);
  // Large images render without supersampling, at the size asked for.
  o.width = 2600;
  o.height = 2100;
  std::vector<cv::Point2f> c;
  const cv::Mat large = scatter(p, o, &c);
  EXPECT_EQ(large.size(), cv::Size(2600, 2100));
  EXPECT_GT(tinted(large, c[0], 2, true), 5);
}

TEST(Scatter, GoldenImages) {
  std::vector<int> classes;
  std::vector<double> values;
  ScatterOptions o;
  o.class_names = {"infeasible", "feasible"};
  o.class_colours = {cv::Scalar(170, 170, 170), kRed};
  o.width = 480;
  o.height = 360;
  const Eigen::MatrixXd xy = blobs(2, classes, values);
  o.classes = classes;
  o.title = "t-SNE, by feasibility";
  test::expect_golden(scatter(xy, o), "tsne_scatter_2d_classes");
  const Eigen::MatrixXd xyz = blobs(3, classes, values);
  o.title = "t-SNE 3D, by feasibility";
  test::expect_golden(scatter(xyz, o), "tsne_scatter_3d_classes", 2.0, 0.01);
  o.classes.clear();
  o.values = values;
  o.value_label = "q";
  o.title = "t-SNE 3D, by q";
  o.azimuth_deg = 120;
  o.elevation_deg = 15;
  test::expect_golden(scatter(xyz, o), "tsne_scatter_3d_values", 2.0, 0.01);
  o.title = "t-SNE, by q";
  test::expect_golden(scatter(xy, o), "tsne_scatter_2d_values");
}

TEST(Scatter, RejectsBadInputNamingTheValue) {
  Eigen::MatrixXd xy(4, 2);
  xy << 0, 0, 1, 0, 0, 1, 1, 1;
  ScatterOptions o;
  o.width = 0;
  EXPECT_EQ(error_of(xy, o), "viz::scatter: the image must be at least 240 x 180, got 0 x 480");
  EXPECT_EQ(error_of(Eigen::MatrixXd(0, 2), {}), "viz::scatter: no points");
  EXPECT_EQ(error_of(Eigen::MatrixXd::Zero(3, 4), {}),
            "viz::scatter: coordinates must have 2 or 3 columns, got 4");
  ScatterOptions c;
  c.classes = {0, 1, 0};
  EXPECT_EQ(error_of(xy, c), "viz::scatter: 3 classes for 4 points");
  c.classes = {0, 1, 0, 12};
  EXPECT_TRUE(test::contains(error_of(xy, c), "viz::scatter: class 12 of point 3 has no colour"));
  c.classes = {0, 1, 0, 2};
  c.class_names = {"a", "b"};
  EXPECT_EQ(error_of(xy, c), "viz::scatter: 2 class names for class ids up to 2");
  ScatterOptions v;
  v.values = {0, 1, std::nan(""), 2};
  EXPECT_TRUE(test::contains(error_of(xy, v), "viz::scatter: value 2 is nan"));
  v.values = {0, 1};
  EXPECT_EQ(error_of(xy, v), "viz::scatter: 2 values for 4 points");
  v.values = {0, 1, 2, 3};
  v.classes = {0, 0, 0, 0};
  EXPECT_EQ(error_of(xy, v), "viz::scatter: give classes or values, not both");
  Eigen::MatrixXd nan_xy = xy;
  nan_xy(2, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(error_of(nan_xy, {}), "viz::scatter: coordinate (row 2, column 1) is nan");
  ScatterOptions e;
  e.elevation_deg = 100;
  EXPECT_EQ(error_of(Eigen::MatrixXd::Zero(4, 3), e),
            "viz::scatter: elevation_deg must be in [-90, 90], got 100");
  ScatterOptions r;
  r.point_px = 0;
  EXPECT_EQ(error_of(xy, r), "viz::scatter: point_px must be in [1, 20], got 0");
}

}  // namespace xg::viz
