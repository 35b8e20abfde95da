#include "core/model/model_files.h"

#include <torch/torch.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <sstream>

#include "core/common/error.h"
#include "core/common/path_gate.h"
#include "core/common/stop.h"
#include "core/io/atomic_file.h"
#include "core/io/json_int.h"
#include "core/io/model_folder.h"

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace xg::model_files {

json file_entry(const std::string& file, const std::string& bytes) {
  return model_file_entry(file, bytes);
}

void write(const std::string& dir, const std::string& weights, json meta, const char* who,
           const std::vector<ExtraFile>& extra) {
  gate_write(dir, who);
  meta["weights"] = file_entry("weights.pt", weights);
  for (const auto& e : extra) meta[e.key] = file_entry(e.file, e.bytes);
  TempDir folder(dir, who);
  const fs::path tmp = folder.path();
  folder.fill([&] {
    write_file_atomic((tmp / "weights.pt").string(), weights);
    for (const auto& e : extra) write_file_atomic((tmp / e.file).string(), e.bytes);
    write_file_atomic((tmp / "model.json").string(), meta.dump(2) + "\n");
  });
  folder.commit();
}

json read_meta(const std::string& dir, const char* who) {
  return read_model_meta(dir, who);
}

std::string read_weights(const std::string& dir, const json& meta, const char* who) {
  return read_model_file(dir, meta, "weights", "weights.pt", who);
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
