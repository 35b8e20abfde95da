#pragma once
// A stop asked by SIGTERM or SIGINT (docs/hostile-input.md, "Faults"): the long jobs (dataset,
// train, eval) check it at their safe points (between scenes, training steps, parts of a table),
// keep what is complete and end with the signal's exit code; a rerun of the same command resumes.
// A second signal ends the process at once (the signal's default action).
#include <string>

namespace xg {

// Installs the handler for SIGTERM and SIGINT in this process, replacing the default action
// (which ends the process wherever it is); a signal the process was started ignoring (a shell's
// background job ignores SIGINT) stays ignored. `on_stop`, when given, is called from the handler
// on the first signal, on the thread that installed it (the signal is forwarded there from any
// other thread): it must be async-signal-safe (the Lua state sets its hook). Returns false when
// the handler was installed already; the earlier `on_stop` stays.
bool install_stop_signals(void (*on_stop)(int signal) = nullptr);
// Restores the actions install_stop_signals replaced and clears the request.
void remove_stop_signals();

// The signal that asked to stop (SIGTERM, SIGINT), or 0.
int stop_signal();
inline bool stop_requested() {
  return stop_signal() != 0;
}
// Asks to stop as the signal `signal` would (tests; a job that must end early).
void request_stop(int signal);
void clear_stop();

// "SIGTERM", "SIGINT" or "signal N".
std::string signal_name(int signal);

// Throws xg::Error "`what`: stopped by SIGTERM; `kept`" when a stop was asked.
void throw_if_stopped(const std::string& what, const std::string& kept = "");

}  // namespace xg
