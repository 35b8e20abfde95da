#pragma once
// Soak: the C++ API's predictions in a loop for a while, over frames and grippers, with the
// process's resident memory, open files and latency percentiles at every report, and whether they
// stay put after the warm-up. The same loop as `xgrasp bench soak` (scripts/bench/soak.lua) and
// `bench/soak.py`; measured figures in docs/results/robot-loop/.
#include <functional>
#include <string>
#include <vector>

#include "xgrasp/xgrasp.h"

namespace xgrasp {

// Resident memory and open file descriptors of this process (Linux /proc; 0 where unreadable).
struct ProcessUsage {
  double resident_mb = 0;  // resident set, MiB
  int open_files = 0;      // file descriptors
};
ProcessUsage process_usage();

// One report: the process at that moment and the latencies of the interval since the last one
// (log-spaced bins 1 % wide, so percentiles are within 1 %).
struct SoakReport {
  double elapsed_s = 0;
  long long predictions = 0;  // since the start
  double resident_mb = 0;
  int open_files = 0;
  double p50_ms = 0, p90_ms = 0, p99_ms = 0, p999_ms = 0, max_ms = 0;
  bool warm = false;  // after the warm-up (counted in the verdict)
};

struct SoakOptions {
  double minutes = 1;
  double warmup_minutes = -1;  // < 0: a tenth of `minutes`, at most 1
  double report_s = 60;        // seconds between reports
  std::vector<std::string> grippers = {"wsg50", "robotiq_3f", "delto_dg4f"};
  int scenes = 8;             // synthetic test scenes (seeds 5001, 5002, ...) when frames is empty
  std::vector<Scene> frames;  // the scenes to predict on instead (camera frames, saved scenes)
  std::string method = "search";
  std::string model_dir;                             // empty: the method's shipped model
  std::function<void(const SoakReport&)> on_report;  // after each report (to print it)
};

// What the soak measured after the warm-up, against the targets: resident memory growth
// <= 2 MB per 10 000 predictions, no growth in open files, p99.9 <= 3 x the median.
struct SoakResult {
  std::vector<SoakReport> reports;
  long long predictions_after_warmup = 0;
  double resident_start_mb = 0, resident_end_mb = 0;
  double resident_growth_mb_per_10k = 0;
  int open_files_start = 0, open_files_end = 0;
  double median_ms = 0, p99_ms = 0, p999_ms = 0, max_ms = 0;
  bool memory_ok = false, files_ok = false, tail_ok = false;
  bool ok() const { return memory_ok && files_ok && tail_ok; }
};

// Predicts in a loop (frame after frame, each with every gripper; the whole predictor each time)
// for options.minutes; throws xgrasp::Error for bad options (minutes <= 0, a warm-up as long as
// the run, no gripper, an unknown gripper or method).
SoakResult soak(const SoakOptions& options = {});

}  // namespace xgrasp
