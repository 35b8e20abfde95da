// Micro-benchmarks of the atlas pieces: footprint rasterisation and the whole 864-action atlas.
#include <benchmark/benchmark.h>

#include "core/gripper/atlas.h"
#include "core/gripper/spec_gripper.h"

namespace {

xg::GripperSpec parallel_jaw() {
  xg::GripperSpec s;
  s.name = "bench-2f";
  s.source = "bench";
  s.w_max_mm = 85;
  s.band_mm = 10;
  for (double side : {1.0, -1.0}) {
    xg::FingerSpec f;
    f.root_mm = {side * 42.5, 0};
    f.pad_polygon_mm = xg::rectangle_pad(22, 8);
    s.fingers.push_back(f);
  }
  return s;
}

void BM_AtlasParallelJaw(benchmark::State& state) {
  xg::SpecGripper g(parallel_jaw());
  for (auto _ : state) benchmark::DoNotOptimize(xg::Atlas::compute(g));
  state.SetLabel("864 actions, mask + path, 1.5 mm/px");
}
BENCHMARK(BM_AtlasParallelJaw)->Unit(benchmark::kMillisecond);

void BM_Footprint(benchmark::State& state) {
  xg::SpecGripper g(parallel_jaw());
  xg::FootprintGrid grid{195, 0.0005};
  xg::Bitmap out(grid.size, grid.size);
  for (auto _ : state) g.rasterize_footprint(0.5, grid, out);
}
BENCHMARK(BM_Footprint)->Unit(benchmark::kMicrosecond);

}  // namespace
