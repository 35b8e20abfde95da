#include "core/io/atomic_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <map>
#include <mutex>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/common/error.h"
#include "core/common/path_gate.h"

namespace xg {

void check_input_file(const std::string& path, const std::string& what) {
  gate_read(path, what.c_str());
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (!std::filesystem::exists(status))
    fail(what, ": cannot read '", path, "': ", std::strerror(ENOENT));
  if (std::filesystem::is_directory(status)) fail(what, ": cannot read '", path, "': a folder");
  // A device or a pipe (a link to /dev/zero, say) would be read until memory runs out.
  if (!std::filesystem::is_regular_file(status))
    fail(what, ": cannot read '", path, "': not a regular file");
  const auto size = std::filesystem::file_size(path, ec);
  if (!ec && size > kMaxReadBytes)
    fail(what, ": cannot read '", path, "': ", size, " bytes, more than the ", kMaxReadBytes >> 20,
         " MiB any xgrasp input may have");
}

std::string read_file(const std::string& path, const std::string& what) {
  check_input_file(path, what);
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(what, ": cannot read '", path, "': ", std::strerror(errno));
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  std::string data(ec ? 0 : size, '\0');
  in.read(data.data(), std::streamsize(data.size()));
  data.resize(size_t(in.gcount()));
  // A file that grew since: read on, up to the cap.
  char chunk[65536];
  while (in.read(chunk, sizeof chunk) || in.gcount() > 0) {
    data.append(chunk, size_t(in.gcount()));
    if (data.size() > kMaxReadBytes)
      fail(what, ": cannot read '", path, "': more than the ", kMaxReadBytes >> 20,
           " MiB any xgrasp input may have");
  }
  return data;
}

namespace {

std::atomic<bool> g_deferred{false};
std::mutex g_owed_mutex;
std::map<dev_t, std::string> g_owed;  // a folder written to on each file system not yet flushed

void owe_sync(const std::string& path) {
  std::string dir = std::filesystem::path(path).parent_path().string();
  if (dir.empty()) dir = ".";
  struct stat st {};
  if (::stat(dir.c_str(), &st) != 0) return;
  std::lock_guard<std::mutex> lock(g_owed_mutex);
  g_owed.emplace(st.st_dev, dir);
}

}  // namespace

void set_deferred_sync(bool deferred) {
  g_deferred = deferred;
}

bool deferred_sync() {
  return g_deferred;
}

void sync_deferred_writes() {
  std::map<dev_t, std::string> owed;
  {
    std::lock_guard<std::mutex> lock(g_owed_mutex);
    owed.swap(g_owed);
  }
  for (const auto& [dev, dir] : owed) {
    const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (fd < 0 && errno == ENOENT) continue;  // removed since: nothing of it to keep
    int err = fd < 0 ? errno : (::syncfs(fd) != 0 ? errno : 0);
    if (fd >= 0) ::close(fd);
    if (err) fail("sync_deferred_writes: cannot flush '", dir, "': ", std::strerror(err));
  }
}

void write_file_atomic(const std::string& path, const std::string& data) {
  gate_write(path, "write_file_atomic");
  std::string tmp = path + ".tmp." + std::to_string(::getpid());
  const bool deferred = g_deferred;
  {
    // O_EXCL | O_NOFOLLOW: a link or file planted under the temporary name is never followed.
    ::unlink(tmp.c_str());
    int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
    std::FILE* f = fd >= 0 ? ::fdopen(fd, "wb") : nullptr;
    if (!f) {
      int err = errno;
      if (fd >= 0) ::close(fd);
      fail("write_file_atomic: cannot create '", tmp, "': ", std::strerror(err));
    }
    bool ok = std::fwrite(data.data(), 1, data.size(), f) == data.size();
    ok = (std::fflush(f) == 0) && ok;
    ok = (deferred || ::fsync(fileno(f)) == 0) && ok;
    ok = (std::fclose(f) == 0) && ok;
    if (!ok) {
      std::remove(tmp.c_str());
      fail("write_file_atomic: cannot write '", path, "': ", std::strerror(errno));
    }
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    int err = errno;
    std::remove(tmp.c_str());
    fail("write_file_atomic: cannot rename onto '", path, "': ", std::strerror(err));
  }
  if (deferred) owe_sync(path);
}

}  // namespace xg
