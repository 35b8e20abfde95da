#include "core/common/jail.h"

#include <poll.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <new>

#include "core/common/error.h"

#if defined(__SANITIZE_ADDRESS__)
#define XG_JAIL_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define XG_JAIL_ASAN 1
#endif
#endif
#ifdef XG_JAIL_ASAN
#include <sanitizer/asan_interface.h>
#endif

namespace xg {

namespace {

// The process's current address-space size in bytes (/proc/self/statm, first field in pages).
size_t address_space_bytes() {
  std::ifstream statm("/proc/self/statm");
  size_t pages = 0;
  statm >> pages;
  return pages * size_t(sysconf(_SC_PAGESIZE));
}

bool write_all(int fd, const char* data, size_t n) {
  while (n > 0) {
    ssize_t w = ::write(fd, data, n);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) return false;
    data += w;
    n -= size_t(w);
  }
  return true;
}

#ifdef XG_JAIL_ASAN
// Under AddressSanitizer (scripts/test --sanitize, scripts/fuzz) an allocation past the cap is
// not std::bad_alloc: ASan reports "out of memory" and ends the process, which would read as a
// crash. The cap itself still holds (it is relative to the address space the child starts with,
// terabytes of shadow memory included); this report callback turns that one report into the
// 'M' answer. Any other report still ends the child as a crash.
int asan_answer_fd = -1;
void asan_report(const char* text) {
  if (asan_answer_fd >= 0 && std::strstr(text, "out of memory")) {
    const char tag = 'M';
    (void)!::write(asan_answer_fd, &tag, 1);
    _exit(0);
  }
}
#endif

// Child side: 'O' + result or 'E' + message, then _exit (no atexit handlers, no destructors of
// the parent's objects).
[[noreturn]] void child(int fd, const std::function<std::string()>& work, size_t limit) {
  if (limit > 0) {
    rlimit rl{limit, limit};
    setrlimit(RLIMIT_AS, &rl);
  }
#ifdef XG_JAIL_ASAN
  asan_answer_fd = fd;
  __asan_set_error_report_callback(asan_report);
#endif
  std::string out;
  char tag = 'O';
  try {
    out = work();
  } catch (const std::bad_alloc&) {
    tag = 'M';
  } catch (const std::exception& e) {
    tag = 'E';
    out = e.what();
  } catch (...) {
    tag = 'E';
    out = "unknown error";
  }
  bool ok = write_all(fd, &tag, 1) && write_all(fd, out.data(), out.size());
  ::close(fd);
  _exit(ok ? 0 : 3);
}

}  // namespace

std::string run_jailed(const std::string& what, const std::function<std::string()>& work,
                       const JailOptions& o) {
  if (const char* off = std::getenv("XGRASP_NO_JAIL"); off && std::string(off) == "1")
    return work();
  int fds[2];
  if (pipe(fds) != 0) return work();
  const size_t limit =
      o.extra_memory_mb > 0 ? address_space_bytes() + o.extra_memory_mb * (size_t(1) << 20) : 0;
  pid_t pid = fork();
  if (pid < 0) {
    ::close(fds[0]);
    ::close(fds[1]);
    return work();
  }
  if (pid == 0) {
    ::close(fds[0]);
    child(fds[1], work, limit);
  }
  ::close(fds[1]);
  std::string bytes;
  bool timed_out = false;
  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::duration<double>(o.timeout_s);
  char buf[1 << 16];
  for (;;) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
                          deadline - std::chrono::steady_clock::now())
                          .count();
    if (left <= 0) {
      timed_out = true;
      break;
    }
    pollfd p{fds[0], POLLIN, 0};
    int r = poll(&p, 1, int(std::min<long long>(left, 1000)));
    if (r < 0 && errno == EINTR) continue;
    if (r == 0) continue;
    ssize_t n = ::read(fds[0], buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    bytes.append(buf, size_t(n));
  }
  ::close(fds[0]);
  if (timed_out) kill(pid, SIGKILL);
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (timed_out) fail(what, ": the parser took longer than ", o.timeout_s, " s and was stopped");
  if (WIFSIGNALED(status)) {
    const int sig = WTERMSIG(status);
    if (sig == SIGKILL || sig == SIGXCPU)
      fail(what, ": the parser was stopped (signal ", sig, "), most likely out of memory");
    fail(what, ": the parser crashed on this file (signal ", sig, ", ", strsignal(sig),
         "); the file is malformed");
  }
  if (bytes.empty())
    fail(what, ": the parser ended without an answer (exit status ",
         WIFEXITED(status) ? WEXITSTATUS(status) : -1, "), most likely out of memory");
  const char tag = bytes[0];
  bytes.erase(0, 1);
  if (tag == 'M') fail(what, ": the file needs more than ", o.extra_memory_mb, " MB to parse");
  if (tag == 'E') throw Error(bytes);
  return bytes;
}

}  // namespace xg
