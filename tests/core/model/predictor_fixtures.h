#pragma once
// Shared by the predictor tests: a search predictor whose scene network has seeded random weights
// (the tests hand predict() the analysis they want, or force the height segmentation with
// min_agreement = 1); the parallel jaw's atlas is test::jaw_atlas (tests/core/gripper/grippers.h).
#include <memory>

#include "core/gripper/atlas.h"
#include "core/gripper/spec_gripper.h"
#include "core/model/predictor.h"
#include "tests/core/gripper/grippers.h"

namespace xg::test {

inline std::shared_ptr<Predictor> search_predictor() {
  SceneNetMeta meta;
  meta.seed = 7;
  static const auto p = make_search_predictor(SceneNet::create(meta));
  return p;
}

}  // namespace xg::test
