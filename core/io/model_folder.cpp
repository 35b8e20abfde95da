// A model folder's files, checked (core/io/model_folder.h).
#include "core/io/model_folder.h"

#include <cstdio>
#include <filesystem>

#include "core/common/error.h"
#include "core/common/hash.h"
#include "core/io/atomic_file.h"
#include "core/io/json_int.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace xg {

std::string model_checksum(const std::string& bytes) {
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", (unsigned long long)fnv1a64(bytes));
  return text;
}

json model_file_entry(const std::string& file, const std::string& bytes) {
  return {{"file", file}, {"bytes", bytes.size()}, {"fnv1a64", model_checksum(bytes)}};
}

json read_model_meta(const std::string& dir, const char* who) {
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

std::string read_model_file(const std::string& dir, const json& meta, const std::string& key,
                            const std::string& file, const char* who) {
  const std::string meta_path = (fs::path(dir) / "model.json").string();
  const std::string path = (fs::path(dir) / file).string();
  std::string expected_hash;
  size_t expected_bytes = 0;
  // The file is always DIR/`file`: a model.json that points elsewhere is not ours.
  if (meta.contains(key) && meta[key].is_object() && meta[key].contains("file") &&
      meta[key]["file"] != file)
    fail(who, ": '", meta_path, "': ", key, ".file must be \"", file, "\", got ",
         meta[key]["file"].dump());
  try {
    expected_hash = meta.at(key).at("fnv1a64").get<std::string>();
    expected_bytes = json_int<size_t>(meta.at(key).at("bytes"));
  } catch (const json::exception& e) {
    fail(who, ": '", meta_path, "': ", e.what());
  }
  const std::string bytes = read_file(path, who);
  const std::string hash = model_checksum(bytes);
  if (bytes.size() != expected_bytes || expected_hash != hash)
    fail(who, ": '", path, "' is truncated or corrupt (", bytes.size(), " bytes, checksum ", hash,
         "; model.json says ", expected_bytes, " bytes, ", expected_hash, ")");
  return bytes;
}

}  // namespace xg
