#include "viz/tsne.h"

#include <omp.h>

#include <Eigen/Dense>
#include <Eigen/SparseCore>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

#include "core/common/error.h"

namespace xg::viz {

namespace {

using Clock = std::chrono::steady_clock;

// Below this many points the parallel regions cost more than they save (their threads spin at
// every barrier, which hurts on a loaded machine), so smaller inputs run on one thread.
constexpr int kParallelMin = 512;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// ---- input affinities ----

// The k nearest neighbours of every row (squared Euclidean distance, ascending, ties by index):
// row i's are idx[i * k .. i * k + k). Blocked Gram matrices keep the memory at O(N * block).
void nearest_neighbours(const TsnePoints& points, int k, int threads, std::vector<int>& idx,
                        std::vector<double>& dist2) {
  const int n = int(points.rows());
  const Eigen::MatrixXd x = points.cast<double>();
  const Eigen::VectorXd norms = x.rowwise().squaredNorm();
  idx.assign(size_t(n) * k, 0);
  dist2.assign(size_t(n) * k, 0);
  constexpr int kBlock = 256;
  Eigen::MatrixXd gram;
  for (int b0 = 0; b0 < n; b0 += kBlock) {
    const int bn = std::min(kBlock, n - b0);
    gram.noalias() = x * x.middleRows(b0, bn).transpose();  // n x bn: column r is row b0 + r
#pragma omp parallel num_threads(threads) if (n >= kParallelMin)
    {
      std::vector<std::pair<double, int>> candidates(static_cast<size_t>(n - 1));
#pragma omp for schedule(static)
      for (int r = 0; r < bn; ++r) {
        const int i = b0 + r;
        const double* g = gram.col(r).data();
        size_t m = 0;
        for (int j = 0; j < n; ++j) {
          if (j == i) continue;
          candidates[m++] = {std::max(0.0, norms[i] + norms[j] - 2 * g[j]), j};
        }
        std::nth_element(candidates.begin(), candidates.begin() + (k - 1), candidates.end());
        std::sort(candidates.begin(), candidates.begin() + k);
        for (int t = 0; t < k; ++t) {
          idx[size_t(i) * k + t] = candidates[size_t(t)].second;
          dist2[size_t(i) * k + t] = candidates[size_t(t)].first;
        }
      }
    }
  }
}

// Conditional probabilities p(j | i) over the neighbours (in place of dist2): a Gaussian whose
// precision beta a binary search sets so that the entropy is log(perplexity).
void calibrate(std::vector<double>& dist2_to_p, int n, int k, double perplexity, int threads) {
  const double target = std::log(perplexity);
#pragma omp parallel for num_threads(threads) schedule(static) if (n >= kParallelMin)
  for (int i = 0; i < n; ++i) {
    double* d = dist2_to_p.data() + size_t(i) * k;
    const double d0 = d[0];  // nearest (sorted): shifting by it keeps exp() in range
    std::vector<double> p(static_cast<size_t>(k));
    double beta = 1, lo = 0, hi = std::numeric_limits<double>::infinity();
    for (int step = 0; step < 200; ++step) {
      double sum = 0, weighted = 0;
      for (int t = 0; t < k; ++t) {
        p[size_t(t)] = std::exp(-beta * (d[t] - d0));
        sum += p[size_t(t)];
        weighted += p[size_t(t)] * (d[t] - d0);
      }
      const double entropy = std::log(sum) + beta * weighted / sum;
      for (int t = 0; t < k; ++t) p[size_t(t)] /= sum;
      const double gap = entropy - target;
      if (std::abs(gap) < 1e-5) break;
      if (gap > 0) {  // too flat: sharpen
        lo = beta;
        beta = std::isinf(hi) ? beta * 2 : (beta + hi) / 2;
      } else {
        hi = beta;
        beta = (beta + lo) / 2;
      }
    }
    std::copy(p.begin(), p.end(), d);
  }
}

// Symmetric joint probabilities P = (P_cond + P_cond^T) / sum, compressed row-major.
Eigen::SparseMatrix<double, Eigen::RowMajor> joint_probabilities(const std::vector<int>& idx,
                                                                 const std::vector<double>& p,
                                                                 int n, int k) {
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(size_t(n) * k * 2);
  for (int i = 0; i < n; ++i)
    for (int t = 0; t < k; ++t) {
      const size_t e = size_t(i) * k + t;
      triplets.emplace_back(i, idx[e], p[e]);
      triplets.emplace_back(idx[e], i, p[e]);
    }
  Eigen::SparseMatrix<double, Eigen::RowMajor> joint(n, n);
  joint.setFromTriplets(triplets.begin(), triplets.end());  // sums the two directions
  joint.makeCompressed();
  joint /= joint.sum();
  return joint;
}

// ---- Barnes–Hut tree over the output points ----

// A quadtree (Dim = 2) or octree (Dim = 3): cubic cells, each with its points' count and centre
// of mass. Identical points share a leaf (as do points that stay together below kMaxDepth).
template <int Dim>
class SpaceTree {
 public:
  static constexpr int kChildren = 1 << Dim;
  static constexpr int kMaxDepth = 48;

