#pragma once
// Libraries loaded on first use. The heavy third-party parts (OpenCV's image codecs, OSMesa, PCL,
// LibTorch, MuJoCo, OpenCV's windows) are each linked into one xgrasp plugin library that nothing
// links at build time; the code that needs one loads it here, the first time it is needed. So a
// command that draws no picture, renders nothing and trains nothing never pays for loading them
// (LibTorch alone is about a second; docs/install.md, "Start-up").
//
// Plugins live in the folder `xgrasp/` beside libxgrasp_core.so (<prefix>/lib/xgrasp/ when
// installed, build/lib/xgrasp/ in the build tree); $XGRASP_PLUGIN_DIR overrides it.
#include <string>

namespace xg {

// The folder plugins are loaded from.
std::string plugin_dir();

// Loads lib<library>.so from plugin_dir() (once; it stays loaded) and returns the address of
// `symbol` in it. Throws xg::Error naming the file and the loader's message when the library or
// the symbol is missing.
void* plugin_symbol(const std::string& library, const char* symbol);

// The function table a plugin exports as `extern "C" const Api* <entry>()`, loaded on first use.
template <typename Api>
const Api& plugin_api(const char* library, const char* entry) {
  using Getter = const Api* (*)();
  return *reinterpret_cast<Getter>(plugin_symbol(library, entry))();
}

// The plugins that have been loaded in this process, in load order (for `--version --verbose`
// and tests).
std::string loaded_plugins();

}  // namespace xg
