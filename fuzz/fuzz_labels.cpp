// .xgl label files (core/dataset/label_file.cpp, read_labels and check_label_points). Each input
// is read as it is, then with its magic and checksum made right so the body's checks are reached.
#include "core/dataset/label_file.h"
#include "fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto& dir = xg::fuzz::clean();
  const std::string raw(reinterpret_cast<const char*>(data), size);
  int k = 0;
  for (const std::string& bytes : {raw, xg::fuzz::with_magic_and_checksum(raw, "XGLABEL1")}) {
    const auto file = dir / ("labels-" + std::to_string(k++) + ".xgl");
    xg::fuzz::write(file, bytes);
    xg::fuzz::expect_error_or_value([&] {
      const xg::LabelFile labels = xg::read_labels(file.string());
      xg::check_label_points(labels, 224, 224, file.string());
    });
  }
  return 0;
}
