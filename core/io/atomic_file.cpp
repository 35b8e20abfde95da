#include "core/io/atomic_file.h"

#include <fcntl.h>
#include <stdio.h>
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

std::string temp_name(const std::string& path) {
  static std::atomic<unsigned long> counter{0};
  return path + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(++counter);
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
  std::string tmp;
  int fd = -1;
  // O_EXCL | O_NOFOLLOW: a link or file planted under the temporary name is never followed; a
  // name left by an earlier process with the same pid is skipped.
  for (int attempt = 0; attempt < 100 && fd < 0; ++attempt) {
    tmp = temp_name(path);
    fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
    if (fd < 0 && errno != EEXIST) break;
  }
  if (fd < 0) fail("write_file_atomic: cannot write '", path, "': ", std::strerror(errno));
  // The first failure's reason: the calls after it may set errno to something else.
  int err = 0;
  size_t at = 0;
  while (at < data.size() && !err) {
    const ssize_t n = ::write(fd, data.data() + at, data.size() - at);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0)
      err = n < 0 ? errno : ENOSPC;
    else
      at += size_t(n);
  }
  const bool deferred = g_deferred;
  if (!err && !deferred && ::fsync(fd) != 0) err = errno;
  if (::close(fd) != 0 && !err) err = errno;
  if (err) {
    ::unlink(tmp.c_str());
    fail("write_file_atomic: cannot write '", path, "': ", std::strerror(err));
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    err = errno;
    ::unlink(tmp.c_str());
    fail("write_file_atomic: cannot write '", path, "': ", std::strerror(err));
  }
  if (deferred) owe_sync(path);
}

TempDir::TempDir(const std::string& target, const std::string& what, const std::string& temp,
                 bool adopt)
    : target_(target), what_(what), temp_(temp.empty() ? temp_name(target) : temp) {
  gate_write(target_, what_.c_str());
  gate_write(temp_, what_.c_str());
  if (adopt) {
    if (!std::filesystem::is_directory(temp_))
      fail(what_, ": cannot write '", target_, "': '", temp_, "' is not a folder");
    return;
  }
  std::error_code ec;
  std::filesystem::remove_all(temp_, ec);
  const std::filesystem::path parent = std::filesystem::path(temp_).parent_path();
  if (!parent.empty()) std::filesystem::create_directories(parent, ec);
  if (::mkdir(temp_.c_str(), 0755) != 0)
    fail(what_, ": cannot write '", target_, "': ", std::strerror(errno));
}

void TempDir::fill(const std::function<void()>& write) {
  try {
    write();
  } catch (const Error& e) {
    discard();
    fail(what_, ": cannot write '", target_, "': ", e.what());
  }
}

TempDir::~TempDir() {
  discard();
}

void TempDir::discard() {
  if (done_) return;
  done_ = true;
  std::error_code ec;
  std::filesystem::remove_all(temp_, ec);
}

void TempDir::commit() {
  if (done_) fail(what_, ": '", target_, "' was already committed or discarded");
  // A folder (or file) already at target: swapped with ours in one step, so target is never
  // missing, then removed from its temporary name.
  if (::renameat2(AT_FDCWD, temp_.c_str(), AT_FDCWD, target_.c_str(), RENAME_NOREPLACE) != 0) {
    int err = errno;
    if (err == EEXIST &&
        ::renameat2(AT_FDCWD, temp_.c_str(), AT_FDCWD, target_.c_str(), RENAME_EXCHANGE) == 0) {
      done_ = true;
      std::error_code ec;
      std::filesystem::remove_all(temp_, ec);  // now the old folder
      return;
    }
    if (err == EEXIST || err == EINVAL || err == ENOSYS) {
      // A filesystem without renameat2's flags: remove, then rename.
      std::error_code ec;
      std::filesystem::remove_all(target_, ec);
      err = std::rename(temp_.c_str(), target_.c_str()) == 0 ? 0 : errno;
    }
    if (err) {
      discard();
      fail(what_, ": cannot write '", target_, "': ", std::strerror(err));
    }
  }
  done_ = true;
}

}  // namespace xg
