// The soak loop of the C++ API (api/xgrasp/soak.h), over the public API alone.
#include "xgrasp/soak.h"

#include <dirent.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

namespace xgrasp {

namespace {

// Latencies in log-spaced bins (1 % wide from 0.01 ms to 100 s): fixed memory, percentiles to
// 1 %, as scripts/bench/soak.lua counts them.
class Histogram {
 public:
  static constexpr double kLow = 0.01, kRatio = 1.01;
  Histogram() : bins_(size_t(std::ceil(std::log(1e7) / std::log(kRatio))) + 1, 0) {}
  void add(double ms) {
    size_t k = ms <= kLow ? 0 : size_t(std::floor(std::log(ms / kLow) / std::log(kRatio)));
    ++bins_[std::min(k, bins_.size() - 1)];
    ++n_;
    max_ = std::max(max_, ms);
  }
  // The q-quantile: the geometric middle of its bin, at most the maximum.
  double quantile(double q) const {
    if (n_ == 0) return 0;
    const long long want = std::max(1LL, (long long)std::ceil(q * double(n_)));
    long long seen = 0;
    for (size_t k = 0; k < bins_.size(); ++k) {
      seen += bins_[k];
      if (seen >= want) return std::min(max_, kLow * std::pow(kRatio, double(k) + 0.5));
    }
    return max_;
  }
  double max() const { return max_; }

 private:
  std::vector<long long> bins_;
  long long n_ = 0;
  double max_ = 0;
};

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

ProcessUsage process_usage() {
  ProcessUsage u;
  if (std::FILE* f = std::fopen("/proc/self/statm", "r")) {
    long long size = 0, resident = 0;
    if (std::fscanf(f, "%lld %lld", &size, &resident) == 2)
      u.resident_mb = double(resident) * 4096.0 / (1024.0 * 1024.0);
    std::fclose(f);
  }
  if (DIR* d = ::opendir("/proc/self/fd")) {
    int n = 0;
    while (const dirent* e = ::readdir(d))
      if (e->d_name[0] != '.') ++n;
    ::closedir(d);
    u.open_files = n - 1;  // less the listing's own
  }
  return u;
}

SoakResult soak(const SoakOptions& options) {
  if (!(options.minutes > 0)) throw Error("soak: minutes must be > 0");
  if (!(options.report_s > 0)) throw Error("soak: report_s must be > 0");
  if (options.grippers.empty()) throw Error("soak: no gripper");
  const double warmup_s = 60 * (options.warmup_minutes < 0 ? std::min(1.0, options.minutes / 10)
                                                           : options.warmup_minutes);
  if (warmup_s >= 60 * options.minutes)
    throw Error("soak: the warm-up (" + std::to_string(warmup_s / 60) +
                " min) must be shorter than the run");
  const Predictor predictor = Predictor::load(options.method, options.model_dir);
  std::vector<Gripper> grippers;
  for (const std::string& name : options.grippers) grippers.push_back(Gripper::load(name));
  std::vector<Scene> scenes = options.frames;
  if (scenes.empty()) {
    if (options.scenes < 1) throw Error("soak: scenes must be >= 1");
    for (int k = 1; k <= options.scenes; ++k) scenes.push_back(Scene::synthetic(5000 + k));
  }
  PredictOptions po;
  po.top_k = 1;

  SoakResult result;
  Histogram after, interval;
  bool warm = false;
  long long n = 0, base_n = 0;
  const auto t_start = std::chrono::steady_clock::now();
  double next_report = options.report_s;
  const double end_s = 60 * options.minutes;
  for (size_t k = 0;; ++k) {
    const Scene& scene = scenes[k / grippers.size() % scenes.size()];
    const Gripper& gripper = grippers[k % grippers.size()];
    const auto t0 = std::chrono::steady_clock::now();
    predictor.predict(scene, gripper, po);
    const double t1 = seconds_since(t_start);
    const double ms = 1000 * seconds_since(t0);
    interval.add(ms);
    if (warm) after.add(ms);  // from the first prediction after the baseline
    ++n;
    if (!warm && t1 >= warmup_s) {  // the warm-up just ended: the baseline
      warm = true;
      base_n = n;
      const ProcessUsage u = process_usage();
      result.resident_start_mb = u.resident_mb;
      result.open_files_start = u.open_files;
    }
    if (t1 >= next_report || t1 >= end_s) {
      const ProcessUsage u = process_usage();
      SoakReport r;
      r.elapsed_s = t1;
      r.predictions = n;
      r.resident_mb = u.resident_mb;
      r.open_files = u.open_files;
      r.p50_ms = interval.quantile(0.5);
      r.p90_ms = interval.quantile(0.9);
      r.p99_ms = interval.quantile(0.99);
      r.p999_ms = interval.quantile(0.999);
      r.max_ms = interval.max();
      r.warm = warm;
      result.reports.push_back(r);
      if (options.on_report) options.on_report(r);
      interval = Histogram();
      next_report += options.report_s;
      if (t1 >= end_s) break;
    }
  }
  const ProcessUsage u = process_usage();
  result.predictions_after_warmup = n - base_n;
  result.resident_end_mb = u.resident_mb;
  result.open_files_end = u.open_files;
  result.resident_growth_mb_per_10k = result.predictions_after_warmup > 0
                                          ? (u.resident_mb - result.resident_start_mb) /
                                                double(result.predictions_after_warmup) * 1e4
                                          : 0;
  result.median_ms = after.quantile(0.5);
  result.p99_ms = after.quantile(0.99);
  result.p999_ms = after.quantile(0.999);
  result.max_ms = after.max();
  result.memory_ok = result.resident_growth_mb_per_10k <= 2;
  result.files_ok = result.open_files_end <= result.open_files_start;
  result.tail_ok = result.p999_ms <= 3 * result.median_ms;
  return result;
}

}  // namespace xgrasp
