// Model folders (core/model): model.json through each network kind's loader (GraspModel,
// GrConvNet, SceneNet) and the weights reader of core/model/model_files.cpp (size and checksum
// against model.json). weights.pt is fixed bytes: LibTorch's own archive reader is not fuzzed.
#include "core/model/grconvnet.h"
#include "core/model/model.h"
#include "core/model/scene_net.h"
#include "fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto& dir = xg::fuzz::clean();
  const auto model = dir / "model";
  xg::fuzz::write(model / "model.json", {reinterpret_cast<const char*>(data), size});
  xg::fuzz::write(model / "weights.pt", "not a torch archive\n");
  xg::fuzz::expect_error_or_value([&] { (void)xg::GraspModel::load(model.string()); });
  xg::fuzz::expect_error_or_value([&] { (void)xg::GrConvNet::load(model.string()); });
  xg::fuzz::expect_error_or_value([&] { (void)xg::SceneNet::load(model.string()); });
  return 0;
}
