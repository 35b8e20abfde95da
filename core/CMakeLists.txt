# xg_core (libxgrasp_core.so): no Lua, no windowing. One library; subfolders are its areas. Areas
# that grow list their sources in <area>.cmake (appending to XG_CORE_SOURCES, paths relative to
# core/).
#
# What is slow to load stays out of it (core/common/plugin.h): OpenCV's codecs, OSMesa and PCL are
# plugins in <libdir>/xgrasp/ that core loads the first time it needs them; LibTorch (xg_model)
# and MuJoCo (xg_sim) are libraries of their own that the Lua bindings load on first use.
set(XG_CORE_SOURCES
  common/bitmap.cpp
  common/cpu_load.cpp
  common/jail.cpp
  common/launch_env.cpp
  common/local_ranks.cpp
  common/path_gate.cpp
  common/plugin.cpp
  common/search_paths.cpp
  common/stop.cpp
  io/atomic_file.cpp
  io/model_folder.cpp
  io/image_codec.cpp
  io/image_io.cpp
  gripper/spec.cpp
  gripper/gripper.cpp
  gripper/spec_gripper.cpp
  gripper/atlas.cpp
  gripper/urdf_gripper.cpp
  gripper/mesh.cpp
  gripper/check.cpp
  render/render_forward.cpp
  scene/scene.cpp
)
set(XG_RENDER_PLUGIN_SOURCES render/gl_context.cpp render/gl_functions.cpp render/slab_renderer.cpp render/flat_draw.cpp
  render/render_plugin.cpp)
foreach(area cloud objects formats label search render_scene dataset sim)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}.cmake)
    include(${CMAKE_CURRENT_SOURCE_DIR}/${area}.cmake)
  endif()
endforeach()

add_library(xg_core SHARED ${XG_CORE_SOURCES})
set_target_properties(xg_core PROPERTIES OUTPUT_NAME xgrasp_core EXPORT_NAME core)
target_include_directories(xg_core PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/generated> $<INSTALL_INTERFACE:include/xgrasp>)
target_link_libraries(xg_core PUBLIC Eigen3::Eigen opencv_core opencv_imgproc OpenMP::OpenMP_CXX
  nlohmann_json::nlohmann_json
  PRIVATE assimp::assimp urdfdom::urdfdom_model console_bridge ${XG_CORE_PRIVATE_LIBS} ${CMAKE_DL_LIBS})
target_include_directories(xg_core PRIVATE ${XG_CORE_PRIVATE_INCLUDES})

# The plugins core loads on first use (core/common/plugin.h).
function(xgrasp_core_plugin target output)
  add_library(${target} MODULE ${ARGN})
  set_target_properties(${target} PROPERTIES OUTPUT_NAME ${output}
    LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib/xgrasp INSTALL_RPATH "$ORIGIN/..")
  target_link_libraries(${target} PRIVATE xg_core)
  install(TARGETS ${target} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/xgrasp COMPONENT runtime)
endfunction()
xgrasp_core_plugin(xg_codecs_plugin xgrasp_codecs io/codecs_plugin.cpp)
target_link_libraries(xg_codecs_plugin PRIVATE opencv_imgcodecs)
xgrasp_core_plugin(xg_render_plugin xgrasp_render ${XG_RENDER_PLUGIN_SOURCES})
target_link_libraries(xg_render_plugin PRIVATE PkgConfig::OSMESA)
xgrasp_core_plugin(xg_pcl_plugin xgrasp_pcl ${XG_PCL_PLUGIN_SOURCES})
target_link_libraries(xg_pcl_plugin PRIVATE ${XG_PCL_LIBS})
target_include_directories(xg_pcl_plugin PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(xg_pcl_plugin PRIVATE ${PCL_DEFINITIONS})
# Executables and tests that load the plugins depend on this target, so that building one of them
# builds the plugins too.
add_custom_target(xg_core_plugins ALL DEPENDS xg_codecs_plugin xg_render_plugin xg_pcl_plugin)

# xg_infer (libxgrasp_infer.so): the search predictor's scene network through OpenCV's DNN
# module, without LibTorch (infer/scene_net_cv.h), for processes that predict a frame and exit.
add_library(xg_infer SHARED infer/scene_net_cv.cpp)
set_target_properties(xg_infer PROPERTIES OUTPUT_NAME xgrasp_infer EXPORT_NAME infer)
target_link_libraries(xg_infer PUBLIC xg_core PRIVATE opencv_dnn)

# xg_model (libxgrasp_model.so): GPP + AWP, the scene network and the GR-ConvNet baseline in
# LibTorch. model.h is torch-free; torch stays in model/*.cpp.
add_library(xg_model SHARED model/inputs.cpp model/networks.cpp model/aligned_awp.cpp model/model.cpp
  model/trainer.cpp
  model/grconvnet.cpp model/model_files.cpp model/scene_net.cpp model/predictor.cpp
  model/distributed.cpp)
set_target_properties(xg_model PROPERTIES OUTPUT_NAME xgrasp_model EXPORT_NAME model)
target_link_libraries(xg_model PUBLIC xg_core PRIVATE ${TORCH_LIBRARIES} ${GLOO_LIBRARY})
target_include_directories(xg_model PRIVATE ${TORCH_INCLUDE_DIRS} ${GLOO_INCLUDE_DIR})

# xg_sim (libxgrasp_sim.so): physics trials.
add_library(xg_sim SHARED ${XG_SIM_SOURCES})
set_target_properties(xg_sim PROPERTIES OUTPUT_NAME xgrasp_sim EXPORT_NAME sim)
target_link_libraries(xg_sim PUBLIC xg_core PRIVATE mujoco::mujoco)
