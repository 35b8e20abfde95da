// Module xg.viz: diagnostic images that are not a method of one type.
#include "core/dataset/dataset.h"
#include "scripting/gripper_loader.h"
#include "scripting/modules.h"
#include "scripting/runtime.h"
#include "scripting/wrap_Image.h"
#include "viz/dataset_sheet.h"

namespace xg::lua {

namespace {

// xg.viz.dataset_sheet(dir, {scenes = 4, tile_px = 224}) -> Image
int w_viz_dataset_sheet(lua_State* L) {
  std::string dir = check_path_arg(L, 1, false);
  viz::DatasetSheetOptions o;
  o.scenes = opt_field_int(L, 2, "scenes", o.scenes);
  o.tile_px = opt_field_int(L, 2, "tile_px", o.tile_px);
  std::string home = home_dir(L);
  cv::Mat sheet;
  catch_except(L, [&] {
    DatasetParams p = read_dataset_params(dir);
    std::vector<Atlas> atlases;
    atlases.reserve(p.grippers.size());
    for (const auto& g : p.grippers) {
      GripperPtr gripper = load_gripper(g.name, home);
      AtlasOptions ao;
      ao.m_per_px = p.m_per_px;
      atlases.push_back(Atlas::cached(*gripper, ao, cache_dir() + "/atlas"));
    }
    std::vector<const Atlas*> ptrs;
    for (const auto& a : atlases) ptrs.push_back(&a);
    sheet = viz::dataset_sheet(dir, ptrs, o);
    return 0;
  });
  push_image(L, std::move(sheet));
  return 1;
}

const luaL_Reg functions[] = {{"dataset_sheet", w_viz_dataset_sheet}, {nullptr, nullptr}};

}  // namespace

void open_viz(lua_State* L) {
  register_module(L, "viz", functions);
}

}  // namespace xg::lua
