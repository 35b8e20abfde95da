#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "core/common/error.h"
#include "tests/test_util.h"
#include "viz/tsne.h"

namespace xg::viz {

namespace {

// A reproducible uniform number in [0, 1) from a counter (no std distribution, so the same data
// on every platform).
double hash_uniform(uint64_t k) {
  k += 0x9e3779b97f4a7c15ULL;
  k = (k ^ (k >> 30)) * 0xbf58476d1ce4e5b9ULL;
  k = (k ^ (k >> 27)) * 0x94d049bb133111ebULL;
  return double((k ^ (k >> 31)) >> 11) * 0x1.0p-53;
}

// `clusters` Gaussian blobs of `per` points in `dim` dimensions: centres 12 units apart on the
// axes, unit noise (sum of uniforms). label[i] is the blob of row i.
TsnePoints blobs(int clusters, int per, int dim, std::vector<int>& label) {
  TsnePoints x(clusters * per, dim);
  label.clear();
  uint64_t k = 0;
  for (int c = 0; c < clusters; ++c)
    for (int p = 0; p < per; ++p) {
      const int row = c * per + p;
      for (int d = 0; d < dim; ++d) {
        double noise = 0;
        for (int s = 0; s < 4; ++s) noise += hash_uniform(k++) - 0.5;
        x(row, d) = float((d == c ? 12.0 : 0.0) + noise * std::sqrt(3.0));
      }
      label.push_back(c);
    }
  return x;
}

// Share of the `k` nearest neighbours (in the embedding) that have the point's own label.
double knn_purity(const Eigen::MatrixXd& y, const std::vector<int>& label, int k) {
  const int n = int(y.rows());
  int same = 0;
  for (int i = 0; i < n; ++i) {
    std::vector<std::pair<double, int>> d;
    for (int j = 0; j < n; ++j)
      if (j != i) d.push_back({(y.row(i) - y.row(j)).squaredNorm(), j});
    std::partial_sort(d.begin(), d.begin() + k, d.end());
    for (int t = 0; t < k; ++t) same += label[size_t(d[size_t(t)].second)] == label[size_t(i)];
  }
  return double(same) / (double(n) * k);
}

std::string error_of(const TsnePoints& x, const TsneOptions& o) {
  try {
    tsne(x, o);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(Tsne, SeparatedClustersStaySeparatedIn2D) {
  std::vector<int> label;
  const TsnePoints x = blobs(4, 80, 32, label);
  TsneOptions o;
  o.perplexity = 20;
  o.iterations = 600;
  const TsneResult r = tsne(x, o);
  ASSERT_EQ(r.coords.rows(), 320);
  ASSERT_EQ(r.coords.cols(), 2);
  EXPECT_GE(knn_purity(r.coords, label, 10), 0.95);
  // Every cluster's centroid is farther from the others than the cluster's own spread.
  std::vector<Eigen::Vector2d> centre(4, Eigen::Vector2d::Zero());
  std::vector<double> spread(4, 0);
  for (int i = 0; i < 320; ++i)
    centre[size_t(label[size_t(i)])] += r.coords.row(i).transpose() / 80;
  for (int i = 0; i < 320; ++i)
    spread[size_t(label[size_t(i)])] =
        std::max(spread[size_t(label[size_t(i)])],
                 (r.coords.row(i).transpose() - centre[size_t(label[size_t(i)])]).norm());
  for (int a = 0; a < 4; ++a)
    for (int b = a + 1; b < 4; ++b)
      EXPECT_GT((centre[size_t(a)] - centre[size_t(b)]).norm(),
                std::max(spread[size_t(a)], spread[size_t(b)]))
          << "clusters " << a << " and " << b;
  // The layout is centred and the divergence is small for such easy data.
  EXPECT_LT(r.coords.colwise().mean().norm(), 1e-6);
  EXPECT_GT(r.kl, 0);
  EXPECT_LT(r.kl, 2.0);
}

TEST(Tsne, ThreeDimensionsHaveThreeColumnsAndKeepTheClusters) {
  std::vector<int> label;
  const TsnePoints x = blobs(3, 60, 16, label);
  TsneOptions o;
  o.dims = 3;
  o.perplexity = 15;
  o.iterations = 500;
  const TsneResult r = tsne(x, o);
  ASSERT_EQ(r.coords.rows(), 180);
  ASSERT_EQ(r.coords.cols(), 3);
  EXPECT_TRUE(r.coords.allFinite());
  // The third coordinate is used, not left at its tiny start values.
  const double z_span = r.coords.col(2).maxCoeff() - r.coords.col(2).minCoeff();
  const double x_span = r.coords.col(0).maxCoeff() - r.coords.col(0).minCoeff();
  EXPECT_GT(z_span, 0.1 * x_span);
  EXPECT_GE(knn_purity(r.coords, label, 10), 0.95);
}

TEST(Tsne, DeterministicForASeedAndAnyThreadCount) {
  std::vector<int> label;
  const TsnePoints x = blobs(3, 200, 8, label);  // enough points for the parallel code path
  TsneOptions o;
  o.perplexity = 10;
  o.iterations = 150;
  o.threads = 1;
  const Eigen::MatrixXd a = tsne(x, o).coords;
  o.threads = 2;
  const Eigen::MatrixXd b = tsne(x, o).coords;
  EXPECT_EQ(a, b);  // bitwise
  o.seed = 2;
  const Eigen::MatrixXd c = tsne(x, o).coords;
  EXPECT_GT((a - c).norm(), 1e-3);
}

TEST(Tsne, BarnesHutIsCloseToTheExactGradient) {
  std::vector<int> label;
  const TsnePoints x = blobs(3, 40, 8, label);
  TsneOptions o;
  o.perplexity = 10;
  o.iterations = 400;
  o.theta = 0;  // exact
  const TsneResult exact = tsne(x, o);
  o.theta = 0.5;
  const TsneResult bh = tsne(x, o);
  EXPECT_NEAR(bh.kl, exact.kl, 0.1 * exact.kl + 0.02);
  EXPECT_GE(knn_purity(exact.coords, label, 5), 0.95);
}

TEST(Tsne, IdenticalPointsDoNotHangOrProduceNaN) {
  TsnePoints x(60, 4);
  for (int r = 0; r < 60; ++r)
    for (int c = 0; c < 4; ++c) x(r, c) = r < 30 ? 1.0f : float(c);  // two groups of copies
  TsneOptions o;
  o.perplexity = 5;
  o.iterations = 200;
  const TsneResult r = tsne(x, o);
  EXPECT_TRUE(r.coords.allFinite());
}

TEST(Tsne, RejectsBadInputWithClearMessages) {
  TsneOptions o;  // perplexity 30
  TsnePoints few(12, 5);
  few.setRandom();
  EXPECT_EQ(error_of(few, o),
            "viz::tsne: 12 points are too few for perplexity 30 (need at least 92)");
  EXPECT_EQ(tsne_min_points(30), 92);
  TsnePoints ok(100, 5);
  ok.setRandom();
  TsnePoints bad = ok;
  bad(3, 2) = std::numeric_limits<float>::quiet_NaN();
  EXPECT_TRUE(test::contains(error_of(bad, o), "viz::tsne: value at row 3, column 2 is nan"))
      << error_of(bad, o);
  bad(3, 2) = std::numeric_limits<float>::infinity();
  EXPECT_TRUE(test::contains(error_of(bad, o), "row 3, column 2 is inf"));
  EXPECT_EQ(error_of(TsnePoints(0, 128), o), "viz::tsne: no points (the input is 0 x 128)");
  TsneOptions d4;
  d4.dims = 4;
  EXPECT_EQ(error_of(ok, d4), "viz::tsne: dims must be 2 or 3, got 4");
  TsneOptions p0;
  p0.perplexity = 0;
  EXPECT_EQ(error_of(ok, p0), "viz::tsne: perplexity must be >= 1, got 0");
  TsneOptions t;
  t.theta = -1;
  EXPECT_EQ(error_of(ok, t), "viz::tsne: theta must be >= 0, got -1");
  TsneOptions it;
  it.iterations = 0;
  EXPECT_EQ(error_of(ok, it), "viz::tsne: iterations must be >= 1, got 0");
}

TEST(Tsne, ProgressIsReportedAndCanInterrupt) {
  std::vector<int> label;
  const TsnePoints x = blobs(2, 30, 4, label);
  TsneOptions o;
  o.perplexity = 5;
  o.iterations = 95;
  std::vector<int> seen;
  o.progress = [&](int done, int total) {
    EXPECT_EQ(total, 95);
    seen.push_back(done);
  };
  tsne(x, o);
  ASSERT_EQ(seen.size(), 10u);
  EXPECT_EQ(seen.front(), 10);
  EXPECT_EQ(seen.back(), 95);
  o.progress = [](int done, int) {
    if (done >= 20) fail("stop");
  };
  EXPECT_THROW(tsne(x, o), Error);
}

}  // namespace xg::viz
