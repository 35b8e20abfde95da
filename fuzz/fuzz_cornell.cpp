// Cornell scenes (core/formats/cornell.cpp): the pcdNNNN.txt point reader (its own ASCII PCD
// parser, with pixel indices) and the cpos/cneg rectangle reader.
// Input: "PCD TEXT\n--8<-- cpos\nRECTANGLES"; without the marker the input is tried as both.
#include "core/formats/cornell.h"
#include "fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto& dir = xg::fuzz::clean();
  const auto parts =
      xg::fuzz::split({reinterpret_cast<const char*>(data), size}, "\n--8<-- cpos\n");
  const auto pcd = dir / "pcd0100.txt", cpos = dir / "pcd0100cpos.txt";
  xg::fuzz::write(pcd, parts[0]);
  xg::fuzz::write(cpos, parts.size() > 1 ? parts[1] : parts[0]);
  xg::fuzz::expect_error_or_value([&] {
    std::vector<int> index;
    (void)xg::read_cornell_pcd(pcd.string(), 640, 480, &index);
  });
  xg::fuzz::expect_error_or_value([&] {
    int skipped = 0;
    (void)xg::read_cornell_rectangles(cpos.string(), &skipped);
  });
  return 0;
}
