// Dataset folders (core/dataset/dataset.cpp): dataset.json (read_dataset_params and its range
// checks), a scene's manifest.json (verify_scene), the walk over the scenes (inspect_dataset) and
// the --shard argument (Shard::parse).
// Input: "DATASET.JSON\n--8<-- manifest\nMANIFEST.JSON\n--8<-- shard\nK/N"; later parts optional.
#include "core/dataset/dataset.h"
#include "fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto& dir = xg::fuzz::clean();
  const std::string in(reinterpret_cast<const char*>(data), size);
  auto parts = xg::fuzz::split(in, "\n--8<-- manifest\n");
  std::string shard;
  if (parts.size() > 1) {
    auto rest = xg::fuzz::split(parts[1], "\n--8<-- shard\n");
    parts[1] = rest[0];
    if (rest.size() > 1) shard = rest[1];
  }
  const auto root = dir / "dataset";
  const auto scene = root / "scenes" / xg::scene_dir_name(0);
  xg::fuzz::write(root / "dataset.json", parts[0]);
  if (parts.size() > 1) {
    xg::fuzz::write(scene / "manifest.json", parts[1]);
    xg::fuzz::write(scene / "scene.json", "{}");
  }
  xg::fuzz::expect_error_or_value([&] { (void)xg::read_dataset_params(root.string()); });
  (void)xg::verify_scene(root.string(), 0);  // returns the problem; never throws
  xg::fuzz::expect_error_or_value([&] { (void)xg::inspect_dataset(root.string(), 1); });
  if (!shard.empty()) xg::fuzz::expect_error_or_value([&] { (void)xg::Shard::parse(shard); });
  return 0;
}
