#include "core/io/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/common/error.h"
#include "core/common/path_gate.h"

namespace xg {

std::string read_file(const std::string& path, const std::string& what) {
  gate_read(path, what.c_str());
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) fail(what, ": cannot read '", path, "': a folder");
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(what, ": cannot read '", path, "': ", std::strerror(errno));
  std::ostringstream buf;
  buf << in.rdbuf();
  return buf.str();
}

void write_file_atomic(const std::string& path, const std::string& data) {
  gate_write(path, "write_file_atomic");
  std::string tmp = path + ".tmp." + std::to_string(::getpid());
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
    ok = (::fsync(fileno(f)) == 0) && ok;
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
}

}  // namespace xg