  void build(const std::vector<double>& y, int n) {
    nodes_.clear();
    centres_.clear();
    nodes_.reserve(size_t(n) * 2 + 1);
    centres_.reserve(size_t(n) * 2 + 1);
    std::array<double, Dim> lo, hi, centre;
    lo.fill(std::numeric_limits<double>::infinity());
    hi.fill(-std::numeric_limits<double>::infinity());
    for (int i = 0; i < n; ++i)
      for (int d = 0; d < Dim; ++d) {
        lo[size_t(d)] = std::min(lo[size_t(d)], y[size_t(i) * Dim + d]);
        hi[size_t(d)] = std::max(hi[size_t(d)], y[size_t(i) * Dim + d]);
      }
    double half = 0;
    for (int d = 0; d < Dim; ++d) {
      centre[size_t(d)] = (lo[size_t(d)] + hi[size_t(d)]) / 2;
      half = std::max(half, (hi[size_t(d)] - lo[size_t(d)]) / 2);
    }
    add_node(centre, half * (1 + 1e-9) + 1e-12);
    for (int i = 0; i < n; ++i) insert(&y[size_t(i) * Dim]);
  }

  // Repulsion on point p: adds sum m q^2 (p - c) to `force` and returns sum m q, over cells of
  // mass m and centre c, q = 1 / (1 + |p - c|^2); p's own contribution is left out.
  double repulse(const double* p, double theta2, double* force) const {
    double z = 0;
    int stack[kMaxDepth * kChildren + kChildren];
    int top = 0;
    stack[top++] = 0;
    while (top > 0) {
      const Node& nd = nodes_[size_t(stack[--top])];
      std::array<double, Dim> diff;
      double d2 = 0;
      for (int d = 0; d < Dim; ++d) {
        diff[size_t(d)] = p[d] - nd.com[size_t(d)];
        d2 += diff[size_t(d)] * diff[size_t(d)];
      }
      if (nd.first_child < 0 || nd.width2 < theta2 * d2) {
        // A leaf at distance 0 holds p itself (identical points always share a leaf).
        const double mass = nd.count - (nd.first_child < 0 && d2 == 0 ? 1 : 0);
        if (mass <= 0) continue;
        const double q = 1 / (1 + d2);
        z += mass * q;
        const double f = mass * q * q;
        for (int d = 0; d < Dim; ++d) force[d] += f * diff[size_t(d)];
      } else {
        for (int c = 0; c < kChildren; ++c)
          if (nodes_[size_t(nd.first_child + c)].count > 0) stack[top++] = nd.first_child + c;
      }
    }
    return z;
  }

 private:
  // What the walk reads, kept small; the cell centres (for building) live apart in centres_.
  struct Node {
    std::array<double, Dim> com{};
    double width2 = 0;  // squared cell width
    int count = 0;
    int first_child = -1;  // children first_child .. first_child + kChildren - 1
  };

  void add_node(const std::array<double, Dim>& centre, double half) {
    Node nd;
    nd.width2 = 4 * half * half;
    nodes_.push_back(nd);
    centres_.push_back({centre, half});
  }

  int child_of(size_t node, const double* p) const {
    int c = 0;
    for (int d = 0; d < Dim; ++d)
      if (p[d] >= centres_[node].first[size_t(d)]) c |= 1 << d;
    return nodes_[node].first_child + c;
  }

  void add_mass(Node& nd, const double* p) {
    const double c = nd.count;
    for (int d = 0; d < Dim; ++d) nd.com[size_t(d)] = (nd.com[size_t(d)] * c + p[d]) / (c + 1);
    ++nd.count;
  }

