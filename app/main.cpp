// xgrasp: the command-line entry. Built-in commands are `run`, `repl` and `help`; every other
// command NAME runs the Lua script <scripts>/cli/NAME.lua with the remaining arguments, so the
// subcommands live in scripts/ and use only the xg bindings.
//
// Exit codes: 0 ok, 1 script error, 2 bad usage, 124 timeout (or the script's own code).
#include <sys/auxv.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "core/common/build_info.h"
#include "core/common/path_gate.h"
#include "core/common/plugin.h"
#include "core/common/search_paths.h"
#include "scripting/modules.h"
#include "scripting/state.h"

namespace fs = std::filesystem;

namespace {

constexpr int kUsageExitCode = 2;

// Bad command line: reported with a pointer to --help, exit code 2.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct GlobalFlags {
  bool allow_exec = false;
  bool sandbox = false;
  std::optional<std::string> out;
  std::optional<std::string> scripts;
  double timeout_s = 0;
  size_t max_mem_mb = 0;
  bool help = false;
  bool version = false;
  bool verbose = false;
};

double parse_seconds(const std::string& flag, const std::string& text) {
  char* end = nullptr;
  double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || !(v > 0) || v > 1e9)
    throw UsageError(flag + " expects seconds > 0, got '" + text + "'");
  return v;
}

size_t parse_megabytes(const std::string& flag, const std::string& text) {
  char* end = nullptr;
  unsigned long long v = std::strtoull(text.c_str(), &end, 10);
  bool digits = !text.empty() &&
                std::all_of(text.begin(), text.end(), [](char c) { return c >= '0' && c <= '9'; });
  if (!digits || *end != '\0' || v == 0 || v > (1ull << 30))
    throw UsageError(flag + " expects a whole number of MiB > 0, got '" + text + "'");
  return static_cast<size_t>(v);
}

// Parses global flags from a[i] on; returns the index of the first argument that is not one.
// "--" ends the flags. Accepts "--flag value" and "--flag=value".
size_t parse_flags(const std::vector<std::string>& a, size_t i, GlobalFlags& f) {
  while (i < a.size()) {
    const std::string& arg = a[i];
    if (arg == "--") return i + 1;
    if (arg.size() < 2 || arg[0] != '-') break;
    std::string name = arg;
    std::optional<std::string> inline_value;
    if (auto eq = arg.find('='); arg.rfind("--", 0) == 0 && eq != std::string::npos) {
      name = arg.substr(0, eq);
      inline_value = arg.substr(eq + 1);
    }
    auto value = [&]() -> std::string {
      if (inline_value) return *inline_value;
      if (i + 1 >= a.size()) throw UsageError(name + " expects a value");
      return a[++i];
    };
    auto no_value = [&]() {
      if (inline_value) throw UsageError(name + " takes no value, got '" + arg + "'");
    };
    if (name == "--allow-exec") {
      no_value();
      f.allow_exec = true;
    } else if (name == "--sandbox") {
      no_value();
      f.sandbox = true;
    } else if (name == "--out") {
      f.out = value();
      if (f.out->empty()) throw UsageError("--out expects a folder, got ''");
    } else if (name == "--timeout") {
      f.timeout_s = parse_seconds(name, value());
    } else if (name == "--max-mem-mb") {
      f.max_mem_mb = parse_megabytes(name, value());
    } else if (name == "--scripts") {
      f.scripts = value();
      if (f.scripts->empty()) throw UsageError("--scripts expects a folder, got ''");
    } else if (name == "-h" || name == "--help") {
      no_value();
      f.help = true;
    } else if (name == "--version") {
      no_value();
      f.version = true;
    } else if (name == "--verbose") {
      no_value();
      f.verbose = true;
    } else {
      throw UsageError("unknown option '" + arg + "'");
    }
    ++i;
  }
  return i;
}

// This executable's file: /proc/self/exe, else (no /proc, as in a bare chroot) the name it was
// started by (AT_EXECFN), made absolute.
fs::path executable_path() {
  std::error_code ec;
  fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) return exe;
  const char* name = reinterpret_cast<const char*>(getauxval(AT_EXECFN));
  if (!name || !*name) return {};
  exe = fs::weakly_canonical(fs::absolute(name, ec), ec);
  return ec ? fs::path() : exe;
}

// The folder that holds scripts/ and assets/ (core/common/search_paths.h).
std::string resolve_home(std::string* how = nullptr) {
  const fs::path exe = executable_path();
  return xg::find_home(exe.empty() ? std::string() : exe.parent_path().string(), how);
}

