#include "core/common/stop.h"

#include <pthread.h>
#include <signal.h>

#include <atomic>

#include "core/common/error.h"

namespace xg {

namespace {

// Lock-free, so the handler may set it and any thread read it.
std::atomic<int> g_signal{0};
static_assert(std::atomic<int>::is_always_lock_free);
void (*g_on_stop)(int) = nullptr;
pthread_t g_owner;
bool g_installed = false;
struct sigaction g_previous_term, g_previous_int;

void on_stop_signal(int sig) {
  // The owner (the thread running the script) is the one whose Lua state is stopped: a signal
  // delivered to a worker thread (OpenMP's, LibTorch's) is passed on to it.
  if (!pthread_equal(pthread_self(), g_owner)) {
    pthread_kill(g_owner, sig);
    return;
  }
  if (g_signal.load() != 0) {
    // The second signal: what the first would have done without this handler.
    signal(sig, SIG_DFL);
    raise(sig);
    return;
  }
  g_signal = sig;
  if (g_on_stop) g_on_stop(sig);
}

}  // namespace

bool install_stop_signals(void (*on_stop)(int)) {
  if (g_installed) return false;
  g_owner = pthread_self();
  g_on_stop = on_stop;
  g_signal = 0;
  struct sigaction action = {};
  action.sa_handler = on_stop_signal;
  sigemptyset(&action.sa_mask);
  sigaddset(&action.sa_mask, SIGTERM);
  sigaddset(&action.sa_mask, SIGINT);
  action.sa_flags = SA_RESTART;
  sigaction(SIGTERM, &action, &g_previous_term);
  sigaction(SIGINT, &action, &g_previous_int);
  // A signal the process was started ignoring stays ignored (nohup, a shell's background job
  // and SIGINT).
  if (g_previous_term.sa_handler == SIG_IGN) sigaction(SIGTERM, &g_previous_term, nullptr);
  if (g_previous_int.sa_handler == SIG_IGN) sigaction(SIGINT, &g_previous_int, nullptr);
  g_installed = true;
  return true;
}

void remove_stop_signals() {
  if (!g_installed) return;
  sigaction(SIGTERM, &g_previous_term, nullptr);
  sigaction(SIGINT, &g_previous_int, nullptr);
  g_installed = false;
  g_on_stop = nullptr;
  g_signal = 0;
}

int stop_signal() {
  return g_signal.load();
}

void request_stop(int sig) {
  g_signal = sig;
}

void clear_stop() {
  g_signal = 0;
}

std::string signal_name(int sig) {
  if (sig == SIGTERM) return "SIGTERM";
  if (sig == SIGINT) return "SIGINT";
  return "signal " + std::to_string(sig);
}

void throw_if_stopped(const std::string& what, const std::string& kept) {
  const int sig = stop_signal();
  if (sig == 0) return;
  fail(what, ": stopped by ", signal_name(sig), kept.empty() ? "" : "; ", kept);
}

}  // namespace xg
