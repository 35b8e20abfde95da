// PLY meshes: the check load_mesh runs before assimp (core/gripper/mesh.cpp: an ASCII PLY whose
// data stops before its header's counts is refused). assimp itself parses in the jail's child
// and is not fuzzed here.
#include "core/gripper/mesh.h"
#include "fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto file = xg::fuzz::clean() / "mesh.ply";
  xg::fuzz::write(file, {reinterpret_cast<const char*>(data), size});
  xg::fuzz::expect_error_or_value([&] { xg::check_ascii_ply(file.string()); });
  return 0;
}
