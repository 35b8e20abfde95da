#include "core/common/plugin.h"

#include <dlfcn.h>

#include <cstdlib>
#include <filesystem>
#include <map>
#include <mutex>

#include "core/common/error.h"

namespace xg {

namespace {

std::mutex& plugin_mutex() {
  static std::mutex m;
  return m;
}

struct Loaded {
  std::map<std::string, void*> handles;
  std::string order;
};

Loaded& loaded() {
  static Loaded l;
  return l;
}

}  // namespace

std::string plugin_dir() {
  if (const char* env = std::getenv("XGRASP_PLUGIN_DIR"); env && *env) return env;
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&plugin_dir), &info) && info.dli_fname) {
    std::error_code ec;
    std::filesystem::path lib = std::filesystem::canonical(info.dli_fname, ec);
    if (!ec) return (lib.parent_path() / "xgrasp").string();
  }
  fail("plugin_dir: cannot locate libxgrasp_core.so (set XGRASP_PLUGIN_DIR)");
}

void* plugin_symbol(const std::string& library, const char* symbol) {
  std::lock_guard<std::mutex> lock(plugin_mutex());
  Loaded& l = loaded();
  void*& handle = l.handles[library];
  const std::string file = plugin_dir() + "/lib" + library + ".so";
  if (!handle) {
    // RTLD_LOCAL: a plugin's symbols stay its own. With RTLD_GLOBAL, LibTorch's exported
    // symbols would take the place of OSMesa's own when the renderer loads later, and OSMesa then
    // renders no depth (tests/lua/test_lazy_plugins.lua checks a render after LibTorch).
    handle = dlopen(file.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!handle) {
      const char* why = dlerror();
      l.handles.erase(library);
      fail("plugin_symbol: cannot load '", file, "': ", why ? why : "unknown error");
    }
    l.order += (l.order.empty() ? "" : " ") + library;
  }
  dlerror();
  void* address = dlsym(handle, symbol);
  if (!address) fail("plugin_symbol: '", file, "' has no symbol '", symbol, "'");
  return address;
}

std::string loaded_plugins() {
  std::lock_guard<std::mutex> lock(plugin_mutex());
  return loaded().order;
}

}  // namespace xg
