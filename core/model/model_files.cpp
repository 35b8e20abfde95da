#include "core/model/model_files.h"

#include <torch/torch.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <sstream>

#include "core/common/error.h"
#include "core/common/hash.h"
#include "core/common/path_gate.h"
#include "core/common/stop.h"
#include "core/io/atomic_file.h"
#include "core/io/json_int.h"

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace xg::model_files {

namespace {

std::string hex(uint64_t v) {
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", (unsigned long long)v);
  return text;
}

}  // namespace

void write(const std::string& dir, const std::string& weights, json meta, const char* who) {
  gate_write(dir, who);
  meta["weights"] = {
      {"file", "weights.pt"}, {"bytes", weights.size()}, {"fnv1a64", hex(fnv1a64(weights))}};
  TempDir folder(dir, who);
  const fs::path tmp = folder.path();
  folder.fill([&] {
    write_file_atomic((tmp / "weights.pt").string(), weights);
    write_file_atomic((tmp / "model.json").string(), meta.dump(2) + "\n");
  });
  folder.commit();
}

json read_meta(const std::string& dir, const char* who) {
  const std::string path = (fs::path(dir) / "model.json").string();
  json j;
  try {
    j = json::parse(read_file(path, who));
  } catch (const json::exception& e) {
    fail(who, ": '", path, "' is not valid JSON: ", e.what());
  }
  // The format is checked by type first: json::value throws its own error for a non-string.
  if (!j.is_object() || !j.contains("format") || !j["format"].is_string() ||
      j["format"].get<std::string>() != "xgrasp-model")
    fail(who, ": '", path, "' is not an xgrasp model");
  return j;
}

std::string read_weights(const std::string& dir, const json& meta, const char* who) {
  const std::string meta_path = (fs::path(dir) / "model.json").string();
  const std::string path = (fs::path(dir) / "weights.pt").string();
  std::string expected_hash;
  size_t expected_bytes = 0;
  // The weights are always DIR/weights.pt: a model.json that points elsewhere is not ours.
  if (meta.contains("weights") && meta["weights"].is_object() && meta["weights"].contains("file") &&
      meta["weights"]["file"] != "weights.pt")
    fail(who, ": '", meta_path, "': weights.file must be \"weights.pt\", got ",
         meta["weights"]["file"].dump());
  try {
    expected_hash = meta.at("weights").at("fnv1a64").get<std::string>();
    expected_bytes = json_int<size_t>(meta.at("weights").at("bytes"));
  } catch (const json::exception& e) {
    fail(who, ": '", meta_path, "': ", e.what());
  }
  const std::string weights = read_file(path, who);
  const std::string hash = hex(fnv1a64(weights));
  if (weights.size() != expected_bytes || expected_hash != hash)
    fail(who, ": '", path, "' is truncated or corrupt (", weights.size(), " bytes, checksum ", hash,
         "; model.json says ", expected_bytes, " bytes, ", expected_hash, ")");
  return weights;
}

void finish_checkpoint(const std::string& checkpoint, torch::optim::Optimizer& optimiser,
                       const std::string& losses_csv, const char* who) {
  gate_write(checkpoint, who);
  const std::string part = checkpoint + ".part";
  torch::serialize::OutputArchive a;
  optimiser.save(a);
  std::ostringstream buf;
  a.save_to(buf);
  // The caller saved the model into `part`: adopted here, and removed if the checkpoint cannot
  // be completed.
  TempDir folder(checkpoint, who, part, /*adopt=*/true);
  folder.fill([&] {
    write_file_atomic((fs::path(part) / "optimiser.pt").string(), buf.str());
    write_file_atomic((fs::path(part) / "losses.csv").string(), losses_csv);
  });
  folder.commit();
}

void stop_if_asked(const char* who, const std::string& checkpoint, int epoch) {
  if (!stop_requested()) return;
  throw_if_stopped(who, "during epoch " + std::to_string(epoch) + "; " +
                            (epoch > 1 && fs::exists(fs::path(checkpoint) / "model.json")
                                 ? "'" + checkpoint +
                                       "' keeps the epochs before it: rerun with "
                                       "--resume to continue"
                                 : std::string("no epoch was complete")));
}

void resume_optimiser(const std::string& checkpoint, torch::optim::Optimizer& optimiser) {
  const fs::path file = fs::path(checkpoint) / "optimiser.pt";
  if (!fs::exists(file)) return;
  torch::serialize::InputArchive a;
  a.load_from(file.string());
  optimiser.load(a);
}

}  // namespace xg::model_files
