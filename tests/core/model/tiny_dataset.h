#pragma once
// A four-scene XG-Dataset labelled for one gripper, for the trainers' tests.
#include <filesystem>
#include <string>

#include "core/dataset/dataset.h"
#include "core/gripper/atlas.h"
#include "core/label/rule.h"

namespace xg::test {

// Writes DIR/data (seed 2, grasp points every 4 px, camera views if asked) and returns its path.
inline std::string tiny_dataset(const std::filesystem::path& dir, const Atlas& atlas,
                                bool camera = false) {
  DatasetParams p;
  p.seed = 2;
  p.scenes = 4;
  p.camera = camera;
  p.sampling.stride_px = 4;
  p.grippers = {{atlas.gripper_name(), atlas.gripper_hash(), atlas.finger_count(), 6, 84}};
  const std::string d = (dir / "data").string();
  open_dataset(d, p);
  RuleAtlas rule(atlas);
  for (int k = 0; k < p.scenes; ++k) write_dataset_scene(d, p, k, {&rule}, 1);
  return d;
}

}  // namespace xg::test