bool is_command_name(const std::string& name) {
  if (name.empty() || name.size() > 64 || name[0] == '.' || name[0] == '-') return false;
  return std::all_of(name.begin(), name.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.';
  });
}

bool is_builtin(const std::string& name) {
  return name == "run" || name == "repl" || name == "help";
}

// First comment line of a script (after a shebang): its one-line summary.
std::string summary_of(const fs::path& script) {
  std::ifstream in(script);
  std::string line;
  bool first = true;
  while (std::getline(in, line)) {
    if (first && line.rfind("#!", 0) == 0) {
      first = false;
      continue;
    }
    first = false;
    auto start = line.find_first_not_of(" \t\r");
    if (start == std::string::npos) continue;
    if (line.compare(start, 2, "--") != 0) break;
    bool block = line.compare(start, 4, "--[[") == 0;
    std::string text = line.substr(start + (block ? 4 : 2));
    if (block && text.size() >= 2 && text.find("]]") != std::string::npos)
      text = text.substr(0, text.find("]]"));
    size_t b = text.find_first_not_of("- \t");
    if (b == std::string::npos) continue;
    size_t e = text.find_last_not_of(" \t\r");
    return text.substr(b, e - b + 1);
  }
  return "(no description)";
}

std::map<std::string, std::string> list_scripts(const fs::path& scripts_root) {
  std::map<std::string, std::string> out;
  std::error_code ec;
  for (fs::directory_iterator it(scripts_root / "cli", ec), end; !ec && it != end;
       it.increment(ec)) {
    const fs::path& p = it->path();
    std::string name = p.stem().string();
    if (p.extension() != ".lua" || !is_command_name(name) || is_builtin(name)) continue;
    out[name] = summary_of(p);
  }
  return out;
}

void print_usage(std::FILE* to) {
  std::fputs(
      "usage: xgrasp [OPTIONS] COMMAND [ARGS...]\n"
      "       xgrasp [OPTIONS] run [OPTIONS] FILE.lua [ARGS...]\n"
      "       xgrasp [OPTIONS] repl [OPTIONS]\n",
      to);
}

void print_help(const fs::path& scripts_root) {
  print_usage(stdout);
  std::printf(
      "\nGripper-aware planar grasp detection. Subcommands are Lua scripts over the xg "
      "bindings.\n\n"
      "Options (before COMMAND; for run and repl also right after it):\n"
      "  --allow-exec        allow os.execute, io.popen, package.loadlib and C modules\n"
      "  --sandbox           file access only under --out DIR (plus read-only scripts/ and\n"
      "                      assets/); requires --out\n"
      "  --out DIR           output folder, passed on to the script as --out DIR (the sandbox\n"
      "                      also takes it from the script's own --out; with --sandbox the\n"
      "                      command's own --out may be a folder inside DIR)\n"
      "  --timeout SECONDS   stop the script after SECONDS of wall time (exit code 124)\n"
      "  --max-mem-mb N      cap the Lua heap at N MiB\n"
      "  --verbose           print every error with its Lua traceback (input errors too)\n"
      "  --scripts DIR       scripts folder (default: %s)\n"
      "  -h, --help          this help\n"
      "  --version           print the version (with --verbose: home, plugins, search path)\n"
      "\nBuilt-in commands:\n"
      "  run FILE [ARGS...]  run a Lua script; ARGS become arg[1..] and ...\n"
      "  repl                interactive Lua prompt with the xg bindings\n"
      "  help [COMMAND]      this help, or COMMAND's own help (same as COMMAND --help)\n",
      scripts_root.string().c_str());
  auto scripts = list_scripts(scripts_root);
  std::printf("\nScript commands (%s/cli/*.lua):\n", scripts_root.string().c_str());
  if (scripts.empty()) std::printf("  (none found)\n");
  size_t width = 0;
  for (const auto& [name, _] : scripts) width = std::max(width, name.size());
  for (const auto& [name, summary] : scripts)
    std::printf("  %-*s  %s\n", static_cast<int>(std::max<size_t>(width, 18)), name.c_str(),
                summary.c_str());
  std::printf("\nExit codes: 0 ok, 1 script error, 2 bad usage, 124 timeout.\n");
}

