// Gripper spec files (Lua returning a table, docs/gripper-spec.md): the sandboxed evaluation with
// its instruction and memory budget (loader/gripper_loader.cpp), the field reader and the
// spec's validation (core/gripper/spec.cpp, SpecGripper) and the finger footprints it draws.
#include "core/gripper/spec_gripper.h"
#include "fuzz/fuzz_util.h"
#include "loader/gripper_loader.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto& dir = xg::fuzz::clean();
  const auto file = dir / "gripper.lua";
  xg::fuzz::write(file, {reinterpret_cast<const char*>(data), size});
  xg::fuzz::expect_error_or_value([&] {
    xg::SpecGripper gripper(xg::lua::read_gripper_spec(file.string()));
    // The footprints an atlas is made of, closed and open, on a small grid.
    std::vector<xg::Bitmap> out(size_t(gripper.finger_count()), xg::Bitmap(65, 65));
    for (double s : {0.0, 1.0}) gripper.rasterize_fingers(s, {65, 0.002}, out);
  });
  return 0;
}
