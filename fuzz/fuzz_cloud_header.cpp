// PCD and PLY point cloud headers: the pre-validation xgrasp runs before PCL sees the file
// (core/cloud/cloud_io.cpp: every count against the file's size, the data's length). PCL itself
// parses in the jail's child and is not fuzzed here. Each input is tried as both kinds.
#include "core/cloud/cloud_io.h"
#include "fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  for (const char* path : {"fuzz.pcd", "fuzz.ply"})
    xg::fuzz::expect_error_or_value([&] { xg::check_cloud_text(path, text); });
  return 0;
}
