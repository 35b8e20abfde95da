#pragma once
// Whole-file reads and atomic writes (temp file in the same folder + rename), so an interrupted
// write never leaves a half file under the final name.
#include <string>

namespace xg {

// Throws xg::Error "`what`: cannot read 'path': reason".
std::string read_file(const std::string& path, const std::string& what);
// Writes `data` to path atomically; throws xg::Error naming the path on failure.
void write_file_atomic(const std::string& path, const std::string& data);

}  // namespace xg
