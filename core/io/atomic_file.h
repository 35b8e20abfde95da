#pragma once
// Whole-file reads and atomic writes (temp file in the same folder + rename), so an interrupted
// write never leaves a half file under the final name.
#include <cstddef>
#include <string>

namespace xg {

// The largest file read_file reads (1 GiB); larger ones are refused before reading.
constexpr size_t kMaxReadBytes = size_t(1) << 30;

// Throws xg::Error "`what`: cannot read 'path': reason" unless `path` is a readable input: it
// exists, is a regular file (not a folder, a device or a pipe), has at most kMaxReadBytes and
// the path gate allows reading it. For files a third-party parser opens itself.
void check_input_file(const std::string& path, const std::string& what);

// The whole file, after check_input_file; throws the same errors and read failures.
std::string read_file(const std::string& path, const std::string& what);
// Writes `data` to path atomically; throws xg::Error naming the path on failure.
void write_file_atomic(const std::string& path, const std::string& data);

// Deferred flushing for loops that write many small files (predict --frames): while deferred,
// write_file_atomic skips the flush to disk before its rename (a few milliseconds a file); the
// file is still whole and under its name at once (the rename), only a power cut before the next
// sync_deferred_writes() (or the system's own write-back) could lose it. Process-wide and
// thread-safe; off by default.
void set_deferred_sync(bool deferred);
bool deferred_sync();
// Flushes the file systems written to since deferring (syncfs, once per file system); throws
// xg::Error naming the folder when a flush fails. Does nothing when nothing is owed.
void sync_deferred_writes();

}  // namespace xg
