// .xga atlas cache files (core/gripper/atlas.cpp, Atlas::load). Each input is read as it is, then
// with its magic and checksum made right so the body's checks are reached.
#include "core/gripper/atlas.h"
#include "fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto& dir = xg::fuzz::clean();
  const std::string raw(reinterpret_cast<const char*>(data), size);
  int k = 0;
  for (const std::string& bytes : {raw, xg::fuzz::with_magic_and_checksum(raw, "XGATLAS1")}) {
    const auto file = dir / ("atlas-" + std::to_string(k++) + ".xga");
    xg::fuzz::write(file, bytes);
    xg::fuzz::expect_error_or_value([&] {
      const xg::Atlas atlas = xg::Atlas::load(file.string());
      (void)atlas.size();
    });
  }
  return 0;
}
