// The cost of data-parallel training's communication on this machine (docs/cluster.md): ring
// all-reduce over LibTorch's Gloo process group between local ranks on 127.0.0.1, for buffer
// sizes from 4 kB to 16 MB (the scene network's gradients are 0.92 MB), and the α (latency) and
// β (seconds per byte) of a least-squares fit t = α + β n to the medians.
//   xg_bench_allreduce [--ranks N] [--repeats R]
// Without WORLD_SIZE in the environment it starts N ranks of itself (default 2) and rank 0 prints
// the table.
#include <torch/torch.h>

#include <unistd.h>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "core/common/error.h"
#include "core/common/launch_env.h"
#include "core/common/local_ranks.h"
#include "core/model/distributed.h"

int main(int argc, char** argv) {
  try {
    int ranks = 2, repeats = 30;
    for (int k = 1; k + 1 < argc; k += 2) {
      const std::string a = argv[k];
      if (a == "--ranks")
        ranks = std::atoi(argv[k + 1]);
      else if (a == "--repeats")
        repeats = std::max(3, std::atoi(argv[k + 1]));
      else
        xg::fail("xg_bench_allreduce: unknown option '", a, "'");
    }
    auto env = xg::ranks_from_environment();
    if (!env) {
      char exe[4096];
      const ssize_t n = readlink("/proc/self/exe", exe, sizeof exe - 1);
      if (n <= 0) xg::fail("xg_bench_allreduce: cannot find this executable");
      exe[n] = 0;
      const auto report =
          xg::run_local_ranks(exe, std::vector<std::string>(argv + 1, argv + argc), ranks);
      if (report.exit_code)
        std::fprintf(stderr, "xg_bench_allreduce: %s\n", report.summary.c_str());
      return report.exit_code;
    }
    torch::set_num_threads(1);
    xg::DataParallelOptions o;
    o.ranks = *env;
    xg::DataParallel group(o);
    std::vector<double> bytes_list, medians;
    if (group.rank() == 0)
      std::printf(
          "all-reduce (sum, float32) over %d ranks on %s, median of %d after a barrier\n"
          "%12s %12s %14s\n",
          group.world_size(), env->master_addr.c_str(), repeats, "bytes", "ms", "GB/s (algo)");
    for (int64_t floats : {1 << 10, 1 << 12, 1 << 14, 1 << 16, 230675, 1 << 18, 1 << 20, 1 << 22}) {
      auto t = torch::ones({floats});
      std::vector<double> times;
      for (int r = 0; r < repeats; ++r) {
        group.barrier();
        const auto t0 = std::chrono::steady_clock::now();
        group.all_reduce_sum({t});
        times.push_back(
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
      }
      std::sort(times.begin(), times.end());
      const double med = times[times.size() / 2];
      const double bytes = double(floats) * 4;
      bytes_list.push_back(bytes);
      medians.push_back(med);
      if (group.rank() == 0)
        std::printf("%12.0f %12.3f %14.2f\n", bytes, med * 1e3, bytes / med / 1e9);
    }
    // t = alpha + beta * n by least squares.
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    const double m = double(bytes_list.size());
    for (size_t k = 0; k < bytes_list.size(); ++k) {
      sx += bytes_list[k];
      sy += medians[k];
      sxx += bytes_list[k] * bytes_list[k];
      sxy += bytes_list[k] * medians[k];
    }
    const double beta = (m * sxy - sx * sy) / (m * sxx - sx * sx), alpha = (sy - beta * sx) / m;
    if (group.rank() == 0)
      std::printf("fit t = alpha + beta * bytes: alpha %.1f us, beta %.3f ns/byte (%.2f GB/s)\n",
                  alpha * 1e6, beta * 1e9, 1 / beta / 1e9);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
}
