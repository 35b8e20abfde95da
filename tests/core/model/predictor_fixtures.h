#pragma once
// Shared by the predictor tests: a parallel jaw's atlas and a search predictor whose scene
// network has seeded random weights (the tests hand predict() the analysis they want, or force
// the height segmentation with min_agreement = 1).
#include <memory>

#include "core/gripper/atlas.h"
#include "core/gripper/spec_gripper.h"
#include "core/model/predictor.h"
#include "tests/core/gripper/grippers.h"

namespace xg::test {

inline const Atlas& jaw_atlas() {  // 6-84 mm parallel jaw, 20 mm pads
  static const Atlas a = Atlas::compute(SpecGripper(parallel_jaw(6, 84)));
  return a;
}

inline std::shared_ptr<Predictor> search_predictor() {
  SceneNetMeta meta;
  meta.seed = 7;
  static const auto p = make_search_predictor(SceneNet::create(meta));
  return p;
}

}  // namespace xg::test
