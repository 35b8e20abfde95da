#pragma once
// The files of a model folder as every reader checks them, without LibTorch: DIR/model.json
// (an xgrasp model's metadata) and the files it records as {file, bytes, fnv1a64} (the weights;
// a scene network's folded weights). Writers: core/model/model_files.h.
#include <nlohmann/json.hpp>

#include <string>

namespace xg {

// The 16 hex digits of a file's FNV-1a 64 checksum, as model.json records it.
std::string model_checksum(const std::string& bytes);

// The {file, bytes, fnv1a64} entry that records `bytes` as `file`.
nlohmann::json model_file_entry(const std::string& file, const std::string& bytes);

// DIR/model.json parsed; throws xg::Error naming `who` and the file when it is missing, not
// JSON, or not an xgrasp model folder.
nlohmann::json read_model_meta(const std::string& dir, const char* who);

// DIR/`file`, checked against the entry `meta[key]` ({file, bytes, fnv1a64}, its file `file`);
// throws xg::Error naming `who` and the file when it is missing, truncated or corrupt, or the
// entry is absent or names another file.
std::string read_model_file(const std::string& dir, const nlohmann::json& meta,
                            const std::string& key, const std::string& file, const char* who);

}  // namespace xg
