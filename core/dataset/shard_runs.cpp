#include "core/dataset/shard_runs.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <map>
#include <numeric>
#include <set>
#include <sstream>

#include "core/common/error.h"
#include "core/common/path_gate.h"
#include "core/io/atomic_file.h"
#include "core/io/json_int.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace xg {

namespace {

constexpr int kMaxShardRecords = 100000;

// A whole number in [lo, hi] at j[key], or an error naming the record and the field.
int64_t field(const json& j, const char* key, int64_t lo, int64_t hi, const std::string& path) {
  if (!j.contains(key)) fail("read_shard_runs: '", path, "' has no \"", key, "\"");
  const int64_t v = json_int<int64_t>(j.at(key));
  if (v < lo || v > hi)
    fail("read_shard_runs: '", path, "': ", key, " is ", v, ", expected ", lo, " to ", hi);
  return v;
}

std::string shard_name(int k, int n) {
  char b[64];
  std::snprintf(b, sizeof b, "shard-%d-of-%d", k, n);
  return b;
}

// A shard's scenes: first, first + N, ... below `scenes`.
void shard_range(int k, int n, int scenes, int& first, int& last, int& count) {
  first = k - 1;
  count = first < scenes ? (scenes - 1 - first) / n + 1 : 0;
  last = count > 0 ? first + (count - 1) * n : first;
}

std::string range_text(int first, int last, int n, int count) {
  std::ostringstream out;
  if (count == 0) return "no scenes";
  out << count << (count == 1 ? " scene" : " scenes") << " " << first;
  if (count > 1) out << ", " << first + n << (count > 2 ? ", ..., " + std::to_string(last) : "");
  return out.str();
}

}  // namespace

int64_t unix_ms() {
  using namespace std::chrono;
  return duration_cast<milliseconds>(system_clock::now().time_since_epoch()).count();
}

std::string shard_run_path(const std::string& dir, const ShardRun& run) {
  return (fs::path(dir) / "shards" /
          (shard_name(run.shard, run.count) + "." + safe_file_name(run.host) + "." +
           std::to_string(run.pid) + ".json"))
      .string();
}

void write_shard_run(const std::string& dir, const ShardRun& r) {
  const std::string path = shard_run_path(dir, r);
  gate_write(path, "write_shard_run");
  fs::create_directories(fs::path(dir) / "shards");
  json j = {{"shard", r.shard},
            {"count", r.count},
            {"engine", r.engine},
            {"source", r.source},
            {"launch", r.launch},
            {"host", r.host},
            {"pid", r.pid},
            {"started_ms", r.started_ms},
            {"updated_ms", r.updated_ms},
            {"owned", r.owned},
            {"made", r.made},
            {"finished", r.finished}};
  write_file_atomic(path, j.dump(2) + "\n");
}

std::vector<ShardRun> read_shard_runs(const std::string& dir) {
  std::vector<ShardRun> out;
  const fs::path folder = fs::path(dir) / "shards";
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) return out;
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(folder)) {
    const std::string name = e.path().filename().string();
    if (name.size() < 5 || name.compare(name.size() - 5, 5, ".json") != 0 ||
        name.find(".tmp.") != std::string::npos)
      continue;
    files.push_back(e.path());
    if (files.size() > size_t(kMaxShardRecords))
      fail("read_shard_runs: '", folder.string(), "' holds more than ", kMaxShardRecords,
           " records");
  }
  std::sort(files.begin(), files.end());
  for (const auto& f : files) {
    const std::string path = f.string();
    json j;
    try {
      j = json::parse(read_file(path, "read_shard_runs"));
    } catch (const json::exception& e) {
      fail("read_shard_runs: '", path, "' is not valid JSON: ", e.what());
    }
    if (!j.is_object()) fail("read_shard_runs: '", path, "' is not a JSON object");
    ShardRun r;
    try {
      r.count = int(field(j, "count", 1, 999999, path));
      r.shard = int(field(j, "shard", 1, r.count, path));
      r.pid = field(j, "pid", 0, int64_t(1) << 40, path);
      r.started_ms = field(j, "started_ms", 0, int64_t(1) << 50, path);
      r.updated_ms = field(j, "updated_ms", r.started_ms, int64_t(1) << 50, path);
      r.owned = int(field(j, "owned", 0, 999999, path));
      r.made = int(field(j, "made", 0, 999999, path));
      r.engine = j.value("engine", "");
      r.source = j.value("source", "");
      r.launch = j.value("launch", "");
      r.host = j.value("host", "");
      r.finished = j.value("finished", false);
    } catch (const json::exception& e) {
      fail("read_shard_runs: '", path, "' has a value of the wrong type: ", e.what());
    }
    r.file = path;
    out.push_back(std::move(r));
  }
  return out;
}

