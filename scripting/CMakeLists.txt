# xg_scripting: the Lua state (sandbox, limits, errors) and the bindings, one wrap file per type.
add_library(xg_scripting STATIC
  runtime.cpp
  state.cpp
  modules.cpp
  gripper_loader.cpp
  wrap_Image.cpp
  wrap_Gripper.cpp
  wrap_Atlas.cpp
  wrap_fs.cpp
  wrap_Scene.cpp
  wrap_Dataset.cpp
  wrap_viz.cpp
  wrap_viz_tsne.cpp
  wrap_Cloud.cpp
  wrap_Object.cpp
  wrap_Model.cpp
  wrap_GrConvNet.cpp
  wrap_Predictor.cpp
  wrap_json.cpp
  wrap_window.cpp
  wrap_Sim.cpp
)
target_link_libraries(xg_scripting PUBLIC xg_viz xg_model xg_core PkgConfig::LUA PRIVATE PkgConfig::LIBEDIT)
