#pragma once
// The predictors that need LibTorch: "search" over the LibTorch SceneNet and "awp", the paper's
// GPP + AWP. The interface, "truth" and "search" over any scene network are torch-free, in
// core/search/predictor.h. Torch-free header.
#include <memory>

#include "core/model/model.h"
#include "core/model/scene_net.h"
#include "core/search/predictor.h"

namespace xg {

std::shared_ptr<Predictor> make_search_predictor(SceneNet net);
std::shared_ptr<Predictor> make_awp_predictor(GraspModel model);

}  // namespace xg