void print_builtin_help(const std::string& name) {
  if (name == "run") {
    std::printf(
        "usage: xgrasp [OPTIONS] run [OPTIONS] [--] FILE.lua [ARGS...]\n"
        "Runs FILE.lua with arg = {[0] = FILE, ARGS...}. The script's integer return value or\n"
        "xg.exit(code) is the exit code; `require` also searches FILE's folder.\n");
  } else if (name == "repl") {
    std::printf(
        "usage: xgrasp [OPTIONS] repl [OPTIONS]\n"
        "Interactive Lua with the xg bindings: expressions print their values, Ctrl-C stops\n"
        "a running input, Ctrl-D or xg.exit() ends. History: ~/.xgrasp_history\n"
        "($XGRASP_HISTORY overrides it; empty: no history).\n"
        "Tab completes names (xg.vi -> xg.viz., obj: -> its methods). help(x) documents a\n"
        "function, module or object: help(xg.image.load), help(img), help(\"xg.viz\"); help()\n"
        "lists the modules. The full reference: docs/lua-api.md (xgrasp api-docs).\n");
  } else {
    std::printf("usage: xgrasp help [COMMAND]\n");
  }
}

// The value of --out among a script's own arguments, if any.
std::optional<std::string> out_in_args(const std::vector<std::string>& args) {
  for (size_t i = 0; i < args.size(); ++i) {
    if (args[i] == "--") break;
    if (args[i] == "--out" && i + 1 < args.size()) return args[i + 1];
    if (args[i].rfind("--out=", 0) == 0) return args[i].substr(6);
  }
  return std::nullopt;
}

// Last resort for --timeout: code the Lua hook cannot stop (a long C call, a __gc metamethod)
// ends the process shortly after the limit.
class Watchdog {
 public:
  explicit Watchdog(double timeout_s) {
    if (timeout_s <= 0) return;
    double grace = std::max(2.0, 0.1 * timeout_s);
    thread_ = std::thread([this, timeout_s, grace] {
      std::unique_lock<std::mutex> lock(mutex_);
      auto limit = std::chrono::duration<double>(timeout_s + grace);
      if (!cv_.wait_for(lock, limit, [this] { return done_; })) {
        std::fprintf(stderr,
                     "xgrasp: timeout: the script did not stop within %g s after --timeout %g s "
                     "(stuck in C code or a __gc metamethod); exiting\n",
                     grace, timeout_s);
        std::_Exit(xg::lua::kTimeoutExitCode);
      }
    });
  }
  ~Watchdog() {
    if (!thread_.joinable()) return;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      done_ = true;
    }
    cv_.notify_all();
    thread_.join();
  }
  Watchdog(const Watchdog&) = delete;
  Watchdog& operator=(const Watchdog&) = delete;

 private:
  std::mutex mutex_;
  std::condition_variable cv_;
  bool done_ = false;
  std::thread thread_;
};

std::string history_path() {
  if (const char* h = std::getenv("XGRASP_HISTORY")) return h;  // empty: no history
  if (const char* home = std::getenv("HOME"); home && *home)
    return std::string(home) + "/.xgrasp_history";
  return {};
}

// --version; with --verbose also where everything comes from.
int print_version(bool verbose) {
  std::printf("xgrasp %s\n", xg::build::kVersion);
  if (!verbose) return 0;
  std::string how;
  const std::string home = resolve_home(&how);
  std::error_code ec;
  std::printf("executable:   %s\n", executable_path().c_str());
  std::printf("home:         %s (%s)\n", home.c_str(), how.c_str());
  std::printf("commands:     %s/scripts/cli\n", home.c_str());
  std::string plugins;
  try {
    plugins = xg::plugin_dir();
  } catch (const std::exception& e) {
    plugins = e.what();
  }
  std::printf("plugins:      %s (loaded on first use)\n", plugins.c_str());
  std::printf("cache:        %s\n", xg::cache_dir().c_str());
  std::printf(
      "search path (grippers: ROOT/grippers/NAME.lua, models: ROOT/models/NAME; first "
      "match wins):\n");
  for (const xg::SearchRoot& r : xg::search_roots(home))
    std::printf("  %-12s %s%s\n", r.origin.c_str(), r.path.c_str(),
                fs::is_directory(r.path, ec) ? "" : " (does not exist)");
  return 0;
}

