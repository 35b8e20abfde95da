# xg_api (libxgrasp.so, xgrasp::xgrasp): the C++ API for robot code, one header with standard
# types only (api/xgrasp/xgrasp.h), over core, the model, the simulator, viz and the gripper-file
# loader (no Lua state of its own).
add_library(xg_api SHARED xgrasp.cpp soak.cpp)
set_target_properties(xg_api PROPERTIES OUTPUT_NAME xgrasp EXPORT_NAME xgrasp)
target_include_directories(xg_api PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(xg_api PRIVATE xg_gripper_loader xg_viz xg_model xg_sim xg_core)
add_dependencies(xg_api xg_core_plugins)
