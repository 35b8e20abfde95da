// Camera intrinsics JSON (core/formats/rgbd_files.cpp, load_camera_json): fx, fy, cx, cy, size,
// depth_scale and the optional world_from_camera pose.
#include "core/formats/rgbd_files.h"
#include "fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto file = xg::fuzz::clean() / "camera.json";
  xg::fuzz::write(file, {reinterpret_cast<const char*>(data), size});
  xg::fuzz::expect_error_or_value([&] { (void)xg::load_camera_json(file.string()); });
  return 0;
}