  void insert(const double* p) {
    size_t node = 0;
    for (int depth = 0;; ++depth) {
      if (nodes_[node].first_child < 0) {
        Node& nd = nodes_[node];
        if (nd.count == 0) {
          add_mass(nd, p);
          return;
        }
        bool same = true;
        for (int d = 0; d < Dim; ++d) same = same && nd.com[size_t(d)] == p[d];
        if (same || depth >= kMaxDepth) {
          add_mass(nd, p);
          return;
        }
        // Split: the points already here (all at com) move to their child.
        const Node old = nd;
        const auto [centre, half] = centres_[node];
        const int first = int(nodes_.size());
        for (int c = 0; c < kChildren; ++c) {
          std::array<double, Dim> cc;
          for (int d = 0; d < Dim; ++d)
            cc[size_t(d)] = centre[size_t(d)] + ((c >> d) & 1 ? 1 : -1) * half / 2;
          add_node(cc, half / 2);
        }
        nodes_[node].first_child = first;  // add_node may have moved the nodes
        Node& moved = nodes_[size_t(child_of(node, old.com.data()))];
        moved.com = old.com;
        moved.count = old.count;
      }
      add_mass(nodes_[node], p);
      node = size_t(child_of(node, p));
    }
  }

  std::vector<Node> nodes_;
  std::vector<std::pair<std::array<double, Dim>, double>> centres_;  // per node: centre, half
};

// ---- optimisation ----

uint64_t splitmix64(uint64_t& state) {
  uint64_t z = (state += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

// Standard normal numbers from the seed alone (Box–Muller over splitmix64), the same on every
// platform, unlike std::normal_distribution.
std::vector<double> gaussian_start(size_t count, uint64_t seed, double sigma) {
  std::vector<double> out(count);
  uint64_t state = seed;
  for (size_t k = 0; k < count; k += 2) {
    const double u1 = (double(splitmix64(state) >> 11) + 1) * 0x1.0p-53;  // (0, 1]
    const double u2 = double(splitmix64(state) >> 11) * 0x1.0p-53;
    const double r = std::sqrt(-2 * std::log(u1)), a = 2 * M_PI * u2;
    out[k] = sigma * r * std::cos(a);
    if (k + 1 < count) out[k + 1] = sigma * r * std::sin(a);
  }
  return out;
}

template <int Dim>
TsneResult optimise(const Eigen::SparseMatrix<double, Eigen::RowMajor>& joint, const TsneOptions& o,
                    int threads) {
  const int n = int(joint.rows());
  const int* row_start = joint.outerIndexPtr();
  const int* col = joint.innerIndexPtr();
  const double* val = joint.valuePtr();
  const double lr = o.learning_rate > 0 ? o.learning_rate : std::max(n / o.exaggeration / 4, 50.0);
  const double theta2 = o.theta * o.theta;

  std::vector<double> y = gaussian_start(size_t(n) * Dim, o.seed, 1e-4);
  std::vector<double> update(y.size(), 0), gains(y.size(), 1), grad(y.size());
  std::vector<double> repulsion(y.size()), attraction(y.size()), z_part(static_cast<size_t>(n));
  SpaceTree<Dim> tree;

  // Forces of the current layout, one parallel pass (one barrier per step): the repulsion (BH,
  // unnormalised) and the attraction sum_j p_ij q_ij (y_i - y_j) of each point. Returns Z.
  auto forces = [&] {
    tree.build(y, n);
#pragma omp parallel for num_threads(threads) schedule(dynamic, 64) if (n >= kParallelMin)
    for (int i = 0; i < n; ++i) {
      const double* yi = &y[size_t(i) * Dim];
      double* rep = &repulsion[size_t(i) * Dim];
      double* att = &attraction[size_t(i) * Dim];
      for (int d = 0; d < Dim; ++d) rep[d] = att[d] = 0;
      z_part[size_t(i)] = tree.repulse(yi, theta2, rep);
      for (int e = row_start[i]; e < row_start[i + 1]; ++e) {
        const double* yj = &y[size_t(col[e]) * Dim];
        double diff[Dim], d2 = 0;
        for (int d = 0; d < Dim; ++d) {
          diff[d] = yi[d] - yj[d];
          d2 += diff[d] * diff[d];
        }
        const double f = val[e] / (1 + d2);
        for (int d = 0; d < Dim; ++d) att[d] += f * diff[d];
      }
    }
    double z = 0;
    for (double v : z_part) z += v;  // fixed order: the same for any thread count
    return std::max(z, std::numeric_limits<double>::min());
  };

  for (int it = 0; it < o.iterations; ++it) {
    const bool early = it < o.exaggeration_iterations;
    const double exaggeration = early ? o.exaggeration : 1;
    const double momentum = early ? 0.5 : 0.8;
    const double z = forces();
    for (size_t c = 0; c < y.size(); ++c)
      grad[c] = 4 * (exaggeration * attraction[c] - repulsion[c] / z);
    for (size_t c = 0; c < y.size(); ++c) {
      const bool same_sign = (grad[c] > 0) == (update[c] > 0);
      gains[c] = std::max(same_sign ? gains[c] * 0.8 : gains[c] + 0.2, 0.01);
      update[c] = momentum * update[c] - lr * gains[c] * grad[c];
      y[c] += update[c];
    }
    double mean[Dim] = {};
    for (int i = 0; i < n; ++i)
      for (int d = 0; d < Dim; ++d) mean[d] += y[size_t(i) * Dim + d];
    for (int i = 0; i < n; ++i)
      for (int d = 0; d < Dim; ++d) y[size_t(i) * Dim + d] -= mean[d] / n;
    if (o.progress && ((it + 1) % 10 == 0 || it + 1 == o.iterations))
      o.progress(it + 1, o.iterations);
  }

  // KL(P || Q) of the final layout, Q_ij = q_ij / Z.
  const double z = forces();
  double kl = 0;
  for (int i = 0; i < n; ++i)
    for (int e = row_start[i]; e < row_start[i + 1]; ++e) {
      if (val[e] <= 0) continue;
      double d2 = 0;
      for (int d = 0; d < Dim; ++d) {
        const double diff = y[size_t(i) * Dim + d] - y[size_t(col[e]) * Dim + d];
        d2 += diff * diff;
      }
      kl += val[e] * std::log(val[e] / (1 / (1 + d2) / z));
    }

  TsneResult r;
  r.coords.resize(n, Dim);
  for (int i = 0; i < n; ++i)
    for (int d = 0; d < Dim; ++d) r.coords(i, d) = y[size_t(i) * Dim + d];
  r.kl = kl;
  return r;
}

}  // namespace

int tsne_min_points(double perplexity) {
  return int(std::floor(3 * perplexity + 1)) + 1;
}

TsneResult tsne(const TsnePoints& points, const TsneOptions& o) {
  const int n = int(points.rows()), dim = int(points.cols());
  if (n == 0 || dim == 0) fail("viz::tsne: no points (the input is ", n, " x ", dim, ")");
  if (o.dims != 2 && o.dims != 3) fail("viz::tsne: dims must be 2 or 3, got ", o.dims);
  if (!(o.perplexity >= 1) || !std::isfinite(o.perplexity))
    fail("viz::tsne: perplexity must be >= 1, got ", o.perplexity);
  if (!(o.theta >= 0) || !std::isfinite(o.theta))
    fail("viz::tsne: theta must be >= 0, got ", o.theta);
  if (o.iterations < 1) fail("viz::tsne: iterations must be >= 1, got ", o.iterations);
  if (!(o.learning_rate >= 0) || !std::isfinite(o.learning_rate))
    fail("viz::tsne: learning_rate must be > 0 (or 0 for automatic), got ", o.learning_rate);
  if (!(o.exaggeration >= 1) || !std::isfinite(o.exaggeration))
    fail("viz::tsne: exaggeration must be >= 1, got ", o.exaggeration);
  if (o.exaggeration_iterations < 0)
    fail("viz::tsne: exaggeration_iterations must be >= 0, got ", o.exaggeration_iterations);
  if (o.threads < 0) fail("viz::tsne: threads must be >= 0, got ", o.threads);
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < dim; ++c)
      if (!std::isfinite(points(r, c)))
        fail("viz::tsne: value at row ", r, ", column ", c, " is ", points(r, c),
             " (t-SNE needs finite values)");
  const int need = tsne_min_points(o.perplexity);
  if (n < need)
    fail("viz::tsne: ", n, " points are too few for perplexity ", o.perplexity, " (need at least ",
         need, ")");

  const int threads = o.threads > 0 ? o.threads : omp_get_max_threads();
  const int k = std::min(n - 1, int(std::floor(3 * o.perplexity)));
  const auto t0 = Clock::now();
  std::vector<int> idx;
  std::vector<double> p;
  nearest_neighbours(points, k, threads, idx, p);
  calibrate(p, n, k, o.perplexity, threads);
  const auto joint = joint_probabilities(idx, p, n, k);
  const double seconds_affinities = seconds_since(t0);
  const auto t1 = Clock::now();
  TsneResult r = o.dims == 2 ? optimise<2>(joint, o, threads) : optimise<3>(joint, o, threads);
  r.seconds_affinities = seconds_affinities;
  r.seconds_optimise = seconds_since(t1);
  return r;
}

}  // namespace xg::viz
