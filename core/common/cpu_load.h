#pragma once
// How many cores other processes are using right now, so that inference can use only the cores
// that are free. LibTorch's OpenMP threads spin-wait for each other: with two threads on a
// 2-core machine and one core held by another process, a scene pass takes 2-30x as long as with
// one thread; with both cores free, two threads are faster. The predictor asks
// CoreMonitor::threads() before each pass.
//
// The load of others is measured from /proc/stat (time every core spent busy) minus this
// process's own CPU time, over the last window of at least `window_s`; until one window has
// passed it is taken as zero.
#include <chrono>
#include <cstdint>
#include <mutex>
#include <optional>
#include <string>

namespace xg {

// Busy and total time of all cores, in clock ticks, from the text of /proc/stat (its first,
// "cpu", line: user nice system idle iowait irq softirq steal ...). nullopt when it is not there.
struct CpuTimes {
  uint64_t busy = 0, total = 0;
};
std::optional<CpuTimes> parse_proc_stat(const std::string& text);

// Cores (fractional) others used between two samples: all cores' busy ticks minus this process's
// own CPU seconds, over the wall time; clamped to [0, cores].
double other_cores_between(const CpuTimes& a, const CpuTimes& b, double own_s, double wall_s,
                           double ticks_per_s, int cores);

// Threads to use: the cores not taken by others (rounded, since a core another process takes
// half the time still stalls a spinning thread half the time), at least 1, at most `cores`.
int threads_for_load(int cores, double other_cores);

class CoreMonitor {
 public:
  explicit CoreMonitor(double window_s = 0.2);
  // Cores (fractional) that other processes used over the last window; 0 until one has passed,
  // or where /proc/stat cannot be read.
  double other_cores();
  // threads_for_load(hardware cores, other_cores()).
  int threads();
  // The process-wide monitor (thread-safe).
  static CoreMonitor& shared();

 private:
  struct Sample {
    std::chrono::steady_clock::time_point wall;
    CpuTimes cpu;
    double own_s = 0;
  };
  std::optional<Sample> sample() const;
  double window_s_;
  int cores_;
  double ticks_per_s_;
  std::mutex mutex_;
  std::optional<Sample> start_;
  double last_ = 0;
};

}  // namespace xg
