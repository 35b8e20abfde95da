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
#include <atomic>
// From the sanitizers' allocator interface (gcc ships no header for it).
extern "C" {
int __sanitizer_install_malloc_and_free_hooks(void (*malloc_hook)(const volatile void*, size_t),
                                              void (*free_hook)(const volatile void*));
size_t __sanitizer_get_allocated_size(const volatile void* p);
}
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
// Under AddressSanitizer (scripts/test --sanitize, scripts/fuzz) the address-space cap cannot
// work: past it, ASan cannot even map the memory to report the failed allocation, and the child
// aborts as if it had crashed. So under ASan the cap is skipped and the allowance is counted on
// the heap instead, by ASan's allocation hooks: the bytes the child allocates (less those it
// frees) past extra_memory_mb end it with the 'M' answer.
int asan_answer_fd = -1;
int64_t asan_allowance = 0;
std::atomic<int64_t> asan_heap{0};
void asan_malloc_hook(const volatile void*, size_t size) {
  if (asan_answer_fd >= 0 && (asan_heap += int64_t(size)) > asan_allowance) {
    const char tag = 'M';
    (void)!::write(asan_answer_fd, &tag, 1);
    _exit(0);
  }
}
void asan_free_hook(const volatile void* p) {
  if (asan_answer_fd >= 0) asan_heap -= int64_t(__sanitizer_get_allocated_size(p));
}
#endif

// Child side: 'O' + result or 'E' + message, then _exit (no atexit handlers, no destructors of
// the parent's objects).
[[noreturn]] void child(int fd, const std::function<std::string()>& work, size_t limit,
                        size_t allowance) {
  // A crash is the parser's own signal, not a handler the parent installed (a sanitiser's or
  // libFuzzer's would report the third-party crash as xgrasp's and abort).
  for (int sig : {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT}) signal(sig, SIG_DFL);
#ifdef XG_JAIL_ASAN
  (void)limit;
  if (allowance > 0) {
    asan_allowance = int64_t(allowance);
    asan_answer_fd = fd;
    __sanitizer_install_malloc_and_free_hooks(asan_malloc_hook, asan_free_hook);
  }
#else
  (void)allowance;
  if (limit > 0) {
    rlimit rl{limit, limit};
    setrlimit(RLIMIT_AS, &rl);
  }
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
    child(fds[1], work, limit, o.extra_memory_mb * (size_t(1) << 20));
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