std::vector<ShardProblem> check_shard_runs(const std::vector<ShardRun>& runs,
                                           const std::vector<bool>& complete) {
  std::vector<ShardProblem> out;
  const int scenes = int(complete.size());
  std::map<int, std::map<int, std::vector<const ShardRun*>>> by_count;  // N -> K -> launches
  for (const auto& r : runs) by_count[r.count][r.shard].push_back(&r);
  auto problem = [&](const char* kind, int k, int n, std::string detail) {
    ShardProblem p;
    p.kind = kind;
    p.shard = k;
    p.count = n;
    shard_range(k, n, scenes, p.first, p.last, p.scenes);
    p.detail = std::move(detail);
    out.push_back(std::move(p));
  };
  for (const auto& [n, shards] : by_count) {
    for (int k = 1; k <= n; ++k) {
      int first, last, count;
      shard_range(k, n, scenes, first, last, count);
      const std::string range = range_text(first, last, n, count);
      int lacking = 0, first_lacking = -1;
      for (int s = k - 1; s < scenes; s += n)
        if (!complete[size_t(s)]) {
          if (first_lacking < 0) first_lacking = s;
          ++lacking;
        }
      auto it = shards.find(k);
      if (it == shards.end()) {
        // A shard whose scenes all exist (made by launches of another shard count) lacks nothing.
        if (lacking > 0)
          problem("missing", k, n,
                  "shard " + std::to_string(k) + "/" + std::to_string(n) + " never ran: " + range +
                      " (" + std::to_string(lacking) + " not complete)");
        continue;
      }
      if (lacking > 0)
        problem("incomplete", k, n,
                "shard " + std::to_string(k) + "/" + std::to_string(n) + " ran but " +
                    std::to_string(lacking) + " of its " + std::to_string(count) +
                    " scenes are not complete (the first is scene " +
                    std::to_string(first_lacking) + "); rerun it to finish");
      // Launches of one shard that overlap in time: two processes were given the same shard.
      const auto& launches = it->second;
      for (size_t a = 0; a < launches.size(); ++a)
        for (size_t b = a + 1; b < launches.size(); ++b) {
          const ShardRun& x = *launches[a];
          const ShardRun& y = *launches[b];
          if (x.started_ms <= y.updated_ms && y.started_ms <= x.updated_ms)
            problem("duplicate", k, n,
                    "shard " + std::to_string(k) + "/" + std::to_string(n) +
                        " ran twice at the same time (" + x.launch + " on " + x.host + "; " +
                        y.launch + " on " + y.host + "): " + range);
        }
    }
  }
  // Records of different shard counts: shard K1/N1 and K2/N2 share scenes exactly when
  // K1 - 1 = K2 - 1 (mod gcd(N1, N2)).
  for (auto i = by_count.begin(); i != by_count.end(); ++i)
    for (auto j = std::next(i); j != by_count.end(); ++j)
      for (const auto& [k1, l1] : i->second)
        for (const auto& [k2, l2] : j->second) {
          const int g = std::gcd(i->first, j->first);
          if ((k1 - 1) % g != (k2 - 1) % g) continue;
          problem("duplicate", k2, j->first,
                  "shard " + std::to_string(k2) + "/" + std::to_string(j->first) +
                      " claims scenes that shard " + std::to_string(k1) + "/" +
                      std::to_string(i->first) + " also claims (the folder was filled with " +
                      std::to_string(i->first) + " and with " + std::to_string(j->first) +
                      " shards; the scenes are the same, the launches were wasted)");
        }
  return out;
}

}  // namespace xg
