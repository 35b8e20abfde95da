#pragma once
// The two files of a model folder, shared by every network kind (GraspModel, GrConvNet):
//   DIR/model.json  {"format": "xgrasp-model", ..., "weights": {"file", "bytes", "fnv1a64"}}
//   DIR/weights.pt  the serialised weights
// Private to core/model: include only from its .cpp files.
#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace torch::optim {
class Optimizer;
}

namespace xg::model_files {

// Writes DIR/weights.pt and DIR/model.json (`meta` plus its "weights" entry: size and checksum)
// into a temp folder beside DIR, then renames it to DIR: a reader never sees half a model.
// Throws xg::Error naming `who` and DIR when the folder cannot be moved into place.
// `extra` files go into the same folder, each recorded in `meta` under its key as {file, bytes,
// fnv1a64} (checked by read_extra).
struct ExtraFile {
  std::string key, file, bytes;
};
void write(const std::string& dir, const std::string& weights, nlohmann::json meta, const char* who,
           const std::vector<ExtraFile>& extra = {});

// The {file, bytes, fnv1a64} entry that records `bytes` as `file`.
nlohmann::json file_entry(const std::string& file, const std::string& bytes);

// DIR/model.json parsed; throws xg::Error naming `who` and the file when it is missing, not
// JSON, or not an xgrasp model folder.
nlohmann::json read_meta(const std::string& dir, const char* who);

// DIR/weights.pt, checked against the size and checksum `meta` records; throws xg::Error
// naming `who` and the file when it is missing, truncated or corrupt, or `meta` lacks them.
std::string read_weights(const std::string& dir, const nlohmann::json& meta, const char* who);

// Training checkpoints, shared by every trainer: the caller saves the model into
// `checkpoint + ".part"`; finish_checkpoint adds optimiser.pt and losses.csv there and replaces
// `checkpoint` with it (a reader never sees half a checkpoint). Throws xg::Error naming `who`.
void finish_checkpoint(const std::string& checkpoint, torch::optim::Optimizer& optimiser,
                       const std::string& losses_csv, const char* who);
// Between training steps: throws xg::Error naming `who` when SIGTERM or SIGINT asked to stop
// (core/common/stop.h), saying what the checkpoint keeps (the epochs before `epoch`).
void stop_if_asked(const char* who, const std::string& checkpoint, int epoch);
// Loads checkpoint/optimiser.pt into `optimiser` when the file exists.
void resume_optimiser(const std::string& checkpoint, torch::optim::Optimizer& optimiser);

}  // namespace xg::model_files
