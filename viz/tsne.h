#pragma once
// Barnes–Hut t-SNE (van der Maaten 2014) with Eigen: embeds N points of dimension D (e.g. the
// 864 x 128 AWP embeddings of several grasp points) into 2 or 3 dimensions for scatter plots.
//
// - Input affinities: for each point the exact k = floor(3 * perplexity) nearest neighbours
//   (squared Euclidean distance, blocked matrix products; O(N^2 D), a few seconds for N = 10^4,
//   D = 128), and a Gaussian whose bandwidth a binary search sets so that the conditional
//   distribution has the requested perplexity. P is symmetrised and normalised to sum 1.
// - Output: Student-t similarities; the repulsive forces are approximated with a quadtree (2D)
//   or octree (3D) whose cells act as one body when cell width / distance < theta (theta = 0
//   gives the exact O(N^2) gradient). Early exaggeration, momentum and per-coordinate gains as in
//   the paper's reference implementation.
// - Deterministic for a seed: the start layout comes from the seed alone, and every parallel sum
//   is reduced in a fixed order, so the result does not depend on the number of threads.
//
// The coordinates have no unit: only distances between points mean something.
#include <Eigen/Core>

#include <cstdint>
#include <functional>

namespace xg::viz {

// Row-major input: one point per row.
using TsnePoints = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

struct TsneOptions {
  int dims = 2;              // output dimension: 2 or 3
  double perplexity = 30;    // effective number of neighbours, >= 1; N must be > 3 * perplexity + 1
  double theta = 0.5;        // Barnes–Hut accuracy, >= 0 (0 = exact gradient, slow)
  int iterations = 1000;     // gradient steps, >= 1
  double learning_rate = 0;  // step size, > 0; 0 = automatic: max(N / exaggeration / 4, 50)
  double exaggeration = 12;  // early exaggeration factor of P, >= 1
  int exaggeration_iterations = 250;  // steps with exaggeration and momentum 0.5 (then 0.8)
  uint64_t seed = 1;                  // start layout: Gaussian with standard deviation 1e-4
  int threads = 0;                    // OpenMP threads, 0 = the OpenMP default
  // Called every 10 iterations and at the end with (iterations done, total). An exception it
  // throws ends the run and propagates (how a Lua caller interrupts).
  std::function<void(int done, int total)> progress;
};

struct TsneResult {
  Eigen::MatrixXd coords;  // N x dims, centred on the origin
  double kl = 0;           // KL(P || Q) at the end (Q from the same Barnes–Hut approximation)
  double seconds_affinities = 0, seconds_optimise = 0;  // wall time of the two stages
};

// The smallest number of points t-SNE accepts for a perplexity: floor(3 * perplexity + 1) + 1.
int tsne_min_points(double perplexity);

// Embeds the rows of `points`. Throws xg::Error, naming viz::tsne and the bad value, for an
// empty input, a NaN or infinite value (with its row and column), too few points for the
// perplexity (with N and the minimum), or an option out of range.
TsneResult tsne(const TsnePoints& points, const TsneOptions& options);

}  // namespace xg::viz