int run_main(int argc, char** argv) {
  std::vector<std::string> a(argv + 1, argv + argc);
  GlobalFlags f;
  size_t i = parse_flags(a, 0, f);
  if (f.version) return print_version(f.verbose);
  const std::string home = resolve_home();
  const fs::path scripts_root = f.scripts ? fs::path(*f.scripts) : fs::path(home) / "scripts";
  if (f.help) {
    print_help(scripts_root);
    return 0;
  }
  if (i >= a.size()) throw UsageError("missing COMMAND");

  xg::lua::set_global_flags(std::vector<std::string>(a.begin(), a.begin() + static_cast<long>(i)));
  const std::string command = a[i++];
  enum { kRun, kRepl, kScript } mode = kScript;
  std::string file;
  std::vector<std::string> args;
  std::vector<std::string> roots = {scripts_root.string()};
  if (command == "run") {
    mode = kRun;
    i = parse_flags(a, i, f);
    if (f.version) return print_version(f.verbose);
    if (f.help) {
      print_builtin_help("run");
      return 0;
    }
    if (i >= a.size()) throw UsageError("run: missing FILE.lua");
    file = a[i++];
    fs::path dir = fs::path(file).parent_path();
    roots.insert(roots.begin(), dir.empty() ? "." : dir.string());
  } else if (command == "repl") {
    mode = kRepl;
    i = parse_flags(a, i, f);
    if (f.version) return print_version(f.verbose);
    if (f.help) {
      print_builtin_help("repl");
      return 0;
    }
    if (i < a.size()) throw UsageError("repl: unexpected argument '" + a[i] + "'");
  } else if (command == "help") {
    if (i >= a.size()) {
      print_help(scripts_root);
      return 0;
    }
    std::string name = a[i++];
    if (i < a.size()) throw UsageError("help: unexpected argument '" + a[i] + "'");
    if (is_builtin(name)) {
      print_builtin_help(name);
      return 0;
    }
    if (!is_command_name(name)) throw UsageError("help: bad command name '" + name + "'");
    file = (scripts_root / "cli" / (name + ".lua")).string();
    if (!fs::is_regular_file(file))
      throw UsageError("help: unknown command '" + name + "' (no script " + file + ")");
    args = {"--help"};
  } else {
    if (command.size() > 1 && command[0] == '-')
      throw UsageError("unknown option '" + command + "'");
    if (!is_command_name(command)) throw UsageError("bad command name '" + command + "'");
    file = (scripts_root / "cli" / (command + ".lua")).string();
    if (!fs::is_regular_file(file))
      throw UsageError("unknown command '" + command + "' (no built-in and no script " + file +
                       ")");
  }
  if (mode != kRepl && args.empty()) args.assign(a.begin() + static_cast<long>(i), a.end());

  // --out: passed on to the script; the sandbox folder
  std::optional<std::string> script_out = out_in_args(args);
  if (f.out) {
    // With --sandbox the first is the sandbox and the command's own --out may lie inside it
    // (commands that replace their --out folder atomically write a sibling beside it).
    fs::path sandbox_root, product;
    const bool nested = f.sandbox && script_out && xg::real_path(*f.out, &sandbox_root) &&
                        xg::real_path(*script_out, &product) && product != sandbox_root &&
                        xg::path_is_under(product, sandbox_root);
    if (script_out && *script_out != *f.out && !nested)
      throw UsageError("--out given twice: '" + *f.out + "' before the command and '" +
                       *script_out + "' after it");
    if (!script_out && mode != kRepl) {
      args.push_back("--out");
      args.push_back(*f.out);
    }
  }
  std::string out_dir = f.out ? *f.out : script_out.value_or("");
  if (f.sandbox && out_dir.empty()) throw UsageError("--sandbox requires --out DIR");

  xg::lua::StateOptions options;
  options.allow_exec = f.allow_exec;
  options.sandbox_out = f.sandbox ? out_dir : std::string();
  options.verbose = f.verbose;
  options.timeout_s = f.timeout_s;
  options.max_mem_mb = f.max_mem_mb;
  options.script_roots = roots;
  options.home = home;

  if (mode == kRepl) {
    xg::lua::State state(options);
    return state.repl(history_path());
  }
  Watchdog watchdog(options.timeout_s);  // outlives the state: lua_close runs __gc too
  xg::lua::State state(options);
  return state.run_file(file, args);
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run_main(argc, argv);
  } catch (const UsageError& e) {
    std::fprintf(stderr, "xgrasp: %s (see xgrasp --help)\n", e.what());
    return kUsageExitCode;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "xgrasp: %s\n", e.what());
    return 1;
  } catch (...) {
    std::fprintf(stderr, "xgrasp: unknown internal error\n");
    return 1;
  }
}
