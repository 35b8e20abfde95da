# xg_scripting (libxgrasp_lua.so): the Lua state (sandbox, limits, errors) and the bindings, one
# wrap file per type; gripper files and the limits come from xg_gripper_loader (loader/).
add_library(xg_scripting SHARED
  runtime.cpp
  arguments.cpp
  state.cpp
  watchdog.cpp
  errors.cpp
  sandbox.cpp
  stdlib.cpp
  help.cpp
  repl.cpp
  modules.cpp
  wrap_Image.cpp
  wrap_Gripper.cpp
  wrap_Atlas.cpp
  wrap_fs.cpp
  wrap_Scene.cpp
  wrap_Dataset.cpp
  wrap_viz.cpp
  wrap_viz_tsne.cpp
  wrap_Object.cpp
  wrap_Tensor.cpp
  wrap_json.cpp
)
set_target_properties(xg_scripting PROPERTIES OUTPUT_NAME xgrasp_lua)
target_link_libraries(xg_scripting PUBLIC xg_gripper_loader xg_viz xg_core PkgConfig::LUA
  PRIVATE PkgConfig::LIBEDIT)
install(TARGETS xg_scripting LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT runtime)

# Binding modules in plugins, loaded the first time a script touches them (modules.cpp): the
# model (LibTorch), the physics (MuJoCo), point clouds (PCL) and windows (OpenCV highgui).
function(xgrasp_lua_plugin name)
  add_library(xg_lua_${name} MODULE plugins/${name}.cpp ${ARGN})
  set_target_properties(xg_lua_${name} PROPERTIES OUTPUT_NAME xgrasp_lua_${name}
    LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib/xgrasp INSTALL_RPATH "$ORIGIN/..")
  target_link_libraries(xg_lua_${name} PRIVATE xg_scripting)
  add_dependencies(xg_lua_plugins xg_lua_${name})
  install(TARGETS xg_lua_${name} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/xgrasp COMPONENT runtime)
endfunction()
add_custom_target(xg_lua_plugins ALL DEPENDS xg_core_plugins)
xgrasp_lua_plugin(predictor wrap_Predictor.cpp)
target_link_libraries(xg_lua_predictor PRIVATE xg_infer)
xgrasp_lua_plugin(model wrap_Model.cpp wrap_GrConvNet.cpp wrap_PredictorTorch.cpp)
target_link_libraries(xg_lua_model PRIVATE xg_model)
xgrasp_lua_plugin(sim wrap_Sim.cpp)
target_link_libraries(xg_lua_sim PRIVATE xg_sim)
xgrasp_lua_plugin(cloud wrap_Cloud.cpp)
xgrasp_lua_plugin(window wrap_window.cpp)
target_link_libraries(xg_lua_window PRIVATE opencv_highgui)
