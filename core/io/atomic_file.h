#pragma once
// Whole-file reads and atomic writes (temp file in the same folder + rename), so an interrupted
// write never leaves a half file under the final name.
#include <cstddef>
#include <functional>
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
// Writes `data` to path atomically: into a temporary file beside it (a name of its own per call,
// so threads and processes writing the same path never share one), flushed to disk, then renamed
// onto path. On failure (a full disk, a read-only folder) the temporary file is removed, path
// keeps what it held, and xg::Error names path and the reason.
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

// A temporary name beside `path` that no other call, thread or process is given:
// "path.tmp.PID.N" (N counts up in the process). Callers create it with O_EXCL or mkdir.
std::string temp_name(const std::string& path);

// A folder written under a temporary name and moved onto its final name only when complete, so
// the final name holds the old folder or the whole new one, never a part (scene folders, model
// folders, checkpoints, dataset scenes):
//   TempDir tmp(dir, "save_scene");
//   write_file_atomic(tmp.path() + "/scene.json", ...);
//   tmp.commit();  // dir is replaced in one rename
// Unless committed, the destructor removes the temporary folder and what is in it.
class TempDir {
 public:
  // Creates the folder `temp` (temp_name(target) by default), after the path gate allows writing
  // target; throws xg::Error naming target when it cannot. `adopt`: `temp` exists already (a
  // folder written by someone else under that name) and becomes this one's, to finish or remove.
  TempDir(const std::string& target, const std::string& what, const std::string& temp = "",
          bool adopt = false);
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  const std::string& path() const { return temp_; }
  // Runs `write` (which writes the folder's files under path()); an xg::Error from it comes out
  // as "`what`: cannot write 'target': " + its message, the folder removed.
  void fill(const std::function<void()>& write);
  // Moves the folder onto target; a folder already there is swapped out in the same rename
  // (RENAME_EXCHANGE) and then removed. Throws xg::Error naming target on failure.
  void commit();
  // Removes the temporary folder now (what the destructor does when not committed).
  void discard();

 private:
  std::string target_, what_, temp_;
  bool done_ = false;
};

}  // namespace xg
