// The scene network's folded weights (core/search/scene_net_io.h: decode_folded) and their
// loader (core/infer/scene_net_cv.h: SceneNetCv::load, the size and checksum model.json records).
// Each input is read as the file itself and as a model folder's inference.bin whose entry in
// model.json matches it, so mutations reach the decoder past the checksum.
#include <string>

#include "core/common/hash.h"
#include "core/infer/scene_net_cv.h"
#include "core/search/scene_net_io.h"
#include "fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  xg::fuzz::expect_error_or_value([&] { (void)xg::decode_folded(bytes, "inference.bin"); });
  const auto& dir = xg::fuzz::clean();
  const auto model = dir / "model";
  char hash[17];
  std::snprintf(hash, sizeof hash, "%016llx", (unsigned long long)xg::fnv1a64(bytes));
  xg::fuzz::write(model / "inference.bin", bytes);
  xg::fuzz::write(model / "model.json",
                  std::string(R"({"format": "xgrasp-model", "kind": "scene_net", "version": 1, )") +
                      R"("mm_per_px": 1.5, "inference": {"file": "inference.bin", "bytes": )" +
                      std::to_string(size) + R"(, "fnv1a64": ")" + hash + R"("}})");
  xg::fuzz::expect_error_or_value([&] { (void)xg::SceneNetCv::load(model.string()); });
  return 0;
}
