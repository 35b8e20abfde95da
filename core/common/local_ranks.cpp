#include "core/common/local_ranks.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <thread>

#include "core/common/error.h"

extern char** environ;

namespace xg {

int free_local_port() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) fail("free_local_port: socket: ", std::strerror(errno));
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  socklen_t len = sizeof a;
  if (::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 ||
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) != 0) {
    const int e = errno;
    ::close(fd);
    fail("free_local_port: cannot bind 127.0.0.1: ", std::strerror(e));
  }
  ::close(fd);
  return ntohs(a.sin_port);
}

LocalRanksReport run_local_ranks(const std::string& executable,
                                 const std::vector<std::string>& args, int world, double grace_s) {
  if (world < 1 || world > 256) fail("run_local_ranks: ranks must be in [1, 256], got ", world);
  LocalRanksReport report;
  report.port = free_local_port();
  report.rank_status.assign(size_t(world), -1);
  std::vector<pid_t> pids(size_t(world), -1);
  const pid_t parent = ::getpid();
  // Everything the child needs is built here: between fork and exec only async-signal-safe
  // calls (no malloc: another thread may have held its lock when this one forked).
  std::vector<char*> argv;
  argv.push_back(const_cast<char*>(executable.c_str()));
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  std::vector<std::vector<std::string>> env_text(static_cast<size_t>(world));
  std::vector<std::vector<char*>> envp(static_cast<size_t>(world));
  static const char* const kOwn[] = {
      "RANK=", "LOCAL_RANK=", "WORLD_SIZE=", "MASTER_ADDR=", "MASTER_PORT="};
  for (int r = 0; r < world; ++r) {
    auto& text = env_text[size_t(r)];
    for (char** e = environ; *e; ++e) {
      bool own = false;
      for (const char* k : kOwn) own = own || std::strncmp(*e, k, std::strlen(k)) == 0;
      if (!own) text.emplace_back(*e);
    }
    text.push_back("RANK=" + std::to_string(r));
    text.push_back("LOCAL_RANK=" + std::to_string(r));
    text.push_back("WORLD_SIZE=" + std::to_string(world));
    text.push_back("MASTER_ADDR=127.0.0.1");
    text.push_back("MASTER_PORT=" + std::to_string(report.port));
    for (auto& t : text) envp[size_t(r)].push_back(t.data());
    envp[size_t(r)].push_back(nullptr);
  }
  for (int r = 0; r < world; ++r) {
    const pid_t pid = ::fork();
    if (pid < 0) {
      for (pid_t p : pids)
        if (p > 0) ::kill(p, SIGKILL);
      fail("run_local_ranks: cannot start rank ", r, ": ", std::strerror(errno));
    }
    if (pid == 0) {
      ::prctl(PR_SET_PDEATHSIG, SIGKILL);
      if (::getppid() != parent) ::_exit(127);
      ::execve(executable.c_str(), argv.data(), envp[size_t(r)].data());
      ::_exit(127);
    }
    pids[size_t(r)] = pid;
  }
  using Clock = std::chrono::steady_clock;
  int running = world;
  bool failing = false;
  Clock::time_point deadline{};
  while (running > 0) {
    int status = 0;
    const pid_t pid = ::waitpid(-1, &status, failing ? WNOHANG : 0);
    if (pid < 0 && errno == EINTR) continue;
    if (pid < 0) break;  // no children left
    if (pid == 0) {      // failing: the others have until the deadline
      if (Clock::now() > deadline) {
        for (int r = 0; r < world; ++r)
          if (report.rank_status[size_t(r)] < 0 && pids[size_t(r)] > 0)  // never -1 or a group
            ::kill(pids[size_t(r)], SIGKILL);
        failing = false;  // reap them
        continue;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      continue;
    }
    for (int r = 0; r < world; ++r) {
      if (pids[size_t(r)] != pid) continue;
      const int code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      report.rank_status[size_t(r)] = code;
      --running;
      if (code != 0 && report.exit_code == 0) {
        report.exit_code = code;
        if (running > 0) {
          failing = true;
          deadline = Clock::now() + std::chrono::milliseconds(int64_t(grace_s * 1000));
        }
      }
    }
  }
  for (int r = 0; r < world; ++r) {
    const int code = report.rank_status[size_t(r)];
    if (code == 0) continue;
    if (!report.summary.empty()) report.summary += "; ";
    report.summary += "rank " + std::to_string(r) +
                      (code > 128 ? " was ended by signal " + std::to_string(code - 128)
                                  : " exited with " + std::to_string(code));
  }
  return report;
}

}  // namespace xg
