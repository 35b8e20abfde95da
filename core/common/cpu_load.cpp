#include "core/common/cpu_load.h"

#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <thread>

namespace xg {

std::optional<CpuTimes> parse_proc_stat(const std::string& text) {
  std::istringstream in(text);
  std::string label;
  if (!(in >> label) || label != "cpu") return std::nullopt;
  // user nice system idle iowait irq softirq steal; guest times are already inside user/nice.
  uint64_t f[8] = {};
  int n = 0;
  while (n < 8 && in >> f[n]) ++n;
  if (n < 4) return std::nullopt;
  CpuTimes t;
  for (int k = 0; k < n; ++k) t.total += f[k];
  t.busy = t.total - f[3] - (n > 4 ? f[4] : 0);
  return t;
}

double other_cores_between(const CpuTimes& a, const CpuTimes& b, double own_s, double wall_s,
                           double ticks_per_s, int cores) {
  if (!(wall_s > 0) || !(ticks_per_s > 0) || b.busy < a.busy) return 0;
  const double busy_s = double(b.busy - a.busy) / ticks_per_s;
  return std::clamp((busy_s - own_s) / wall_s, 0.0, double(std::max(cores, 1)));
}

int threads_for_load(int cores, double other_cores) {
  if (cores < 1) return 1;
  if (!(other_cores > 0)) return cores;
  const int free = int(std::lround(double(cores) - other_cores));
  return std::clamp(free, 1, cores);
}

CoreMonitor::CoreMonitor(double window_s)
    : window_s_(window_s),
      cores_(int(std::max(1u, std::thread::hardware_concurrency()))),
      ticks_per_s_(double(std::max(1L, sysconf(_SC_CLK_TCK)))) {}

std::optional<CoreMonitor::Sample> CoreMonitor::sample() const {
  std::ifstream f("/proc/stat");
  std::string line;
  if (!f || !std::getline(f, line)) return std::nullopt;
  const auto cpu = parse_proc_stat(line);
  if (!cpu) return std::nullopt;
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return Sample{std::chrono::steady_clock::now(), *cpu,
                double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec)};
}

double CoreMonitor::other_cores() {
  std::lock_guard<std::mutex> lock(mutex_);
  // Inside the window the last reading stands: /proc/stat is read once per window, not per pass.
  if (start_ &&
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_->wall).count() <
          window_s_)
    return last_;
  const auto now = sample();
  if (!now) return 0;
  if (!start_) {
    start_ = now;
    return last_;
  }
  const double wall = std::chrono::duration<double>(now->wall - start_->wall).count();
  last_ = other_cores_between(start_->cpu, now->cpu, now->own_s - start_->own_s, wall, ticks_per_s_,
                              cores_);
  start_ = now;
  return last_;
}

int CoreMonitor::threads() {
  return threads_for_load(cores_, other_cores());
}

CoreMonitor& CoreMonitor::shared() {
  static CoreMonitor monitor;
  return monitor;
}

}  // namespace xg
